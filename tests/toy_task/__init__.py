"""A toy task defined entirely inside the tests: press the tool onto a pad.

It is what a new task needs and nothing more: one skill (`toy_press`), one condition (`toy_pressed`),
one comparison column (`pad_force_max_N`, from the simulator), one scene (`toy_pad`, in `sim/`) and
a tree (`trees/press.yaml`). Registering it is one line:
`skills.tasks.register_task(TaskEntry("toy", "toy_task", "toy_task.sim"))` (the `toy_task` fixture).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from skills.tasks import Task


def _contradiction(report: Mapping[str, Any]) -> str | None:
    pressed = (report.get("metrics") or {}).get("task", {}).get("pad_force_max_N", 0.0) > 1.0
    if report.get("status") == "SUCCESS" and not pressed:
        return "the tree reported SUCCESS, but the tool never pressed on the pad"
    return None


TASK = Task(
    name="toy",
    doc="press the tool onto a pad (a test task)",
    skill_modules=("toy_task.skills",),
    condition_modules=("toy_task.conditions",),
    comparison_columns=("pad_force_max_N",),
    contradiction=_contradiction,
    bench_tree="tests/toy_task/trees/press.yaml",
)
