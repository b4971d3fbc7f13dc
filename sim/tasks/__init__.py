"""The simulation side of each task: one package per task (contact model, objects, scenes, demonstrator).

The tasks are those of the task registry (`skills.tasks.TASKS`, each entry's `sim_package`). A task's
simulation package may define
    OBJECT_MODULES  modules that register its object types (`sim.objects.register_object`),
    SCENES_DIR      the folder of its scene presets (`NAME.yaml`).
"""

from __future__ import annotations

from importlib import import_module
from pathlib import Path
from types import ModuleType

from skills.tasks import TASKS

SHARED_SCENES_DIR = Path(__file__).resolve().parents[1] / "scenes"
"""Scenes that belong to no task (e.g. `table`)."""


def task_packages() -> list[ModuleType]:
    """The registered tasks' simulation packages (imported)."""
    return [import_module(e.sim_package) for e in TASKS if e.sim_package]


def object_modules() -> list[str]:
    """Every task's object-type modules."""
    return [m for package in task_packages() for m in getattr(package, "OBJECT_MODULES", ())]


def scene_dirs() -> list[Path]:
    """The shared scenes folder, then every task's."""
    dirs = [SHARED_SCENES_DIR]
    dirs += [Path(p.SCENES_DIR) for p in task_packages() if getattr(p, "SCENES_DIR", None)]
    return dirs


def is_task_module(module: str) -> bool:
    """True for a module of a task's simulation package (e.g. its contact model's step hook)."""
    packages = [e.sim_package for e in TASKS if e.sim_package]
    return any(module == p or module.startswith(p + ".") for p in packages)
