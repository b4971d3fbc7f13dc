"""Test double: the cutting model's step and the cutting hook as they were composed in Python (and
the hook's frame arithmetic as it was written) before they were compiled into `advance_cuts`,
`try_new_cut` and `hook_step`, to check those bit for bit. Plain Python floats do the same IEEE
arithmetic as the compiled code (numba without fast-math)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from sim.tasks.cutting.model import MIN_EDGE_ACROSS, Cut, CuttingModel
from sim.tasks.cutting.strips import cut_step


def previous_edge_in_object(site_pos, site_mat, jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e):
    """`sim.tasks.cutting.hook_kernels.edge_in_object` as it was written (lists for the sums)."""
    nv = qvel.shape[0]
    vw = [0.0] * 6
    for i in range(3):
        sv, sw = 0.0, 0.0
        for k in range(nv):
            sv += jacp[i, k] * qvel[k]
            sw += jacr[i, k] * qvel[k]
        vw[i], vw[3 + i] = sv, sw
    check = 0.0
    for i in range(3):
        sp, sv, sw = 0.0, 0.0, 0.0
        for k in range(3):
            sp += R[k, i] * (site_pos[k] - origin[k])
            sv += R[k, i] * vw[k]
            sw += R[k, i] * vw[3 + k]
        p[i], v[i], w[i] = sp, sv, sw
        check += sp * sp + sv * sv + sw * sw
        for c in range(3):
            s = 0.0
            for k in range(3):
                s += R[k, i] * site_mat[3 * k + c]
            E[i, c] = s if c == 0 else -s
    for i in range(3):
        check += E[i, 0] * E[i, 0]
        e[i] = E[i, 0]
    u = [0.0] * 3
    for i in range(3):
        s = 0.0
        for k in range(3):
            s += R[i, k] * E[k, 0]
        u[i] = s
    for j in range(nv):
        jt_u[0, j] = jacp[0, j] * u[0] + jacp[1, j] * u[1] + jacp[2, j] * u[2]
    return check


def previous_apply_wrench(R, wrench_obj, site_pos, com, applied, xfrc):
    """`sim.tasks.cutting.hook_kernels.apply_wrench` as it was written (lists for the sums)."""
    f = [0.0] * 3
    t = [0.0] * 3
    for i in range(3):
        sf, st = 0.0, 0.0
        for k in range(3):
            sf += R[i, k] * wrench_obj[k]
            st += R[i, k] * wrench_obj[3 + k]
        f[i], t[i] = sf, st
    rx, ry, rz = site_pos[0] - com[0], site_pos[1] - com[1], site_pos[2] - com[2]
    t[0] += ry * f[2] - rz * f[1]
    t[1] += rz * f[0] - rx * f[2]
    t[2] += rx * f[1] - ry * f[0]
    for i in range(3):
        xfrc[i] += f[i] - applied[i]
        xfrc[3 + i] += t[i] - applied[3 + i]
        applied[i], applied[3 + i] = f[i], t[i]
    return math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])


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
    finite = previous_edge_in_object(d.site_xpos[site], d.site_xmat[site], jacp, jacr, d.qvel, R, origin,
                                     p, E, v, w, jt_u, e)
    assert math.isfinite(finite)
    mujoco.mj_solveM(m, d, minv_jt_u, jt_u)
    inverse_mass = float(jt_u[0] @ minv_jt_u[0])
    edge_mass_kg = 1.0 / inverse_mass if inverse_mass > 0.0 else math.inf
    out = model.advance_wrench(p, e, v, w, dt_s, edge_mass_kg)
    force = previous_apply_wrench(R, np.zeros(6) if out is None else out, d.site_xpos[site], d.xipos[body],
                                  applied, d.xfrc_applied[body])
    return out, force
