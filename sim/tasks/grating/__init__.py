"""The grating task's simulation: a box grater and a bowl with their ArUco markers, the vegetable
held by the gripper, the grating contact model (Archard-like removal in a normal-force band, a
break force, stick-slip blade resistance), the `grating_table` scene and the demonstrator."""

from pathlib import Path

OBJECT_MODULES = ("sim.tasks.grating.station",)
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
