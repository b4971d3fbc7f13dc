"""The cutting task (paper 000): slice, saw and chop skills, the cut_through condition, the decoupled
position/stiffness model (training and reproduction), the cutting frames taken from a detection, and
cut-through recognition from observable signals. Its simulation side is `sim.tasks.cutting`."""

from pathlib import Path

from skills.cutting.metrics import COMPARISON_COLUMNS, contradiction
from skills.tasks import Task

TASK = Task(
    name="cutting",
    doc="cut vegetables by slicing, sawing or chopping (paper 000)",
    skill_modules=("skills.cutting.slice", "skills.cutting.saw", "skills.cutting.chop"),
    condition_modules=("skills.cutting.conditions",),
    models_dir=Path(__file__).resolve().parent / "models",
    training="skills.cutting.train",
    comparison_columns=COMPARISON_COLUMNS,
    contradiction=contradiction,
    bench_tree="trees/cutting.yaml",
    benchmarks={"perception": "sim.tasks.cutting.perception_bench"},
    camera_scene="cutting_vegetable",
    goal_time_metric="cut_through_time_s",
)
