"""The ply on the plate: a grid of cells consolidated by the roller's contact pressure.

The uncured prepreg ply is a thin compliant layer on a rigid plate, modelled as a Winkler foundation
of modulus k_f = E_c / h (compaction modulus E_c of the uncured ply, thickness h). A cylinder of
radius R pressed by a normal force N over a contact width w sinks by delta into the layer; the
patch is 2a long along the rolling direction with a = sqrt(2 R delta), and the foundation's
pressure integrates to N / w = (2/3) k_f a^3 / R, so

    a = (3 N R / (2 w k_f))^(1/3),      p = N / (2 a w)   (mean contact pressure).

A cell is consolidated when the patch passes over its centre with p inside the band
[pressure_min_Pa, pressure_max_Pa] (the ply tacks to the plate and the air is squeezed out), left as
it was below the band, and marked damaged above it (fibres distorted, resin squeezed out); a damaged
cell is never counted as consolidated. The band is a property of the material, not of the run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlyParams:
    """Material and grid of the ply (defaults: one ply of uncured carbon/epoxy prepreg)."""

    thickness_m: float = 0.25e-3
    compaction_modulus_Pa: float = 2.0e6
    pressure_min_Pa: float = 50.0e3
    pressure_max_Pa: float = 400.0e3
    cell_m: float = 0.005

    def __post_init__(self) -> None:
        if not 0.0 < self.pressure_min_Pa < self.pressure_max_Pa:
            raise ValueError(
                "ply: need 0 < pressure_min_Pa < pressure_max_Pa, got "
                f"{self.pressure_min_Pa} and {self.pressure_max_Pa}"
            )
        if self.thickness_m <= 0.0 or self.compaction_modulus_Pa <= 0.0 or self.cell_m <= 0.0:
            raise ValueError("ply: thickness_m, compaction_modulus_Pa and cell_m must be positive")

    @property
    def foundation_modulus_Pa_m(self) -> float:
        """k_f = E_c / h (pressure per unit sink)."""
        return self.compaction_modulus_Pa / self.thickness_m


def contact_patch(
    normal_force_N: float, radius_m: float, width_m: float, params: PlyParams
) -> tuple[float, float]:
    """(half length a in m, mean pressure p in Pa) of a cylinder on the Winkler layer (module doc)."""
    if normal_force_N <= 0.0:
        return 0.0, 0.0
    a = (3.0 * normal_force_N * radius_m / (2.0 * width_m * params.foundation_modulus_Pa_m)) ** (1.0 / 3.0)
    return a, normal_force_N / (2.0 * a * width_m)


class PlyGrid:
    """Cells of size `cell_m` over a convex polygon given in plate coordinates (u, v)."""

    def __init__(self, polygon_uv: np.ndarray, params: PlyParams) -> None:
        self.params = params
        poly = np.asarray(polygon_uv, dtype=float)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        c = params.cell_m
        self.origin_uv = lo
        self.shape = (max(1, int(np.ceil((hi[0] - lo[0]) / c))), max(1, int(np.ceil((hi[1] - lo[1]) / c))))
        iu, iv = np.meshgrid(np.arange(self.shape[0]), np.arange(self.shape[1]), indexing="ij")
        self.centres_uv = np.stack([lo[0] + (iu + 0.5) * c, lo[1] + (iv + 0.5) * c], axis=-1)
        self.inside = _inside_convex(poly, self.centres_uv)
        self.consolidated = np.zeros(self.shape, dtype=bool)
        self.damaged = np.zeros(self.shape, dtype=bool)
        self.passes = np.zeros(self.shape, dtype=np.int32)

    def press(
        self,
        centre_uv: np.ndarray,
        roll_uv: np.ndarray,
        axle_uv: np.ndarray,
        half_length_m: float,
        width_m: float,
        pressure_Pa: float,
    ) -> None:
        """Apply a patch centred at `centre_uv`, 2 half_length_m along `roll_uv`, width_m along `axle_uv`."""
        c, p = self.params.cell_m, self.params
        reach = 0.5 * width_m + half_length_m + c
        lo = np.floor((centre_uv - reach - self.origin_uv) / c).astype(int)
        hi = np.ceil((centre_uv + reach - self.origin_uv) / c).astype(int)
        i0, j0 = max(lo[0], 0), max(lo[1], 0)
        i1, j1 = min(hi[0], self.shape[0]), min(hi[1], self.shape[1])
        if i0 >= i1 or j0 >= j1:
            return
        d = self.centres_uv[i0:i1, j0:j1] - centre_uv
        under = (np.abs(d @ roll_uv) <= half_length_m) & (np.abs(d @ axle_uv) <= 0.5 * width_m)
        under &= self.inside[i0:i1, j0:j1]
        if not under.any():
            return
        self.passes[i0:i1, j0:j1] += under
        if pressure_Pa > p.pressure_max_Pa:
            self.damaged[i0:i1, j0:j1] |= under
        elif pressure_Pa >= p.pressure_min_Pa:
            self.consolidated[i0:i1, j0:j1] |= under

    def band(self, pressure_Pa: float) -> int:
        """-1 below the consolidation band, 0 inside it, 1 above it (damaging)."""
        p = self.params
        return -1 if pressure_Pa < p.pressure_min_Pa else (1 if pressure_Pa > p.pressure_max_Pa else 0)

    @property
    def coverage(self) -> float:
        """Fraction of the ply's cells consolidated and not damaged."""
        good = self.consolidated & ~self.damaged & self.inside
        return float(good.sum() / max(1, self.inside.sum()))

    @property
    def damaged_fraction(self) -> float:
        return float((self.damaged & self.inside).sum() / max(1, self.inside.sum()))


def _inside_convex(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (..., 2) inside (or on) the convex polygon `poly` (M, 2), either winding."""
    signs = []
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        e = b - a
        r = points - a
        signs.append(e[0] * r[..., 1] - e[1] * r[..., 0])
    s = np.stack(signs)
    tol = 1e-12
    return np.all(s >= -tol, axis=0) | np.all(s <= tol, axis=0)
