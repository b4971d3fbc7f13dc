"""Scalpel cutting of a sheet: an inclined straight edge that cuts a groove, by fracture energy.

Geometry (world frame, the cut along +x): the edge is a straight segment of length `edge_length_m`
from the tool-centre point (its lowest, rearmost point) forward and up at `edge_angle_rad` to the
sheet surface, in the tool's x-z plane (the belly of a No. 10 blade). The groove already cut is a
depth profile g(x) on cells of `cell_m` along the cut line; the edge acts on the cells whose centres
lie under it, each with the edge length over it (cell / cos(theta)).

Contact: wherever the edge lies deeper than the groove, the material pushes on it along the edge
normal n = (-sin theta, 0, cos theta) (back and up) with a line load q (N per m of edge). Below the
fracture load the material is elastic (a penalty line stiffness, numerical, with damping); at
q = G_c(v) the crack grows (the groove deepens) so that q stays at G_c(v). The toughness rises
with the edge's speed, G_c(v) = G_c,0 (1 + |v| / v_ref) (rate-dependent fracture of polymers and
foams; v_ref = `toughness_speed_m_s`, a stated assumption), which also makes the feed speed under a
given force determinate (a rate-independent drag would balance one force at any speed).
Energy balance of a steady cut at depth d: F_x = -G_c d (the new surface d per unit advance),
F_z = G_c d cot(theta) (the same normal force's vertical part): the material acts like a "cutting
spring" of G_c cot(theta) N/m in depth while the blade advances. Coulomb friction on the edge
(friction x normal force) and on the flanks (friction x flank pressure x wetted area) opposes the
motion, regularised below 1 mm/s. No lateral forces (the blade plane is the
cut plane). Pure numpy: the demonstrator and the MuJoCo hook step the same model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.tasks.scalpel.materials import SheetMaterial


@dataclass(frozen=True)
class EdgeGeometry:
    edge_length_m: float = 0.02
    edge_angle_rad: float = math.radians(45.0)


@dataclass(frozen=True)
class SheetNumerics:
    line_stiffness_N_m2: float = 5e7
    """Penalty stiffness of the elastic load per m of edge (numerical; elastic deflection G_c / it)."""
    line_damping_N_s_m2: float = 5e4
    slip_speed_m_s: float = 1e-3
    cell_m: float = 1e-4
    toughness_speed_m_s: float = 0.02
    """v_ref of the rate-dependent toughness G_c (1 + |v| / v_ref) (an assumption, see module doc)."""


@dataclass
class SheetCut:
    """The sheet at x in [x_min, x_max], surface at `surface_z_m`, and its groove (state)."""

    material: SheetMaterial
    x_min_m: float
    x_max_m: float
    surface_z_m: float
    edge: EdgeGeometry = field(default_factory=EdgeGeometry)
    numerics: SheetNumerics = field(default_factory=SheetNumerics)

    def __post_init__(self) -> None:
        n = int(math.ceil((self.x_max_m - self.x_min_m) / self.numerics.cell_m))
        self.groove_m = np.zeros(n)
        self.engaged = False
        self.depth_m = 0.0

    def cell_x(self) -> np.ndarray:
        return self.x_min_m + (np.arange(len(self.groove_m)) + 0.5) * self.numerics.cell_m

    def step(self, tip_m: np.ndarray, edge_dir: np.ndarray, velocity_m_s: np.ndarray) -> np.ndarray:
        """Force (N, world) on the blade for one step with the edge from `tip_m` along unit `edge_dir`
        (x-z components used) moving at `velocity_m_s`; updates the groove."""
        mat, num = self.material, self.numerics
        ux, uz = float(edge_dir[0]), float(edge_dir[2])
        norm = math.hypot(ux, uz)
        force = np.zeros(3)
        self.engaged = False
        self.depth_m = max(0.0, self.surface_z_m - float(tip_m[2]))
        if norm < 1e-9 or self.depth_m <= 0.0:
            return force
        ux, uz = ux / norm, uz / norm
        if ux <= 1e-6:
            return force  # an edge without a forward run: not a cutting pose this model covers
        # the cells under the edge (centres from the tip forward to the edge's end), edge depth there
        reach = self.edge.edge_length_m * ux
        i0 = max(0, int(math.ceil((tip_m[0] - self.x_min_m) / num.cell_m - 0.5)))
        last = int(math.floor((tip_m[0] + reach - self.x_min_m) / num.cell_m - 0.5))
        i1 = min(len(self.groove_m), last + 1)
        if i1 <= i0:
            return force
        cells = np.arange(i0, i1)
        xs = self.x_min_m + (cells + 0.5) * num.cell_m
        depth = self.surface_z_m - (tip_m[2] + (xs - tip_m[0]) * (uz / ux))
        inside = depth > 0.0
        if not inside.any():
            return force
        cells, depth = cells[inside], np.minimum(depth[inside], mat.thickness_m)
        w = np.full(len(cells), num.cell_m / ux)  # edge length per cell
        nx, nz = -uz, ux  # normal of the edge, back and up for an edge rising forward
        if nz < 0.0:
            nx, nz = -nx, -nz
        cos_n = nz  # vertical penetration -> normal penetration
        penetration = np.maximum(depth - self.groove_m[cells], 0.0) * cos_n
        v_n = -(velocity_m_s[0] * nx + velocity_m_s[2] * nz)  # approach speed into the material
        q = num.line_stiffness_N_m2 * penetration + np.where(penetration > 0.0,
                                                              num.line_damping_N_s_m2 * v_n, 0.0)
        q = np.clip(q, 0.0, None)
        speed = math.hypot(float(velocity_m_s[0]), float(velocity_m_s[2]))
        G_c = mat.cutting_toughness_J_m2 * (1.0 + speed / num.toughness_speed_m_s)
        yielding = num.line_stiffness_N_m2 * penetration > G_c
        if yielding.any():
            q = np.where(yielding, G_c, np.minimum(q, G_c))
            new_depth = depth - G_c / (num.line_stiffness_N_m2 * cos_n)
            np.maximum.at(self.groove_m, cells[yielding], new_depth[yielding])
        F_n = float(np.dot(q, w))
        self.engaged = True
        force[0] += F_n * nx
        force[2] += F_n * nz
        # friction: on the edge (normal force) and on the wetted flanks (two faces), against the motion
        v = np.array([velocity_m_s[0], 0.0, velocity_m_s[2]])
        if speed > 0.0:
            scale = math.tanh(speed / num.slip_speed_m_s) / speed
            flank_area = 2.0 * float(np.dot(depth, w)) * abs(ux)
            drag = mat.friction * (F_n + mat.flank_pressure_Pa * flank_area)
            force -= drag * scale * v
        return force

    def cut_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """(cell centres x, groove depth) in m."""
        return self.cell_x(), self.groove_m.copy()
