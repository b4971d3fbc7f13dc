"""The layup task's simulation: plates given by four vertices, the ply on them (a grid of cells
consolidated by the roller's contact pressure), the on-site person of the collaboration mode and the
layup scenes."""

from pathlib import Path

OBJECT_MODULES = ("sim.tasks.layup.plate", "sim.tasks.layup.person")
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
