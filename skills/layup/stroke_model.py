"""The stroke skill model: a DMP (paper 001 Eq. 14-18, Table 1) of one demonstrated stroke in plate
coordinates (u along the stroke, v across, w along the normal), generalised to any stroke.

The demonstration is the operator's commanded pose (the impedance equilibrium): hover, descend a
little below the surface (the small z motion that makes the contact force, F = K_n * depth), roll,
lift. A new stroke is a rollout from its start to its goal (u and v from the tiling, w the
demonstrated hover) over a duration scaled with its length, so the demonstrated rolling speed is
kept: u carries the (g - y0)-scaled forcing term (its shape stretched and, for a backward stroke,
mirrored), v and w have g = y0 and keep their demonstrated shape as it is (the press depth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.layup.plate import Stroke
from skills.learning.dmp import DMP


@dataclass(frozen=True)
class StrokeRollout:
    t_s: np.ndarray
    uvw_m: np.ndarray
    velocity_m_s: np.ndarray


class StrokeModel:
    """A DMP over (u, v, w) learned from one stroke (see module doc)."""

    def __init__(self, dmp: DMP) -> None:
        if dmp.n_dims != 3:
            raise ValueError(f"the stroke model is a 3-D DMP (u, v, w), got {dmp.n_dims} dimensions")
        self.dmp = dmp

    @property
    def demonstrated_length_m(self) -> float:
        return float(abs(self.dmp.goal[0] - self.dmp.y0[0]))

    @property
    def hover_m(self) -> float:
        """Height above the plate the demonstrated stroke starts and ends at."""
        return float(self.dmp.y0[2])

    @property
    def press_depth_m(self) -> float:
        """How far below the plate surface the demonstrated command went (positive)."""
        _, y, _ = self.dmp.rollout(dt_s=0.01)
        return float(-y[:, 2].min())

    def duration_s(self, stroke: Stroke) -> float:
        return self.dmp.duration_s * max(stroke.length_m, 1e-3) / max(self.demonstrated_length_m, 1e-3)

    def rollout(self, stroke: Stroke, dt_s: float = 0.01) -> StrokeRollout:
        y0 = np.array([stroke.start_uv_m[0], stroke.start_uv_m[1], self.dmp.y0[2]])
        goal = np.array([stroke.goal_uv_m[0], stroke.goal_uv_m[1], self.dmp.goal[2]])
        t, y, yd = self.dmp.rollout(y0=y0, goal=goal, duration_s=self.duration_s(stroke), dt_s=dt_s)
        return StrokeRollout(t, y, yd)
