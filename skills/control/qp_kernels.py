"""The per-step arithmetic of the stiffness QP (`skills.control.qp_stiffness`) as plain loops,
compiled by numba where it is installed (a runtime dependency; the uncompiled loops are the
fallback and give the same numbers). At 6 variables numpy's per-call cost would dominate the step.

Variables z = (k / S_k, d / S_d); rows of the constraint matrix: force (3), tank (1), the damping
bound's tangents (3); simple bounds on z first (DAQP's convention).
"""

from __future__ import annotations

import math

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

INF = 1e30


def _setup(e, v, F_d, m, k_prev_raw, xi_max, k_min, k_max, Q, R_w, Rd_w, F_min, F_max, use_force,
           headroom, use_tank, credit, H_diag, H_off, g, rows, lo, hi, c, w_ref, k_prev):
    """Fill the problem arrays (and k_prev, the previous stiffness within its bounds); returns
    (S_d, dropped force bounds, c_max)."""
    root_max = math.sqrt(k_max)
    c_max = 0.0
    for i in range(3):
        k_prev[i] = min(max(k_prev_raw[i], k_min), k_max)
        c[i] = 2.0 * xi_max[i] * math.sqrt(m[i])
        c_max = max(c_max, c[i])
    S_k = k_max
    S_d = c_max * root_max if c_max > 0.0 else 1.0
    R, Rd = R_w * S_k * S_k, Rd_w * S_d * S_d
    u0 = k_min / S_k
    rows[:, :] = 0.0
    dropped = 0
    tank_rhs = headroom
    for i in range(3):
        a, b = e[i] * S_k, v[i] * S_d
        w_ref[i] = c[i] * math.sqrt(k_prev[i]) / S_d
        H_diag[i] = 2.0 * (Q * a * a + R)
        H_diag[3 + i] = 2.0 * (Q * b * b + Rd)
        H_off[i] = 2.0 * Q * a * b
        g[i] = -2.0 * (Q * a * F_d[i] + R * u0)
        g[3 + i] = -2.0 * (Q * b * F_d[i] + Rd * w_ref[i])
        lo[i], hi[i] = u0, 1.0
        lo[3 + i], hi[3 + i] = 0.0, c[i] * root_max / S_d
        rows[i, i], rows[i, 3 + i] = a, b
        lo[6 + i], hi[6 + i] = -INF, INF
        if use_force:
            # reachable force range of e k + v d over the admissible (k, d)
            f_lo, f_hi = INF, -INF
            for sign in range(2):
                slope = max(v[i], 0.0) * c[i] if sign == 0 else min(v[i], 0.0) * c[i]
                for j in range(3):
                    if j == 0:
                        r = math.sqrt(k_min)
                    elif j == 1:
                        r = root_max
                    else:
                        if e[i] == 0.0:
                            continue
                        r = -slope / (2.0 * e[i])
                        if not (math.sqrt(k_min) < r < root_max):
                            continue
                    value = e[i] * r * r + slope * r
                    if sign == 0:
                        f_hi = max(f_hi, value)
                    else:
                        f_lo = min(f_lo, value)
            if max(F_min[i], f_lo) <= min(F_max[i], f_hi):
                lo[6 + i], hi[6 + i] = F_min[i], F_max[i]
            else:
                dropped += 1
        if use_tank:
            rows[3, i] = 0.5 * e[i] * e[i] * S_k
            rows[3, 3 + i] = -credit * v[i] * v[i] * S_d
            tank_rhs += 0.5 * e[i] * e[i] * k_prev[i]
    lo[9], hi[9] = -INF, tank_rhs if use_tank else INF
    for i in range(10, 13):  # the tangents are upper bounds only
        lo[i] = -INF
    return S_d, dropped, c_max


def _iteration(H_diag, H_off, g, rows, hi, k_j, curvature, c, S_k, S_d, H, g_j):
    """The QP of one Newton iteration: tangents of the damping bound at k_j, curvature terms."""
    H[:, :] = 0.0
    for i in range(6):
        H[i, i] = H_diag[i]
        g_j[i] = g[i]
    for i in range(3):
        r = math.sqrt(k_j[i])
        rows[4 + i, :] = 0.0
        rows[4 + i, i] = -c[i] / (2.0 * r) * S_k / S_d
        rows[4 + i, 3 + i] = 1.0
        hi[10 + i] = c[i] * r / (2.0 * S_d)
        H[i, i] += curvature[i]
        H[i, 3 + i] = H_off[i]
        H[3 + i, i] = H_off[i]
        g_j[i] -= curvature[i] * k_j[i] / S_k  # 1/2 C (u - u_j)^2, centred at the tangent point


def _assess(z, lam, k_j, curvature, c, S_k, S_d, k_min, k_max, tol, step_tol):
    """After a solve: move the tangent points, update the curvature; True when converged."""
    step, worst = 0.0, -INF
    for i in range(3):
        k = min(max(z[i] * S_k, k_min), k_max)
        excess = z[3 + i] * S_d - c[i] * math.sqrt(k)
        worst = max(worst, excess)
        l_i = abs(lam[10 + i])
        moved = l_i > 0.0 or excess > tol
        if moved or curvature[i] > 0.0:  # where the curvature term shifted this optimum
            step = max(step, abs(k - k_j[i]) / k)
        if l_i > 0.0:
            u = k / S_k
            curvature[i] = l_i * (c[i] / S_d) * math.sqrt(S_k) / (4.0 * u * math.sqrt(u))
        else:
            curvature[i] = 0.0
        if moved:
            k_j[i] = k
    return worst <= tol and step <= step_tol


def _finish(z, m, xi_min, xi_max, S_k, S_d, k_min, k_max, e, v, k, d, xi, F):
    """k, d (clipped to the exact damping-ratio bounds), xi and F_ext from the solution."""
    for i in range(3):
        k[i] = min(max(z[i] * S_k, k_min), k_max)
        root = math.sqrt(k[i] * m[i])
        d[i] = min(max(z[3 + i] * S_d, 2.0 * xi_min[i] * root), 2.0 * xi_max[i] * root)
        xi[i] = d[i] / (2.0 * root)
        F[i] = e[i] * k[i] + v[i] * d[i]


COMPILED = njit is not None
"""True when the kernels run compiled (numba)."""
if COMPILED:
    setup = njit(cache=True)(_setup)
    iteration = njit(cache=True)(_iteration)
    assess = njit(cache=True)(_assess)
    finish = njit(cache=True)(_finish)
else:  # pragma: no cover
    setup, iteration, assess, finish = _setup, _iteration, _assess, _finish
