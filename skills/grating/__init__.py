"""The grating task (paper 003): whole-task demonstrations segmented into states, the generated fsm
tree, the hybrid lambda law (`skills.control.laws.hybrid`, modes amp / pos / imp). This package holds
the task's skill (`grate`), conditions (`vegetable_broken`, `pass_stalled`), its metrics and
comparison columns, the recipe of its generated fsm tree (`segmentation`), the demonstrations
(`demonstrations/`, made by `python -m sim.tasks.grating.demonstrator`) and the models folder. Its
simulation side is `sim.tasks.grating`."""

from pathlib import Path

from skills.grating.metrics import COMPARISON_COLUMNS, contradiction
from skills.tasks import Task

TASK = Task(
    name="grating",
    doc="grate a vegetable on a box grater and put the remains in a bowl (paper 003)",
    skill_modules=("skills.grating.grate",),
    condition_modules=("skills.grating.conditions",),
    models_dir=Path(__file__).resolve().parent / "models",
    comparison_columns=COMPARISON_COLUMNS,
    contradiction=contradiction,
    bench_tree="trees/grating.yaml",
    segmentation="skills.grating.segmentation",
)
