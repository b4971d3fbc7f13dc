"""Shared parts of the comparison tests' run doubles: a run folder written as `execute` writes it,
and a tree file with empty object files beside it (the runs are faked: nothing simulates)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np


def write_run_folder(out_dir: str, ts: dict[str, np.ndarray], report: dict) -> dict:
    """timeseries.npz and report.json in a new `out_dir`; returns the report."""
    os.makedirs(out_dir)
    np.savez(os.path.join(out_dir, "timeseries.npz"), **ts)
    with open(os.path.join(out_dir, "report.json"), "w") as handle:
        json.dump(report, handle)
    return report


def tree_with_objects(folder: Path, name: str, text: str, objects=("potato", "carrot")) -> Path:
    """folder/NAME.yaml holding `text`, and an empty objects/OBJ.yaml per object beside it."""
    path = folder / f"{name}.yaml"
    path.write_text(text)
    (folder / "objects").mkdir()
    for obj in objects:
        (folder / "objects" / f"{obj}.yaml").write_text("")
    return path
