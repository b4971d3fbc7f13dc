"""The per-step loop over the strips of a cut: fracture, friction and lateral restraint (compiled).

`cut_strips` does one time step of the cutting model for one cut plane: for every strip under the
blade edge it applies the Atkins pressing/slicing law with the elastic foundation ahead of the crack
front, advances the front, and adds up the blade-face friction and the cut walls' lateral restraint
into a resultant force and a moment about the edge site. It runs at the physics rate (1 kHz), so it
is compiled with numba when numba is available (a few microseconds per step instead of a few hundred
for the same computation in array form); without numba the same code runs as plain Python, slowly.
The physics is documented in `sim.tasks.cutting.model`; the outputs are laid out as in `OUT`.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


OUT = (
    "force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z", "push", "slice_y",
    "friction_y", "friction_z", "lateral_x", "engaged_m", "fracturing_m", "area_m2", "energy_J",
    "friction_power_W", "inside", "engaged", "torn_energy_J",
    "slice_torque_x", "slice_torque_z", "slice_damping", "cut_through", "slice_ratio",
)
"""Meaning of the entries of the output array of `cut_strips` (the last two: `cut_step`'s)."""
N_OUT = len(OUT)


@njit(cache=True)
def toughness_at(y, z, half_width, half_height, z_center, g_flesh, g_skin, skin_m, g_core, core_fraction):
    """Toughness at (y, z) of an elliptic section (same rule as `Material.toughness_at`).

    skin_m = 0 means no skin, core_fraction = 0 no core.
    """
    dz = z - z_center
    rho = math.sqrt((y / half_width) ** 2 + (dz / half_height) ** 2)
    g = g_flesh
    if core_fraction > 0.0 and rho < core_fraction:
        g = g_core
    if skin_m > 0.0:
        ray = math.sqrt(y * y + dz * dz) / rho if rho > 1e-9 else min(half_width, half_height)
        if (1.0 - rho) * ray < skin_m:
            g = g_skin
    return g


PARAMS = (
    "half_length", "blade_height", "g_flesh", "g_skin", "skin_m", "g_core", "core_fraction",
    "friction_per_area", "lateral_stiffness", "k", "c", "feed_min", "xi_max", "friction_speed",
    "lateral_tau", "final_ligament",
)
"""Entries of the `params` array of `cut_strips` (blade, material and numerics, fixed per model)."""
GEOMETRY = ("dy", "x_plane", "half_width", "half_height", "z_center")
"""Entries of the `geometry` array of `cut_strips` (fixed per cut)."""


@njit(cache=True)
def cut_strips(strips, geometry, p, e, v, w, params, out):
    """One step over the strips; updates the crack front in place and writes the sums into `out`.

    strips: 4 x n rows y, z_bottom, z_top, z_front; geometry, params: see GEOMETRY, PARAMS;
    p, e, v, w: edge-site position, edge direction, linear and angular velocity (object frame).
    """
    y, z_bottom, z_top, z_front = strips[0], strips[1], strips[2], strips[3]
    dy, x_plane, half_width = geometry[0], geometry[1], geometry[2]
    half_height, z_center = geometry[3], geometry[4]
    half_length, blade_height = params[0], params[1]
    g_flesh, g_skin, skin_m, g_core, core_fraction = params[2], params[3], params[4], params[5], params[6]
    friction_per_area, lateral_stiffness, k, c = params[7], params[8], params[9], params[10]
    feed_min, xi_max, friction_speed, lateral_tau, final_ligament = (
        params[11], params[12], params[13], params[14], params[15]
    )
    for j in range(out.shape[0]):
        out[j] = 0.0
    n = y.shape[0]
    for i in range(n):
        s = (y[i] - p[1]) / e[1]
        if abs(s) > half_length:
            continue
        rx, ry, rz = s * e[0], s * e[1], s * e[2]
        x_edge, z_edge = p[0] + rx, p[2] + rz
        if z_edge >= z_top[i]:
            continue
        out[16] += 1.0
        vx = v[0] + w[1] * rz - w[2] * ry
        vy = v[1] + w[2] * rx - w[0] * rz
        vz = v[2] + w[0] * ry - w[1] * rx
        fy = fz = 0.0
        # Pressing and slicing against the uncut ligament ahead of the front.
        delta = z_front[i] - z_edge
        if delta > 0.0 and z_front[i] > z_bottom[i] + 1e-9:
            out[17] += 1.0
            out[11] += dy
            feed = -vz
            xi = min(abs(vy) / max(feed, feed_min), xi_max)
            g_c = toughness_at(y[i], z_front[i], half_width, half_height, z_center,
                               g_flesh, g_skin, skin_m, g_core, core_fraction)
            g = g_c / (1.0 + xi * xi)
            push = min(max(k * delta + c * feed, 0.0), g) * dy
            fz += push
            out[6] += push
            if k * delta > g:  # fracture: the front advances with the edge
                out[12] += dy
                front = min(z_edge + g / k, z_front[i])
                if z_edge < z_bottom[i] + final_ligament:  # the last thin ligament tears
                    out[18] += g_c * (front - z_bottom[i]) * dy
                    front = z_bottom[i]
                out[14] += g_c * (z_front[i] - front) * dy
                z_front[i] = front
                if vy != 0.0:
                    f_slice = -math.copysign(xi * g * dy, vy)
                    fy += f_slice
                    out[7] += f_slice
                    out[19] -= rz * f_slice
                    out[20] += rx * f_slice
                    out[21] -= f_slice / vy  # its secant damping (N s/m, >= 0)
        # Blade faces inside the object: friction in the cut plane, restraint out of it.
        face_top = min(z_top[i], z_edge + blade_height)
        face_bottom = max(z_edge, z_bottom[i])
        area = max(face_top - face_bottom, 0.0) * dy
        out[13] += area
        f_lat = -lateral_stiffness * area * ((x_edge - x_plane) + lateral_tau * vx)
        speed = math.sqrt(vy * vy + vz * vz)
        fy_f = fz_f = 0.0
        if speed > 1e-12 and area > 0.0:
            fric = friction_per_area * area * math.tanh(speed / friction_speed) / speed
            fy_f, fz_f = -fric * vy, -fric * vz
            out[15] += fric * speed * speed
        out[8] += fy_f
        out[9] += fz_f
        out[10] += f_lat
        # Resultant, and moment about the edge site (edge forces at the edge, friction at the face centre).
        rz_face = 0.5 * (face_top + face_bottom) - p[2]
        out[0] += f_lat
        out[1] += fy + fy_f
        out[2] += fz + fz_f
        out[3] += ry * (fz + fz_f) - rz * fy - rz_face * fy_f
        out[4] += rz * f_lat - rx * (fz + fz_f)
        out[5] += rx * (fy + fy_f) - ry * f_lat
    return out


@njit(cache=True)
def cut_step(strips, geometry, p, e, v, w, params, dt_s, edge_mass_kg, out):
    """`cut_strips`, then what the model's step makes of its sums, in `out`:
    - the slice force applied linearly implicitly against the blade's apparent mass along the edge
      (`sim.tasks.cutting.model.CuttingModel.step`; none for an infinite mass);
    - cut_through: 1.0 when the front advanced this step and every strip is now cut through
      (it can only go through in a step that fractures);
    - slice_ratio: xi at the edge site (the cut's own strips use their local one)."""
    cut_strips(strips, geometry, p, e, v, w, params, out)
    if out[21] > 0.0 and edge_mass_kg < math.inf:
        keep = 1.0 / (1.0 + out[21] * dt_s / edge_mass_kg)
        out[1] -= (1.0 - keep) * out[7]  # the slice parts of force y, torques x and z
        out[3] -= (1.0 - keep) * out[19]
        out[5] -= (1.0 - keep) * out[20]
        out[7] *= keep
    if out[12] > 0.0:
        through = 1.0
        for i in range(strips.shape[1]):
            if not strips[3, i] <= strips[1, i] + 1e-9:
                through = 0.0
                break
        out[22] = through
    out[23] = min(abs(v[1]) / max(-v[2], params[11]), params[12])
    return out


def empty_out() -> np.ndarray:
    return np.zeros(N_OUT)


NO_CONTACT, CONTACT, NEW_CUT = 0, 1, 2
"""Results of `advance_cuts`: the blade touches nothing; it touches a cut (its wrench is in `out`);
no cut plane lies at the edge: the caller tries a new one at x = totals[4]."""
BOUNDS = ("length", "max_half_width", "height", "min_edge_across", "plane_tolerance")
"""Entries of the `bounds` array of `advance_cuts` (the object's extent and the cut lookup, fixed)."""
TOTALS = ("fracture_energy_J", "torn_energy_J", "misaligned_steps", "in_contact", "x_new_cut")
"""Entries of the `totals` array of `advance_cuts` (the model's running sums and last step's flags)."""


@njit(cache=True, nogil=True)
def advance_cuts(planes, geometry, n_cuts, bounds, params, p, e, v, w, dt_s, edge_mass_kg, out, totals):
    """The model's step over its existing cut planes (`sim.tasks.cutting.model.CuttingModel.advance`):
    the fast exits (blade above the object, edge along its axis), the lookup of the cut plane at the
    edge's middle and `cut_step` on it, with the running sums in `totals`. Returns NO_CONTACT, CONTACT
    or NEW_CUT (then no plane is within the tolerance of x = totals[4]; making one is the caller's).

    planes, geometry: the first n_cuts rows hold each cut's strips and geometry (`cut_strips`).
    """
    totals[3] = 0.0
    half_len = params[0]
    px, py, pz = p[0], p[1], p[2]
    ex, ey, ez = e[0], e[1], e[2]
    if pz - half_len * abs(ez) > bounds[2]:  # the whole blade is above the object
        return NO_CONTACT
    if abs(ey) < bounds[3]:  # a lengthwise cut, outside the model: flagged when in the object's bounds
        for s in (-half_len, 0.0, half_len):
            x, y, z = px + s * ex, py + s * ey, pz + s * ez
            if abs(x) <= 0.5 * bounds[0] and abs(y) <= bounds[1] and z <= bounds[2]:
                totals[2] += 1.0
                break
        return NO_CONTACT
    s_mid = -py / ey
    if -half_len > s_mid:  # min(max(s_mid, -half_len), half_len), as Python's min and max pick
        s_mid = -half_len
    if half_len < s_mid:
        s_mid = half_len
    x_mid = px + s_mid * ex
    best, best_d = -1, bounds[4]
    for k in range(n_cuts):
        d = abs(geometry[k, 1] - x_mid)
        if d <= best_d:
            best, best_d = k, d
    if best < 0:
        totals[4] = x_mid
        return NEW_CUT
    cut_step(planes[best], geometry[best], p, e, v, w, params, dt_s, edge_mass_kg, out)
    if out[16] == 0.0:
        return NO_CONTACT
    totals[0] += out[14]
    totals[1] += out[18]
    totals[3] = 1.0
    return CONTACT


@njit(cache=True, nogil=True)
def try_new_cut(planes, geometry, n_cuts, x_m, half_width, half_height, z_center, n_cells, p, e, v, w, params,
                dt_s, edge_mass_kg, out, totals):
    """A new cut plane at x_m through the elliptic section (half_width, half_height, z_center), laid
    out in row n_cuts of planes and geometry as `sim.tasks.cutting.model.Cut.through` lays out a cut,
    then `cut_step` on it. Returns True when the edge presses on uncut tissue there: the caller keeps
    the row as a cut (the step's sums are in totals, as `advance_cuts`); False leaves the row unused.
    """
    strips, geom = planes[n_cuts], geometry[n_cuts]
    dy = 2.0 * half_width / n_cells
    for i in range(n_cells):
        y = -half_width + (i + 0.5) * dy
        r = y / half_width
        half = half_height * math.sqrt(max(1.0 - r * r, 0.0))
        z_top = z_center + half
        strips[0, i], strips[1, i], strips[2, i], strips[3, i] = y, z_center - half, z_top, z_top
    geom[0], geom[1], geom[2], geom[3], geom[4] = dy, x_m, half_width, half_height, z_center
    cut_step(strips, geom, p, e, v, w, params, dt_s, edge_mass_kg, out)
    if out[17] == 0.0:  # not touching uncut tissue: no new cut
        return False
    if out[16] > 0.0:
        totals[0] += out[14]
        totals[1] += out[18]
        totals[3] = 1.0
    return True
