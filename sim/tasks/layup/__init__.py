"""The layup task's simulation: plates given by four vertices, the ply on them (a grid of cells
consolidated by the roller's contact pressure) and the layup scenes (the collaboration mode's on-site
person is the shared `sim.person`)."""

from pathlib import Path

OBJECT_MODULES = ("sim.tasks.layup.plate",)
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
