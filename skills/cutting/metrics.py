"""The cutting task's report columns: what `hybridtree compare` tables, and when the simulator's record
of the cut contradicts a run's status."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

COMPARISON_COLUMNS: tuple[str, ...] = (
    "cut_through",
    "cut_depth_m",
    "cut_fraction",
    "cut_through_time_s",
    "cutting_force_max_N",
)
"""Task metrics (report metrics.task) shown in a comparison table when any run reports them."""


def contradiction(report: Mapping[str, Any]) -> str | None:
    """A sentence when the simulator's cut_through (ground truth) contradicts the run's status."""
    task = (report.get("metrics") or {}).get("task") or {}
    through = task.get("cut_through")
    if not isinstance(through, bool) or through == (report.get("status") == "SUCCESS"):
        return None
    if report.get("status") == "SUCCESS":
        return (
            "the tree reported SUCCESS, but the simulator's cut is not through "
            f"(cut_fraction {_num(task.get('cut_fraction'))})"
        )
    return (
        f"the tree reported {report.get('status')}, but the simulator's cut is through "
        f"(at {_num(task.get('cut_through_time_s'))} s of {_num(report.get('sim_time_s'))} s)"
    )


def _num(value: Any) -> str:
    """As the comparison table prints numbers: 4 significant digits, '-' when missing."""
    if value is None:
        return "-"
    return f"{value:.4g}" if isinstance(value, int | float) and not isinstance(value, bool) else str(value)
