"""Cutting frames (paper 000 section 4.2): start point and end point, both aligned with the cut.

A cutting frame has x along the blade edge (the horizontal cutting direction V_unit of Eq. 14,
signed so that x points away from the robot base: the knife's tip), z up and y = z x x. The end
point is the cutting point projected onto the board; the start point is where the tool is when the
cut begins. The knife is held with its TCP frame x along the edge and z down: R_tool = R_cut diag(1, -1, -1).
"""

from __future__ import annotations

import numpy as np

from skills.learning.tpgmm import Frame

TOOL_FROM_CUT = np.diag([1.0, -1.0, -1.0])
"""Knife orientation in the cutting frame (x along the edge, z down)."""


def cut_rotation(direction: np.ndarray) -> np.ndarray:
    """Cutting-frame rotation from a horizontal blade direction (any sign, any length)."""
    v = np.asarray(direction, dtype=float).reshape(3).copy()
    v[2] = 0.0
    n = float(np.linalg.norm(v))
    if not n > 1e-9:
        raise ValueError(f"cutting direction {direction!r} has no horizontal component")
    v /= n
    if v[0] < 0.0:
        v = -v  # the edge is a line: hold the knife with its tip away from the robot
    z = np.array([0.0, 0.0, 1.0])
    return np.column_stack([v, np.cross(z, v), z])


def task_frames(start_m: np.ndarray, end_m: np.ndarray, R_cut: np.ndarray) -> list[Frame]:
    """The two candidate frames of the position model: [start point, end point]."""
    return [Frame(R_cut, np.asarray(start_m, float)), Frame(R_cut, np.asarray(end_m, float))]
