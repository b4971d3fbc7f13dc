"""The toy task's simulation side: the pad object type and the `toy_pad` scene."""

from pathlib import Path

OBJECT_MODULES = ("toy_task.sim.pad",)
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
