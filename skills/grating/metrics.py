"""The grating task's report columns, and when the simulator's record contradicts a run's status."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

COMPARISON_COLUMNS: tuple[str, ...] = (
    "passes",
    "successful_passes",
    "sp_ratio",
    "grated_mass_g",
    "h_ratio",
    "broken",
    "in_bowl",
)
"""`metrics.task` keys (simulator truth): passes and successful passes over the blade rows, their
ratio (0-1), grated mass (g), grated share of the vegetable's length, whether it broke, whether the
remains were released over the bowl."""


def contradiction(report: Mapping[str, Any]) -> str | None:
    """A sentence when the tree reported SUCCESS but the vegetable broke or its remains are not in the
    bowl."""
    task = (report.get("metrics") or {}).get("task") or {}
    if report.get("status") != "SUCCESS" or "in_bowl" not in task:
        return None
    if task.get("broken"):
        return "the tree reported SUCCESS, but the simulator's vegetable broke on the grater"
    if not task.get("in_bowl"):
        return "the tree reported SUCCESS, but the simulator's remains did not land in the bowl"
    return None
