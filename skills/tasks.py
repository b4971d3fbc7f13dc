"""The task registry: the one place a task (cutting, ...) registers itself.

A task is one package under `skills/` (its skills, conditions, training entry point, task metrics,
comparison columns and models folder) and one under `sim/tasks/` (contact model, objects, scenes,
demonstrator). `TASKS` below lists them; the executive discovers skills, conditions, training,
comparison columns and benchmarks from it, and the simulator its scenes and object types, so no
task word appears in the executive. The task package's `__init__` defines `TASK = Task(...)`.

Importing this module imports no skill: the registry holds module names, imported on demand.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import import_module
from pathlib import Path
from typing import Any

__all__ = [
    "SHARED_CONDITION_MODULES",
    "SHARED_SKILL_MODULES",
    "TASKS",
    "Task",
    "TaskEntry",
    "camera_scene",
    "get_task",
    "import_registered",
    "register_task",
    "registered_tasks",
    "unregister_task",
]


@dataclass(frozen=True)
class TaskEntry:
    """One registry line: the task's name and its two packages (skills side, simulation side)."""

    name: str
    package: str
    sim_package: str | None = None


TASKS: list[TaskEntry] = [
    TaskEntry("cutting", "skills.cutting", "sim.tasks.cutting"),
    TaskEntry("layup", "skills.layup", "sim.tasks.layup"),
    TaskEntry("scalpel", "skills.scalpel", "sim.tasks.scalpel"),
    TaskEntry("grating", "skills.grating", "sim.tasks.grating"),
]
"""The registered tasks (add a line here when you add a task)."""

SHARED_SKILL_MODULES: tuple[str, ...] = (
    "skills.motion.approach",
    "skills.motion.reach",
    "skills.sensing.detect",
    "skills.sensing.locate",
    "skills.motion.release",
)
"""Skills every task may use."""

SHARED_CONDITION_MODULES: tuple[str, ...] = (
    "skills.conditions.robot",
    "skills.conditions.blackboard",
    "skills.conditions.logic",
)
"""Conditions every task may use: the robot's force, torque and workspace, blackboard tests, logic."""


@dataclass(frozen=True)
class Task:
    """What a task package declares (its `TASK`), read by the executive's commands.

    training: module with `add_arguments(parser)` and `run(args) -> exit code` (`hybridtree train`).
    comparison_columns: `metrics.task` keys `hybridtree compare` tables when a run reports them.
    contradiction: given a run's report, a sentence when the simulator's task record contradicts
        the run's status (e.g. SUCCESS while the object is not cut), else None.
    bench_tree: the tree `hybridtree bench TASK` runs, relative to the project root.
    benchmarks: more `hybridtree bench NAME` targets: NAME -> module with `main(argv) -> int` (a
        benchmark may run the simulator, so it lives on the task's simulation side).
    camera_scene: the scene `hybridtree calibrate` and `hybridtree detect` use by default.
    goal_time_metric: the `metrics.task` key with the simulator's time of the task's goal (e.g. the
        cut through); a paper-protocol comparison splits its phases there.
    segmentation: module defining `RECIPE` (a `skills.fsm_recipe.FsmRecipe`): how `hybridtree
        segment` turns the task's segmented demonstrations into its fsm tree.
    """

    name: str
    doc: str
    skill_modules: tuple[str, ...] = ()
    condition_modules: tuple[str, ...] = ()
    models_dir: Path | None = None
    training: str | None = None
    comparison_columns: tuple[str, ...] = ()
    contradiction: Callable[[Mapping[str, Any]], str | None] | None = None
    bench_tree: str | None = None
    benchmarks: Mapping[str, str] = field(default_factory=dict)
    camera_scene: str | None = None
    goal_time_metric: str | None = None
    segmentation: str | None = None


def register_task(entry: TaskEntry) -> None:
    """Add a task at run time (tests, plug-ins); the registry line in `TASKS` is the usual way."""
    if any(e.name == entry.name for e in TASKS):
        raise ValueError(f"task {entry.name!r} is registered twice")
    TASKS.append(entry)
    _clear_caches()


def unregister_task(name: str) -> None:
    """Remove a task added with `register_task`, with the skills and conditions its modules registered
    (a tree that uses them no longer validates, as before the task was registered)."""
    task = registered_tasks().get(name)
    TASKS[:] = [e for e in TASKS if e.name != name]
    if task is not None:
        from skills.base import _REGISTRY as skills
        from skills.conditions.base import _CONDITIONS as conditions

        for registry, modules in ((skills, task.skill_modules), (conditions, task.condition_modules)):
            for key in [k for k, cls in registry.items() if cls.__module__ in modules]:
                del registry[key]
            for module in modules:  # a later register_task imports them afresh, registering them again
                sys.modules.pop(module, None)
    _clear_caches()


def _clear_caches() -> None:
    from skills.model_store import model_store

    registered_tasks.cache_clear()
    import_registered.cache_clear()
    model_store.cache_clear()


@functools.cache
def registered_tasks() -> dict[str, Task]:
    """Every registered task's `TASK` declaration, by name (imports the task packages)."""
    tasks = {}
    for entry in TASKS:
        task = getattr(import_module(entry.package), "TASK", None)
        if not isinstance(task, Task) or task.name != entry.name:
            raise RuntimeError(
                f"task package {entry.package} must define TASK = Task(name={entry.name!r}, ...)"
            )
        tasks[entry.name] = task
    return tasks


def camera_scene() -> str | None:
    """The default scene for calibration and detection: the first registered task's `camera_scene`."""
    return next((t.camera_scene for t in registered_tasks().values() if t.camera_scene), None)


def get_task(name: str) -> Task:
    tasks = registered_tasks()
    if name not in tasks:
        raise KeyError(f"unknown task {name!r}; registered tasks: {', '.join(tasks) or 'none'}")
    return tasks[name]


@functools.cache
def import_registered() -> None:
    """Import the shared skill and condition modules and every task's (they register themselves)."""
    modules = [*SHARED_SKILL_MODULES, *SHARED_CONDITION_MODULES]
    for task in registered_tasks().values():
        modules += [*task.skill_modules, *task.condition_modules]
    for module in modules:
        import_module(module)
