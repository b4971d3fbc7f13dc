"""The layup task's report columns, and when the simulator's ply contradicts a run's status."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

COVERAGE_MIN = 0.98
COMPARISON_COLUMNS: tuple[str, ...] = (
    "coverage",
    "damaged_fraction",
    "tracking_max_m",
    "orientation_max_rad",
    "contact_force_mean_N",
)


def contradiction(report: Mapping[str, Any]) -> str | None:
    """A sentence when the tree reported SUCCESS but the ply is not covered or is damaged."""
    task = (report.get("metrics") or {}).get("task") or {}
    coverage = task.get("coverage")
    if report.get("status") != "SUCCESS" or not isinstance(coverage, int | float):
        return None
    if coverage < COVERAGE_MIN:
        return (
            f"the tree reported SUCCESS, but the simulator's ply is only {100 * coverage:.1f} % consolidated"
        )
    if task.get("damaged_fraction", 0.0) > 0.0:
        return f"the tree reported SUCCESS, but {100 * task['damaged_fraction']:.2f} % of the ply is damaged"
    return None
