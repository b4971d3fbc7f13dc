"""The scalpel task (paper 002): a straight cut in a cork, PVC or penoplex sheet, played from a GMR
behaviour prior (time, material) -> desired position, velocity and force, under the `qp` law
(stiffness and damping chosen per control step by a QP inside an energy tank) or its baselines
`constant` and `kmax`. Its simulation side is `sim.tasks.scalpel`."""

from pathlib import Path

from skills.scalpel.metrics import COMPARISON_COLUMNS, contradiction
from skills.tasks import Task

TASK = Task(
    name="scalpel",
    doc="straight scalpel cuts in cork, PVC and penoplex sheets under QP-tuned impedance (paper 002)",
    skill_modules=("skills.scalpel.cut",),
    models_dir=Path(__file__).resolve().parent / "models",
    training="skills.scalpel.train",
    comparison_columns=COMPARISON_COLUMNS,
    contradiction=contradiction,
    bench_tree="trees/scalpel.yaml",
)
