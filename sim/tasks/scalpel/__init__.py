"""The scalpel task's simulation: sheet materials (cork, PVC, penoplex), the sheet cutting model, the
sheet object with its MuJoCo hook and ground truth, the scene and the demonstrator."""

from pathlib import Path

OBJECT_MODULES = ("sim.tasks.scalpel.sheet",)
SCENES_DIR = Path(__file__).resolve().parent / "scenes"
