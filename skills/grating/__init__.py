"""The grating task (paper 003): whole-task demonstrations segmented into states, the generated fsm
tree, the hybrid lambda law. Its simulation side is `sim.tasks.grating`."""

from pathlib import Path

from skills.tasks import Task

TASK = Task(
    name="grating",
    doc="grate a vegetable on a box grater and put the remains in a bowl (paper 003)",
    skill_modules=("skills.grating.grate",),
    models_dir=Path(__file__).resolve().parent / "models",
    segmentation="skills.grating.segmentation",
)
