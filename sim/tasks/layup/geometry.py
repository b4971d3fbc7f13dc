"""A plate's frame and outline from its four vertices (the physical plate the simulator builds).

The best-fit plane through the vertices (SVD) gives the normal n (pointing up); the plate axes are
u = base x projected onto the plane (the stroke direction), v = n x u, and the origin is the
vertices' centroid. The outline is the vertices in (u, v), in the order given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlateGeometry:
    rotation: np.ndarray
    """Columns u, v, n in the base frame."""
    origin_m: np.ndarray
    outline_uv_m: np.ndarray
    """(4, 2) vertices in plate coordinates."""

    @classmethod
    def from_vertices(cls, vertices_m, where: str = "plate") -> PlateGeometry:
        P = np.asarray(vertices_m, dtype=float)
        if P.shape != (4, 3) or not np.isfinite(P).all():
            raise ValueError(f"{where}: vertices_m must be four [x, y, z] points in m, got shape {P.shape}")
        origin = P.mean(axis=0)
        n = np.linalg.svd(P - origin)[2][2]
        n = n if n[2] >= 0 else -n
        if n[2] < 0.2:
            raise ValueError(
                f"{where}: the plate is tilted more than 78 deg from horizontal (normal {n.round(3)})"
            )
        u = np.array([1.0, 0.0, 0.0]) - n[0] * n
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        R = np.column_stack([u, v, n])
        outline = (P - origin) @ R[:, :2]
        return cls(R, origin, outline)

    def to_plate(self, p_m: np.ndarray) -> np.ndarray:
        """Base-frame point -> plate coordinates (u, v, n)."""
        return (np.asarray(p_m) - self.origin_m) @ self.rotation
