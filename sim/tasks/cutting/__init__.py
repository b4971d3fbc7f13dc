"""The cutting task's simulation: vegetable materials and shapes, a fracture-energy cutting model, a
MuJoCo adapter, the vegetables placed on the board, the cutting scenes and the demonstrator."""

from pathlib import Path

OBJECT_MODULES = ("sim.tasks.cutting.vegetables",)
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
