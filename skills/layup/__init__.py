"""The composite layup task (paper 001): the `layup` skill (strokes tiled over a plate from its four
vertices, each a rollout of a stroke DMP learned from a teleoperated demonstration), the
`collaborate` skill (zero stiffness along chosen axes), the `plate_reachable` condition and the
stroke model's training. Its simulation side is `sim.tasks.layup`."""

from pathlib import Path

from skills.layup.metrics import COMPARISON_COLUMNS, contradiction
from skills.tasks import Task

TASK = Task(
    name="layup",
    doc="roll a composite ply onto a plate given by its four vertices (paper 001)",
    skill_modules=("skills.layup.layup", "skills.layup.collaborate"),
    condition_modules=("skills.layup.conditions",),
    models_dir=Path(__file__).resolve().parent / "models",
    training="skills.layup.train",
    comparison_columns=COMPARISON_COLUMNS,
    contradiction=contradiction,
    bench_tree="trees/layup.yaml",
    benchmarks={"layup-figures": "sim.tasks.layup.figures"},
)
