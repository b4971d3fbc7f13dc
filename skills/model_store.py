"""The model store: trained model names (TASK/NAME) and the files that hold them.

Each task keeps its models in its package's models folder (`Task.models_dir`): the model
"cutting/saw_position" is `skills/cutting/models/saw_position.npz`. The tree loader checks model names
against the store, skills load models through it (`SkillContext.models`), training writes into it.
"""

from __future__ import annotations

import functools
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["MODEL_NAME_PATTERN", "ModelStore", "is_model_path", "model_path_base", "model_store"]

MODEL_NAME_PATTERN = re.compile(r"^[\w\-]+/[\w\-]+$")
"""TASK/NAME."""

_PROJECT_ROOT = Path(__file__).resolve().parents[1]


def is_model_path(value: str) -> bool:
    """A `model:` value naming a file rather than TASK/NAME: it ends in .npz or starts with `.`, `/` or
    `~` (`./runs/models/carrot_saw`, `~/models/carrot_saw_position.npz`)."""
    return value.endswith(".npz") or value.startswith((".", "/", "~"))


def model_path_base(value: str, parts: tuple[str, ...]) -> str:
    """The absolute path of a model given by file, without `.npz` and without a part's suffix (a model
    of several files, e.g. `_position` and `_stiffness`, is named by their common prefix)."""
    path = os.path.abspath(os.path.expanduser(value))
    path = path.removesuffix(".npz")
    for part in parts:
        if part and path.endswith(part):
            return path[: -len(part)]
    return path


class ModelStore:
    """Model names to files, one folder per task."""

    def __init__(self, folders: Mapping[str, Path]) -> None:
        self.folders = {task: Path(folder) for task, folder in folders.items()}
        self.first: list[Path] = []
        """User model folders searched first (`--models DIR`): TASK/NAME is DIR/NAME.npz there."""

    def search_first(self, folders: list[str | Path]) -> None:
        """Look for TASK/NAME as NAME.npz in these folders first (the run's `--models DIR`)."""
        self.first = [Path(f) for f in folders]

    def path(self, name: str) -> Path:
        """The file of model `name` (TASK/NAME, or an absolute path without .npz); KeyError for a task
        without a models folder."""
        if os.path.isabs(name):
            return Path(name + ".npz")
        for folder in self.first:
            if MODEL_NAME_PATTERN.match(name) and (folder / f"{name.split('/')[1]}.npz").is_file():
                return folder / f"{name.split('/')[1]}.npz"
        if not MODEL_NAME_PATTERN.match(name):
            raise ValueError(f"model names are TASK/NAME, got {name!r}")
        task, model = name.split("/")
        if task not in self.folders:
            raise KeyError(
                f"no task {task!r} keeps models; tasks with models: {', '.join(self.folders) or 'none'}"
            )
        return self.folders[task] / f"{model}.npz"

    def names(self) -> list[str]:
        """Every stored model's name ("cutting/saw_position", ...)."""
        stored = {f"{task}/{f.stem}" for task, folder in self.folders.items() for f in folder.glob("*.npz")}
        user = [f.stem for folder in self.first for f in folder.glob("*.npz")]
        stored |= {f"{task}/{stem}" for task in self.folders for stem in user}
        return sorted(stored)

    def describe(self, name: str) -> str:
        """Where model `name` is (or would be) stored, as messages show it (relative to the project)."""
        try:
            path = self.path(name)
        except (KeyError, ValueError):
            return name
        try:
            return str(path.relative_to(_PROJECT_ROOT))
        except ValueError:
            return str(path)

    def problem(self, name: str, expected_type: str | None = None) -> str | None:
        """What keeps the file of model `name` from loading (not a model file, truncated, another
        format version or model type, inconsistent dimensions, non-finite numbers), or None. Each
        file is opened once per change (cached by size and modification time)."""
        path = self.path(name)
        try:
            info = path.stat()
        except OSError as exc:
            return f"cannot be read ({exc.strerror})"
        return _file_problem(str(path), info.st_size, info.st_mtime_ns, expected_type)

    def load(self, name: str, expected_type: str | None = None) -> Any:
        """The model `name`, loaded from its file (`skills.learning.io.load_model`)."""
        from skills.learning.io import load_model

        return load_model(str(self.path(name)), expected_type=expected_type)


@functools.lru_cache(maxsize=256)
def _file_problem(path: str, size: int, mtime_ns: int, expected_type: str | None) -> str | None:
    import numpy as np

    from skills.learning.io import load_model

    if not Path(path).is_file():
        return "is not a regular file"
    try:
        load_model(path, expected_type=expected_type)
        with np.load(path, allow_pickle=False) as f:
            for key in f.files:
                array = f[key]
                if array.dtype.kind in "fc" and not np.isfinite(array).all():
                    return f"array '{key}' holds NaN or infinite numbers"
    except Exception as exc:  # noqa: BLE001 (any failure of a damaged file is reported, never raised)
        text = str(exc).replace(path, "").strip(": ") or type(exc).__name__
        return f"cannot be loaded ({type(exc).__name__}: {text[:200]})"
    return None


@functools.cache
def model_store() -> ModelStore:
    """The store of the registered tasks' models folders."""
    from skills.tasks import registered_tasks

    return ModelStore(
        {name: t.models_dir for name, t in registered_tasks().items() if t.models_dir is not None}
    )
