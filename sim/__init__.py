"""MuJoCo simulation: the Panda model, scenes, the robot backend and the RGB-D camera.

Rendering is headless by default: unless a display is available, `MUJOCO_GL` defaults to `egl`
(it must be set before mujoco is imported, hence here). Importing `skills` first sets up the cache
of compiled code before this package's kernels are compiled (`skills.compiled_cache`).
"""

import os

import skills  # noqa: F401

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
