"""The plate as the robot knows it (CAD or measured): four vertices -> plate frame, outline, strokes.

Plate frame: the best-fit plane through the vertices (SVD), normal n pointing up; u = base x projected
onto the plane (the stroke direction, as in the paper's strokes along x), v = n x u; origin at the
vertices' centroid. Strokes tile the plate across v (section 5.4): with roller width w and overlap
o, n = ceil((V - w) / (w (1 - o))) + 1 lanes spaced evenly so that the first and last lane's roller
edges lie on the plate's edges; each lane's stroke spans the outline's extent in u over the lane's
band, and consecutive strokes alternate direction (forward and back).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TilingParams:
    roller_width_m: float = 0.04
    overlap: float = 0.2
    """Fraction of the roller width neighbouring lanes share (at least; the spacing is evened out)."""


@dataclass(frozen=True)
class Stroke:
    """One motion primitive's task variables: start and goal on the plate (u, v in m)."""

    start_uv_m: np.ndarray
    goal_uv_m: np.ndarray

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.goal_uv_m - self.start_uv_m))


@dataclass(frozen=True)
class Plate:
    rotation: np.ndarray
    """Columns u, v, n in the base frame."""
    origin_m: np.ndarray
    outline_uv_m: np.ndarray

    @classmethod
    def from_vertices(cls, vertices_m, where: str = "plate") -> Plate:
        P = np.asarray(vertices_m, dtype=float)
        if P.shape != (4, 3) or not np.isfinite(P).all():
            raise ValueError(f"{where}: vertices_m must be four [x, y, z] points in m, got shape {P.shape}")
        origin = P.mean(axis=0)
        n = np.linalg.svd(P - origin)[2][2]
        n = n if n[2] >= 0 else -n
        if n[2] < 0.2:
            raise ValueError(f"{where}: the plate is tilted more than 78 deg from horizontal")
        u = np.array([1.0, 0.0, 0.0]) - n[0] * n
        u /= np.linalg.norm(u)
        R = np.column_stack([u, np.cross(n, u), n])
        return cls(R, origin, (P - origin) @ R[:, :2])

    def to_base(self, uvw_m: np.ndarray) -> np.ndarray:
        """Plate coordinates (..., 3) -> base-frame points."""
        return self.origin_m + np.asarray(uvw_m) @ self.rotation.T

    def to_plate(self, p_m: np.ndarray) -> np.ndarray:
        return (np.asarray(p_m) - self.origin_m) @ self.rotation

    @property
    def tool_rotation(self) -> np.ndarray:
        """The roller normal to the plate: tool z = -n (into the plate), tool x = u (rolling), y = -v."""
        u, v, n = self.rotation.T
        return np.column_stack([u, -v, -n])

    def strokes(self, params: TilingParams) -> list[Stroke]:
        """The lanes' strokes, alternating direction (module doc)."""
        w = params.roller_width_m
        v_lo, v_hi = self.outline_uv_m[:, 1].min(), self.outline_uv_m[:, 1].max()
        span = v_hi - v_lo
        if span <= w:
            lanes = np.array([0.5 * (v_lo + v_hi)])
        else:
            n = int(np.ceil((span - w) / (w * (1.0 - params.overlap)) - 1e-9)) + 1
            lanes = v_lo + 0.5 * w + np.arange(n) * (span - w) / (n - 1)
        out = []
        for k, v in enumerate(lanes):
            u0, u1 = self._u_extent(max(v - 0.5 * w, v_lo), min(v + 0.5 * w, v_hi))
            a, b = (u0, u1) if k % 2 == 0 else (u1, u0)
            out.append(Stroke(np.array([a, v]), np.array([b, v])))
        return out

    def _u_extent(self, v0: float, v1: float) -> tuple[float, float]:
        """Smallest and largest u of the outline within the band v0 <= v <= v1."""
        poly = self.outline_uv_m
        us = [p[0] for p in poly if v0 <= p[1] <= v1]
        for k in range(len(poly)):
            a, b = poly[k], poly[(k + 1) % len(poly)]
            for v in (v0, v1):
                if (a[1] - v) * (b[1] - v) <= 0.0 and a[1] != b[1]:
                    us.append(a[0] + (v - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
        return min(us), max(us)
