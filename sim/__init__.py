"""MuJoCo simulation: the Panda model, scenes, the robot backend and the RGB-D camera.

Rendering is headless by default: unless a display is available, `MUJOCO_GL` defaults to `egl`
(it must be set before mujoco is imported, hence here).
"""

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
