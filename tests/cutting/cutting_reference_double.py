"""Test double: the cutting model's step and the cutting hook as they were composed in Python before
they were compiled into `advance_cuts` and `hook_step`, to check those bit for bit."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from sim.tasks.cutting.hook_kernels import apply_wrench, edge_in_object
from sim.tasks.cutting.model import MIN_EDGE_ACROSS, Cut, CuttingModel
from sim.tasks.cutting.strips import cut_step


class ReferenceCuttingDouble:
    """`CuttingModel.advance_wrench` as Python glue around the compiled `cut_step` (own cut list)."""

    def __init__(self, model: CuttingModel):
        self.material, self.blade, self.numerics = model.material, model.blade, model.numerics
        self.params = model._params.copy()
        self.out = np.zeros_like(model._out)
        self.cuts: list[Cut] = []
        self.fracture_energy_J = self.torn_energy_J = 0.0
        self.misaligned_steps = 0
        self.in_contact = False

    def _edge_in_bounds(self, p, e, half_len):
        shape = self.material.shape
        for s in (-half_len, 0.0, half_len):
            x, y, z = p + s * e
            if abs(x) <= 0.5 * shape.length_m and abs(y) <= shape.max_half_width_m and z <= shape.height_m:
                return True
        return False

    def _find_cut(self, x_m):
        best, best_d = None, self.numerics.plane_tolerance_m
        for c in self.cuts:
            d = abs(c.x_m - x_m)
            if d <= best_d:
                best, best_d = c, d
        return best

    def advance_wrench(self, p, e, v, w_ang, dt_s, edge_mass_kg=math.inf):
        self.in_contact = False
        shape = self.material.shape
        half_len = 0.5 * self.blade.edge_length_m
        px, py, pz = p.tolist()
        ex, ey, ez = e.tolist()
        if pz - half_len * abs(ez) > shape.height_m:
            return None
        if abs(ey) < MIN_EDGE_ACROSS:
            if self._edge_in_bounds(p, e, half_len):
                self.misaligned_steps += 1
            return None
        s_mid = min(max(-py / ey, -half_len), half_len)
        x_mid = px + s_mid * ex
        cut = self._find_cut(x_mid)
        new_cut = cut is None
        if new_cut:
            section = shape.section(x_mid)
            if section is None:
                return None
            cut = Cut.through(x_mid, section, self.numerics.n_cells)
        out = self.out
        cut_step(cut.strips, cut.geometry, p, e, v, w_ang, self.params, dt_s, edge_mass_kg, out)
        if new_cut:
            if out[17] == 0.0:
                return None
            self.cuts.append(cut)
        if out[16] == 0.0:
            return None
        self.fracture_energy_J += float(out[14])
        self.torn_energy_J += float(out[18])
        self.in_contact = True
        return out


def reference_hook_step(m, d, site, body, R, origin, model: ReferenceCuttingDouble, applied, dt_s):
    """The hook's near-object step through the Python bindings; returns (wrench or None, |force|)."""
    nv = m.nv
    jacp, jacr = np.zeros((3, nv)), np.zeros((3, nv))
    minv_jt_u, jt_u = np.zeros((1, nv)), np.zeros((1, nv))
    p, v, w, E, e = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros((3, 3)), np.zeros(3)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_jacSite(m, d, jacp, jacr, site)
    finite = edge_in_object(d.site_xpos[site], d.site_xmat[site], jacp, jacr, d.qvel, R, origin, p, E, v, w,
                            jt_u, e)
    assert math.isfinite(finite)
    mujoco.mj_solveM(m, d, minv_jt_u, jt_u)
    inverse_mass = float(jt_u[0] @ minv_jt_u[0])
    edge_mass_kg = 1.0 / inverse_mass if inverse_mass > 0.0 else math.inf
    out = model.advance_wrench(p, e, v, w, dt_s, edge_mass_kg)
    force = apply_wrench(R, np.zeros(6) if out is None else out, d.site_xpos[site], d.xipos[body], applied,
                         d.xfrc_applied[body])
    return out, force
