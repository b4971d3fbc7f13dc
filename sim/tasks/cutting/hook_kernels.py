"""The cutting hook's per-step frame arithmetic, compiled with numba where it is installed (the same
code runs as plain Python otherwise): the knife's edge frame and velocity in the object frame, the
edge direction's joint-space projection for the apparent mass, and the model's wrench moved to the
tool's centre of mass in the world. At 3-vectors a numpy call costs more than its arithmetic.
"""

from __future__ import annotations

import math

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


@njit(cache=True, nogil=True)
def edge_in_object(site_pos, site_mat, jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e):
    """Edge site in the object frame (R, origin: the object's pose in the world), in place:

        p = R^T (x_site - origin),  E = R^T R_tcp diag(1, -1, -1)  (the TCP's z points from the
        spine towards the edge, the model's edge-site z towards the spine),  v = R^T J_p dq,  w = R^T J_r dq,
        jt_u = J_p^T (R E[:, 0])  (for the apparent mass along the edge),  e = E[:, 0] (the edge direction).

    Returns p.p + v.v + w.w + E[:, 0].E[:, 0] (finite iff all of them are)."""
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


@njit(cache=True, nogil=True)
def apply_wrench(R, wrench_obj, site_pos, com, applied, xfrc):
    """The model's wrench (object frame: force f, then torque t about the edge site) as a world wrench
    at the tool's centre of mass: force = R f, torque = R t + (x_site - com) x force; `xfrc` (the
    tool body's row of xfrc_applied) gets the change from `applied`, which then holds the new wrench.
    Returns |force|."""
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
