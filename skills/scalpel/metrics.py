"""The scalpel task's report columns and when the simulator's record contradicts a run's status."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

COMPARISON_COLUMNS: tuple[str, ...] = (
    "depth_reached",
    "cut_depth_m",
    "cut_depth_max_m",
    "cut_length_m",
    "force_rmse_N",
    "tank_energy_min_J",
    "tank_drawn_J",
    "tank_overdrawn_J",
    "tank_held_s",
)


def contradiction(report: Mapping[str, Any]) -> str | None:
    """A sentence when the simulator's depth_reached contradicts the run's status."""
    task = (report.get("metrics") or {}).get("task") or {}
    reached = task.get("depth_reached")
    if not isinstance(reached, bool) or reached == (report.get("status") == "SUCCESS"):
        return None
    depth = task.get("cut_depth_m")
    depth_mm = f"{1e3 * depth:.2f} mm" if isinstance(depth, int | float) else "-"
    if report.get("status") == "SUCCESS":
        return f"the tree reported SUCCESS, but the simulator's cut is only {depth_mm} deep"
    return f"the tree reported {report.get('status')}, but the simulator's cut reached its depth ({depth_mm})"
