"""Benchmarks, one module per target (`executive/bench/<target>.py` exposing `main(argv) -> int`), and
one per registered task (`executive/bench/task.py`: full runs of the task's bench tree); `timing.py`
holds the timer they share.

Modules are imported only when their target runs, so a missing optional dependency or a target whose
module is not written yet gives a clear message instead of a traceback.
"""

from __future__ import annotations

import importlib
import sys

TARGETS: tuple[str, ...] = ("executive", "control", "learning")
"""Targets besides the tasks'."""


def task_benchmarks() -> dict[str, str]:
    """The tasks' own benchmark targets (`Task.benchmarks`): name -> module."""
    from skills.tasks import registered_tasks

    return {name: module for t in registered_tasks().values() for name, module in t.benchmarks.items()}


def targets() -> tuple[str, ...]:
    """Every target: the fixed ones, the tasks' own, then one per registered task (its full runs)."""
    from skills.tasks import registered_tasks

    return (*TARGETS, *task_benchmarks(), *registered_tasks())


def run_target(target: str, argv: list[str]) -> int:
    from skills.tasks import registered_tasks

    if target in registered_tasks():
        from executive.bench import task

        return int(task.main(argv, target) or 0)
    module_name = task_benchmarks().get(target, f"executive.bench.{target}")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            print(f"error: benchmark '{target}' is not available (no module {module_name})", file=sys.stderr)
        else:
            print(
                f"error: benchmark '{target}' needs the package '{exc.name}', which is not installed "
                f"(install the bench extra: pip install -e '.[bench]')",
                file=sys.stderr,
            )
        return 3
    return int(module.main(argv) or 0)
