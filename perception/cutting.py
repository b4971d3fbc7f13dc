"""Cutting points and cutting pose from an oriented box (paper 000 section 3.1, Eq. 11-14).

Eq. 11  box vertices   P_i = (x_m, y_m) + R(theta) (+-w/2, +-h/2)
Eq. 12  cutting points Q_t = (1 - t) (P_0 + P_1)/2 + t (P_2 + P_3)/2,  t = k/(n-1), k = 0..n-1
Eq. 13  robot frame    X_t = R_rob_cam ((Q_t.x - c_x) d/f_x, (Q_t.y - c_y) d/f_y, d) + T_rob_cam
                       (see `perception.projection.pixel_to_robot`)
Eq. 14  direction      V_unit = (-L_y, L_x, 0) / sqrt(L_x^2 + L_y^2), L = X_t - X_0

Vertex order: P_0 = (-w/2, -h/2), P_1 = (-w/2, +h/2), P_2 = (+w/2, -h/2), P_3 = (+w/2, +h/2) in box
coordinates, so (P_0 + P_1)/2 and (P_2 + P_3)/2 are the midpoints of the two sides of length h and the
cutting points run along w. `CuttingSpec.along` chooses the long or the short side of the box, and
`span` restricts t to a sub-segment (the blade cannot cut at the very tips of a rounded object).

The cutting pose: the blade edge lies along V_unit (the cut plane contains V_unit and the vertical),
the tool z axis points down. Tool frame columns: x = V_unit, y = z x x, z = (0, 0, -1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.boxes import OrientedBox
from perception.transforms import quat_wxyz_from_matrix

__all__ = [
    "CuttingSpec",
    "box_vertices",
    "cutting_direction",
    "cutting_orientation",
    "cutting_parameters",
    "cutting_points_2d",
]


@dataclass(frozen=True)
class CuttingSpec:
    """Where to cut an object: n points along the long (or short) box axis, t within `span`."""

    n: int = 5
    along: str = "long"
    span: tuple[float, float] = (0.0, 1.0)
    reference_direction: tuple[float, float] = (1.0, 0.0)
    """The sign of V_unit is chosen so that V_unit . reference >= 0 (keeps the wrist away from flips)."""

    def __post_init__(self) -> None:
        if int(self.n) < 1:
            raise ValueError(f"CuttingSpec.n must be >= 1, got {self.n}")
        if self.along not in ("long", "short"):
            raise ValueError(f"CuttingSpec.along must be 'long' or 'short', got {self.along!r}")
        t0, t1 = self.span
        if not (0.0 <= t0 <= 1.0 and 0.0 <= t1 <= 1.0):
            raise ValueError(f"CuttingSpec.span must lie within [0, 1], got {self.span}")

    @staticmethod
    def from_mapping(m: dict | None) -> CuttingSpec:
        """From YAML: {n: 5, along: long, span: [0.2, 0.8], reference_direction: [1, 0]}."""
        m = dict(m or {})
        unknown = set(m) - {"n", "along", "span", "reference_direction"}
        if unknown:
            raise ValueError(
                f"cutting spec: unknown key(s) {sorted(unknown)}; use n, along, span, reference_direction"
            )
        kw: dict = {}
        if "n" in m:
            kw["n"] = int(m["n"])
        if "along" in m:
            kw["along"] = str(m["along"])
        if "span" in m:
            kw["span"] = tuple(float(x) for x in m["span"])
        if "reference_direction" in m:
            kw["reference_direction"] = tuple(float(x) for x in m["reference_direction"])
        return CuttingSpec(**kw)


def box_vertices(box: OrientedBox) -> np.ndarray:
    """Eq. 11: the 4 x 2 vertices P_0..P_3 of the box, ordered as in the module docstring."""
    c, s = np.cos(box.theta_rad), np.sin(box.theta_rad)
    R = np.array([[c, -s], [s, c]])
    signs = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
    local = signs * np.array([box.w / 2.0, box.h / 2.0])
    return box.centre + local @ R.T


def cutting_parameters(spec: CuttingSpec) -> np.ndarray:
    """The n values of t: k/(n-1) mapped into spec.span (the midpoint of the span when n = 1)."""
    t0, t1 = spec.span
    if spec.n == 1:
        return np.array([(t0 + t1) / 2.0])
    k = np.arange(spec.n) / (spec.n - 1)
    return t0 + (t1 - t0) * k


def cutting_points_2d(box: OrientedBox, spec: CuttingSpec) -> np.ndarray:
    """Eq. 12: n x 2 cutting points along the box's long (or short) axis."""
    b = box.canonical()
    if spec.along == "short":
        b = OrientedBox(b.x_m, b.y_m, b.h, b.w, b.theta_rad + np.pi / 2)
    P = box_vertices(b)
    a = (P[0] + P[1]) / 2.0
    e = (P[2] + P[3]) / 2.0
    t = cutting_parameters(spec)[:, None]
    return (1.0 - t) * a + t * e


def cutting_direction(points_robot: np.ndarray, reference_direction=(1.0, 0.0)) -> np.ndarray:
    """Eq. 14: unit horizontal vector perpendicular to L = X_last - X_0 (the line of cutting points).

    Needs at least two distinct points. The sign is chosen so that V . reference_direction >= 0.
    """
    X = np.atleast_2d(np.asarray(points_robot, dtype=float))
    if len(X) < 2:
        raise ValueError("cutting_direction needs at least two cutting points (set CuttingSpec.n >= 2)")
    L = X[-1] - X[0]
    norm = float(np.hypot(L[0], L[1]))
    if norm < 1e-9:
        raise ValueError("cutting_direction: the cutting points coincide in the horizontal plane")
    V = np.array([-L[1] / norm, L[0] / norm, 0.0])
    if V[:2] @ np.asarray(reference_direction, dtype=float) < 0:
        V = -V
    return V


def cutting_orientation(V_unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cutting pose rotation (3x3, columns x = V, y = z x x, z = down) and its quaternion w x y z."""
    x = np.asarray(V_unit, dtype=float)
    x = np.array([x[0], x[1], 0.0]) / np.hypot(x[0], x[1])
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)
    return R, quat_wxyz_from_matrix(R)
