"""The per-step arithmetic of the stiffness QP (`skills.control.qp_stiffness`) as plain loops,
compiled by numba where it is installed (a runtime dependency; the uncompiled loops are the
fallback and give the same numbers). At 6 variables numpy's per-call cost would dominate the step.
`solve_w`, a whole step with DAQP called through its C API (`skills.control.daqp_c`), exists only
compiled and with that API at hand.

Variables z = (k / S_k, d / S_d); rows of the constraint matrix: force (3), tank (1), the damping
bound's tangents (3); simple bounds on z first (DAQP's convention).

The `qp` law's choice of impedance around the QP (`skills.control.laws.qp`) is here too:
`hold_impedance` (the reference's stiffness without a desired force), `book_impedance` (the
tank's hold-back and bookkeeping), and `impedance_step_w`, the law's whole step between its pose
error and its torques (errors, QP or hold, tank, the 6x6 gains' diagonals) in one compiled call.
"""

from __future__ import annotations

import math

from skills.control import daqp_c
from skills.control import energy_tank as tank_kernels
from skills.control.energy_tank import ENERGY, FLOOR_BAND_J, HELD

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

INF = 1e30
_PROBLEM_SENSE = daqp_c.PROBLEM_SENSE_WORD
_WORKSPACE_SENSE = daqp_c.WORKSPACE_SENSE_WORD
_RESULT_EXITFLAG = daqp_c.RESULT_EXITFLAG_INT
_SETTINGS_PRIMAL_TOL = daqp_c.SETTINGS_PRIMAL_TOL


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


def _prepare(e, v, F_d, m, k_prev_raw, xi_max, k_min, k_max, Q, R_w, Rd_w, F_min, F_max, use_force,
             headroom, use_tank, credit, H_diag, H_off, g, rows, lo, hi, c, w_ref, k_prev, k_j, curvature, H,
             g_j):
    """`_setup`, then the first iteration's QP (`_iteration`) at the tangent point k_j = k_prev."""
    S_d, dropped, c_max = setup(e, v, F_d, m, k_prev_raw, xi_max, k_min, k_max, Q, R_w, Rd_w, F_min,
                                F_max, use_force, headroom, use_tank, credit, H_diag, H_off, g, rows, lo, hi,
                                c, w_ref, k_prev)
    for i in range(3):
        k_j[i] = k_prev[i]
    iteration(H_diag, H_off, g, rows, hi, k_j, curvature, c, k_max, S_d, H, g_j)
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


def _kkt_step(H, g, rows, lo, hi, lam_prev, z, lam, K, r, tol_primal, tol_dual):
    """The QP's optimum on the active set of `lam_prev` (DAQP's multipliers of the previous
    iteration: > 0 upper bound active, < 0 lower), from its KKT system, into z and lam. Returns True
    only when that point satisfies every KKT condition of this QP (stationarity by construction;
    primal feasibility of every constraint within `tol_primal`, multiplier signs within `tol_dual`):
    the QP is strictly convex, so it is then the unique optimum, the one DAQP would return. False
    (singular system, a violated constraint or a multiplier of the wrong sign): solve it with DAQP."""
    n = 6
    m = lo.shape[0]
    active = 0
    for j in range(m):
        if lam_prev[j] != 0.0:
            active += 1
    size = n + active
    for a in range(size):
        r[a] = 0.0
        for b in range(size):
            K[a, b] = 0.0
    for a in range(n):
        r[a] = -g[a]
        for b in range(n):
            K[a, b] = H[a, b]
    row = n
    for j in range(m):
        if lam_prev[j] == 0.0:
            continue
        bound = hi[j] if lam_prev[j] > 0.0 else lo[j]
        if j < n:
            K[row, j] = 1.0
            K[j, row] = 1.0
        else:
            for b in range(n):
                K[row, b] = rows[j - n, b]
                K[b, row] = rows[j - n, b]
        r[row] = bound
        row += 1
    # Gaussian elimination with partial pivoting
    for c in range(size):
        p = c
        big = abs(K[c, c])
        for a in range(c + 1, size):
            if abs(K[a, c]) > big:
                big, p = abs(K[a, c]), a
        if big < 1e-12:
            return False
        if p != c:
            for b in range(size):
                K[c, b], K[p, b] = K[p, b], K[c, b]
            r[c], r[p] = r[p], r[c]
        for a in range(c + 1, size):
            f = K[a, c] / K[c, c]
            if f != 0.0:
                for b in range(c, size):
                    K[a, b] -= f * K[c, b]
                r[a] -= f * r[c]
    for c in range(size - 1, -1, -1):
        acc = r[c]
        for b in range(c + 1, size):
            acc -= K[c, b] * r[b]
        r[c] = acc / K[c, c]
    for a in range(n):
        z[a] = r[a]
    row = n
    for j in range(m):
        lam[j] = 0.0
        if lam_prev[j] != 0.0:
            lam[j] = r[row]
            row += 1
            if (lam_prev[j] > 0.0 and lam[j] < -tol_dual) or (lam_prev[j] < 0.0 and lam[j] > tol_dual):
                return False
    for j in range(m):
        if j < n:
            value = z[j]
        else:
            value = 0.0
            for b in range(n):
                value += rows[j - n, b] * z[b]
        if lam[j] == 0.0 and (value > hi[j] + tol_primal or value < lo[j] - tol_primal):
            return False
    return True


# One workspace buffer for a solver (numba's call overhead grows with the number of array
# arguments, and at this size it would dominate): named slices at fixed offsets.
_LAYOUT = (("H_diag", 6), ("H_off", 3), ("g", 6), ("g_j", 6), ("H", 36), ("rows", 42), ("lo", 13),
           ("hi", 13), ("c", 3), ("w_ref", 3), ("k_prev", 3), ("k_j", 3), ("curvature", 3), ("z", 6),
           ("lam", 13), ("z_kkt", 6), ("lam_kkt", 13), ("K", 361), ("r", 19), ("xi_min", 3),
           ("xi_max", 3), ("k", 3), ("d", 3), ("xi", 3), ("F", 3), ("scalars", 10), ("daqp_x", 6),
           ("daqp_lam", 13))


def _offsets(layout: tuple) -> tuple[dict[str, int], int]:
    """Each named slice's offset in a buffer laid out as `layout` ((name, size), ...), and its size."""
    offsets, at = {}, 0
    for name, size in layout:
        offsets[name] = at
        at += size
    return offsets, at


OFFSET, WORKSPACE_SIZE = _offsets(_LAYOUT)
(_H_DIAG, _H_OFF, _G, _G_J, _H, _ROWS, _LO, _HI, _C, _W_REF, _K_PREV, _K_J, _CURV, _Z, _LAM, _Z_KKT, _LAM_KKT,
 _KM, _R, _XI_MIN, _XI_MAX, _KO, _DO, _XIO, _FO, _SC, _DX, _DLAM) = (OFFSET[n] for n, _ in _LAYOUT)
SCALARS = ("k_min", "k_max", "Q", "R", "Rd", "step_tol", "tol_primal", "tol_dual", "cut_tolerance",
           "max_iterations")
"""Solver constants in the workspace's `scalars` slice, in this order."""


def views(W):
    """Named numpy views of a workspace buffer (2-D ones shaped)."""
    out = {}
    for name, size in _LAYOUT:
        v = W[OFFSET[name]:OFFSET[name] + size]
        if name == "H":
            v = v.reshape(6, 6)
        elif name == "rows":
            v = v.reshape(7, 6)
        elif name == "K":
            v = v.reshape(19, 19)
        out[name] = v
    return out


def _prepare_w(W, e, v, F_d, m, k_prev_raw, F_min, F_max, use_force, headroom, use_tank, credit):
    """`_prepare` on a workspace buffer; returns (S_d, dropped, c_max)."""
    S = W[_SC:_SC + 8]
    return prepare(e, v, F_d, m, k_prev_raw, W[_XI_MAX:_XI_MAX + 3], S[0], S[1], S[2], S[3], S[4], F_min,
                   F_max, use_force, headroom, use_tank, credit, W[_H_DIAG:_H_DIAG + 6], W[_H_OFF:_H_OFF + 3],
                   W[_G:_G + 6], W[_ROWS:_ROWS + 42].reshape(7, 6), W[_LO:_LO + 13], W[_HI:_HI + 13],
                   W[_C:_C + 3], W[_W_REF:_W_REF + 3], W[_K_PREV:_K_PREV + 3], W[_K_J:_K_J + 3],
                   W[_CURV:_CURV + 3], W[_H:_H + 36].reshape(6, 6), W[_G_J:_G_J + 6])


def _newton_w(W, z, lam, m, e, v, S_d, tol, iterations_left):
    """After a DAQP solve (z, lam: its solution, copied into the workspace): assess, and while not
    converged take the next Newton iteration on the same active set (`_kkt_step`). Returns (state,
    iterations): state 1 converged, -1 iterations used up (both: k, d, xi, F from z as `_finish`,
    in the workspace), 0 the next iteration's QP (in H, g_j, rows, hi) needs DAQP. One function
    rather than a loop called with the workspace's slices (numba's cost per array argument)."""
    S = W[_SC:_SC + 8]
    k_min, S_k, step_tol, tol_primal, tol_dual = S[0], S[1], S[5], S[6], S[7]
    Z, L = W[_Z:_Z + 6], W[_LAM:_LAM + 13]
    for a in range(6):
        Z[a] = z[a]
    for a in range(13):
        L[a] = lam[a]
    H_diag, H_off, g = W[_H_DIAG:_H_DIAG + 6], W[_H_OFF:_H_OFF + 3], W[_G:_G + 6]
    rows, lo, hi = W[_ROWS:_ROWS + 42].reshape(7, 6), W[_LO:_LO + 13], W[_HI:_HI + 13]
    k_j, curvature, c = W[_K_J:_K_J + 3], W[_CURV:_CURV + 3], W[_C:_C + 3]
    H, g_j = W[_H:_H + 36].reshape(6, 6), W[_G_J:_G_J + 6]
    z_kkt, lam_kkt = W[_Z_KKT:_Z_KKT + 6], W[_LAM_KKT:_LAM_KKT + 13]
    K, r = W[_KM:_KM + 361].reshape(19, 19), W[_R:_R + 19]
    xi_min, xi_max = W[_XI_MIN:_XI_MIN + 3], W[_XI_MAX:_XI_MAX + 3]
    k, d, xi, F = W[_KO:_KO + 3], W[_DO:_DO + 3], W[_XIO:_XIO + 3], W[_FO:_FO + 3]
    done = 0
    while True:
        if assess(Z, L, k_j, curvature, c, S_k, S_d, k_min, S_k, tol, step_tol):
            finish(Z, m, xi_min, xi_max, S_k, S_d, k_min, S_k, e, v, k, d, xi, F)
            return 1, done
        if done >= iterations_left:
            finish(Z, m, xi_min, xi_max, S_k, S_d, k_min, S_k, e, v, k, d, xi, F)
            return -1, done
        iteration(H_diag, H_off, g, rows, hi, k_j, curvature, c, S_k, S_d, H, g_j)
        if not kkt_step(H, g_j, rows, lo, hi, L, z_kkt, lam_kkt, K, r, tol_primal, tol_dual):
            return 0, done
        for a in range(6):
            Z[a] = z_kkt[a]
        for a in range(13):
            L[a] = lam_kkt[a]
        done += 1


# `solve_w`'s handles (addresses of DAQP's structs and buffers, as integers) and its status words
(HANDLE_PROBLEM, HANDLE_WORKSPACE, HANDLE_RESULT, HANDLE_SETUP_TIME, HANDLE_ZERO_SENSE, HANDLE_SETUP,
 HANDLE_UPDATE, HANDLE_SOLVE) = range(8)
HANDLES = 8
(STATE_SET_UP, STATE_COLD, STATE_SOLVES, STATE_KKT_STEPS, STATE_STATUS, STATE_DROPPED,
 STATE_SETUP_FLAG) = range(7)
STATE_SIZE = 7


def _solve_w(W, e, v, F_d, m, k_prev_raw, F_min, F_max, use_force, headroom, use_tank, credit, cut_tolerance,
             max_iterations, primal_tol, handles, problem_words, workspace_words, result_ints, settings_words,
             state):
    """One step of the stiffness QP on a workspace buffer, DAQP called through its C API
    (`skills.control.daqp_c`): `_prepare`, then DAQP solves (warm-started from the previous solve's
    working set, cold after a failure; the force bounds dropped if they conflict with the tank) and
    `_newton_w` iterations, until converged; the result k, d, xi, F is in the workspace. The first call
    on a fresh workspace sets DAQP up (`state[STATE_SET_UP]` 0); if that fails, returns with
    `state[STATE_SETUP_FLAG]` < 0 and nothing solved."""
    S = W[_SC:_SC + 8]
    k_max = S[1]
    S_d, dropped, c_max = prepare_w(W, e, v, F_d, m, k_prev_raw, F_min, F_max, use_force, headroom, use_tank,
                                    credit)
    tol = cut_tolerance * c_max * math.sqrt(k_max)
    lo, hi = W[_LO:_LO + 13], W[_HI:_HI + 13]
    x, lam = W[_DX:_DX + 6], W[_DLAM:_DLAM + 13]
    qp, work, res = handles[HANDLE_PROBLEM], handles[HANDLE_WORKSPACE], handles[HANDLE_RESULT]
    status, solves, kkt_steps, converged = 0, 0, 0, 0
    left = max_iterations
    while left > 0:
        if state[STATE_SET_UP] == 0:  # the workspace, once (its memory is reused by every later solve)
            for a in range(6):
                x[a] = 0.0
            for a in range(13):
                lam[a] = 0.0
            problem_words[_PROBLEM_SENSE] = handles[HANDLE_ZERO_SENSE]
            flag = daqp_c.call_setup(handles[HANDLE_SETUP], qp, work, handles[HANDLE_SETUP_TIME])
            state[STATE_SETUP_FLAG] = flag
            if flag < 0:
                return
            settings_words[_SETTINGS_PRIMAL_TOL] = primal_tol
            state[STATE_SET_UP] = 1
        else:
            # warm start: DAQP's constraint states from the previous solve; after a failure all free
            if state[STATE_COLD] != 0:
                problem_words[_PROBLEM_SENSE] = handles[HANDLE_ZERO_SENSE]
            else:
                problem_words[_PROBLEM_SENSE] = workspace_words[_WORKSPACE_SENSE]
            daqp_c.call_update(handles[HANDLE_UPDATE], daqp_c.UPDATE_ALL, work, qp)
        result_ints[_RESULT_EXITFLAG] = 0
        daqp_c.call_solve(handles[HANDLE_SOLVE], res, work)
        status = result_ints[_RESULT_EXITFLAG]
        solves += 1
        left -= 1
        state[STATE_COLD] = 1 if status < 0 else 0
        if status < 0:
            bounded = False
            for i in range(6, 9):
                if hi[i] < INF:
                    bounded = True
            if bounded:  # the force bounds conflict with the tank: drop them
                for i in range(6, 9):
                    lo[i], hi[i] = -INF, INF
                dropped = 3
                continue
            break
        # further Newton iterations on this active set while it stays optimal (KKT-checked)
        converged, steps = newton_w(W, x, lam, m, e, v, S_d, tol, left)
        kkt_steps += steps
        left -= steps
        if converged != 0:
            break
    if converged == 0:  # no solution (cannot happen with consistent data): keep the previous stiffness
        z = W[_Z:_Z + 6]
        for i in range(3):
            W[_CURV + i] = 0.0
            z[i] = W[_K_PREV + i] / k_max
            z[3 + i] = W[_W_REF + i]
        finish(z, m, W[_XI_MIN:_XI_MIN + 3], W[_XI_MAX:_XI_MAX + 3], k_max, S_d, S[0], k_max, e, v,
               W[_KO:_KO + 3], W[_DO:_DO + 3], W[_XIO:_XIO + 3], W[_FO:_FO + 3])
    state[STATE_SOLVES], state[STATE_KKT_STEPS], state[STATE_STATUS] = solves, kkt_steps, status
    state[STATE_DROPPED] = dropped


def _hold_impedance(K_ref, k_min, k_max, zeta, root_m, k, d, xi_cap):
    """Position holding: k the reference's translational stiffness diagonal within [k_min, k_max],
    d = 2 zeta sqrt(k m) with the reference's damping ratio zeta (also the xi cap, into `xi_cap`)."""
    for i in range(3):
        k[i] = min(max(K_ref[i, i], k_min), k_max)
        xi_cap[i] = zeta
        d[i] = 2.0 * zeta * math.sqrt(k[i]) * root_m[i]


def _within_tank(k, d, k_prev, e, v, root_m, xi_cap, T, epsilon_J, max_J, dt_s, k_try, d_try):
    """Scale the stiffness change back until the tank pays for it (k_prev at worst), in k and d;
    d within the damping-ratio cap of the new k."""
    for attempt in range(2):
        alpha = 0.0
        if attempt == 0:
            drawn = 0.5 * ((k[0] - k_prev[0]) * (e[0] * e[0]) + (k[1] - k_prev[1]) * (e[1] * e[1])
                           + (k[2] - k_prev[2]) * (e[2] * e[2]))
            spare = tank_kernels.next_energy(T, max_J, dt_s, k_prev, k_prev, d, e, v) - epsilon_J
            alpha = spare / drawn if drawn > 0.0 else 0.0
            alpha = alpha * (1.0 - 1e-9)
            alpha = 0.0 if 0.0 > alpha else alpha
            alpha = 1.0 if 1.0 < alpha else alpha
        for i in range(3):
            k_try[i] = k_prev[i] + alpha * (k[i] - k_prev[i])
            d_try[i] = minimum(d[i], 2.0 * xi_cap[i] * math.sqrt(k_try[i]) * root_m[i])
        if tank_kernels.next_energy(T, max_J, dt_s, k_try, k_prev, d_try, e, v) >= epsilon_J:
            for i in range(3):
                k[i], d[i] = k_try[i], d_try[i]
            return
    for i in range(3):
        k[i], d[i] = k_prev[i], minimum(d[i], 2.0 * xi_cap[i] * math.sqrt(k_prev[i]) * root_m[i])


def _minimum(a, b):
    """numpy's minimum of two floats (the first if equal, NaN if the first is NaN)."""
    return a if a <= b or a != a else b


def _book_impedance(k, d, k_prev, e, v, root_m, xi_cap, tank, epsilon_J, max_J, dt_s, enabled, k_try, d_try,
                    xi, F):
    """After k, d were chosen (QP or hold): with the tank enabled, scale the change back where the
    tank cannot pay for it (`_within_tank`) and book the time it held the stiffness back (also
    while at its floor, the QP's tank row binding); book the period in `tank`; xi and F = e k + v d."""
    held = enabled and tank_kernels.next_energy(tank[ENERGY], max_J, dt_s, k, k_prev, d, e, v) < epsilon_J
    if held:
        within_tank(k, d, k_prev, e, v, root_m, xi_cap, tank[ENERGY], epsilon_J, max_J, dt_s, k_try, d_try)
    tank_kernels.book(tank, epsilon_J, max_J, dt_s, k, k_prev, d, e, v)
    if enabled and (held or tank[ENERGY] <= epsilon_J + FLOOR_BAND_J):
        tank[HELD] += dt_s
    for i in range(3):
        xi[i] = d[i] / (2.0 * math.sqrt(k[i]) * root_m[i])
        F[i] = e[i] * k[i] + v[i] * d[i]


# The `qp` law's step buffer (`impedance_step_w`): named slices at fixed offsets, as the QP's.
_STEP_LAYOUT = (("e", 3), ("v", 3), ("mass", 3), ("root_m", 3), ("k_prev", 3), ("k", 3), ("d", 3), ("xi", 3),
                ("F", 3), ("xi_cap", 3), ("k_try", 3), ("d_try", 3), ("counts", 2), ("tank_terms", 2),
                ("settings", 5))
STEP_OFFSET, STEP_SIZE = _offsets(_STEP_LAYOUT)
(_S_E, _S_V, _S_MASS, _S_ROOT, _S_KP, _S_K, _S_D, _S_XI, _S_F, _S_CAP, _S_KT, _S_DT, _S_COUNTS, _S_TANK,
 _S_SET) = (STEP_OFFSET[n] for n, _ in _STEP_LAYOUT)
STEP_SETTINGS = ("unit_mass", "tank_enabled", "epsilon_J", "max_J", "dt_s")
"""The law's constants in the step buffer's `settings` slice, in this order (flags as 0 / 1); `counts`
holds the step's QP solves and dropped force bounds, `tank_terms` the QP's tank headroom and sigma."""


def step_views(L):
    """Named numpy views of a step buffer."""
    return {name: L[STEP_OFFSET[name]:STEP_OFFSET[name] + size] for name, size in _STEP_LAYOUT}


def _impedance_step_w(L, H, Jv, desired, Lam, K_ref, F_d, F_min, F_max, has_force, use_force, zeta, tank, K6,
                      D6, W, handles, problem_words, workspace_words, result_ints, settings_words, state):
    """The `qp` law's step up to its torques, on its step buffer L: x_err = -(p_d - p) (p from the
    pose H, p_d = desired[:3]), x_err_dot = Jv - v_d (Jv = J_v dq), the apparent masses (Lambda's
    translational diagonal, or 1 kg); with a desired force F_d the stiffness QP (`_solve_w`, from
    k_prev = the previous k, with the tank's headroom and credit), else position holding
    (`_hold_impedance`); the tank (`_book_impedance`); k, d into the diagonals of K6, D6. Returns
    False (nothing chosen) when DAQP could not be set up (`state[STATE_SETUP_FLAG]`)."""
    S, Q = L[_S_SET:_S_SET + 5], W[_SC:_SC + 10]
    unit_mass, enabled, epsilon_J, max_J, dt_s = S[0] != 0.0, S[1] != 0.0, S[2], S[3], S[4]
    e, v, mass, root_m = L[_S_E:_S_E + 3], L[_S_V:_S_V + 3], L[_S_MASS:_S_MASS + 3], L[_S_ROOT:_S_ROOT + 3]
    k_prev, k, d, xi_cap = L[_S_KP:_S_KP + 3], L[_S_K:_S_K + 3], L[_S_D:_S_D + 3], L[_S_CAP:_S_CAP + 3]
    for i in range(3):
        e[i] = -(desired[i] - H[i, 3])
        v[i] = Jv[i] - desired[7 + i]
        mass[i] = 1.0 if unit_mass else Lam[i, i]
        root_m[i] = math.sqrt(mass[i])
        k_prev[i] = k[i]
    if has_force:
        T = tank[ENERGY]
        headroom = T - epsilon_J
        headroom = 0.0 if 0.0 > headroom else headroom
        sigma = 1.0 if T < max_J else 0.0
        credit = dt_s * sigma
        L[_S_TANK], L[_S_TANK + 1] = headroom, sigma
        solve_w(W, e, v, F_d, mass, k_prev, F_min, F_max, use_force, headroom if enabled else 0.0, enabled,
                credit, Q[8], int(Q[9]), Q[6], handles, problem_words, workspace_words, result_ints,
                settings_words, state)
        if state[STATE_SET_UP] == 0:
            return False
        for i in range(3):
            k[i], d[i], xi_cap[i] = W[_KO + i], W[_DO + i], W[_XI_MAX + i]
        L[_S_COUNTS], L[_S_COUNTS + 1] = state[STATE_SOLVES], state[STATE_DROPPED]
    else:
        hold_impedance(K_ref, Q[0], Q[1], zeta, root_m, k, d, xi_cap)
        L[_S_COUNTS], L[_S_COUNTS + 1] = 0.0, 0.0
    book_impedance(k, d, k_prev, e, v, root_m, xi_cap, tank, epsilon_J, max_J, dt_s, enabled,
                   L[_S_KT:_S_KT + 3], L[_S_DT:_S_DT + 3], L[_S_XI:_S_XI + 3], L[_S_F:_S_F + 3])
    for i in range(3):
        K6[i, i], D6[i, i] = k[i], d[i]
    return True


COMPILED = njit is not None
"""True when the kernels run compiled (numba)."""
if COMPILED:
    # the small kernels are inlined into their callers (each array argument of a compiled call
    # costs reference counting, which within one function numba prunes)
    setup = njit(cache=True, inline="always")(_setup)
    iteration = njit(cache=True, inline="always")(_iteration)
    assess = njit(cache=True, inline="always")(_assess)
    finish = njit(cache=True, inline="always")(_finish)
    kkt_step = njit(cache=True)(_kkt_step)
    prepare = njit(cache=True, inline="always")(_prepare)
    prepare_w = njit(cache=True, inline="always")(_prepare_w)
    newton_w = njit(cache=True)(_newton_w)
    solve_w = njit(cache=True)(_solve_w) if daqp_c.AVAILABLE else None
    """One step through DAQP's C API (None: that API is not at hand, `daqp_c.UNAVAILABLE_REASON`)."""
    hold_impedance = njit(cache=True, inline="always")(_hold_impedance)
    within_tank = njit(cache=True)(_within_tank)
    minimum = njit(cache=True, inline="always")(_minimum)
    book_impedance = njit(cache=True, inline="always")(_book_impedance)
    impedance_step_w = njit(cache=True)(_impedance_step_w) if daqp_c.AVAILABLE else None
    """The `qp` law's step with the QP through DAQP's C API (None where `solve_w` is)."""
else:  # pragma: no cover
    setup, iteration, assess, finish, kkt_step = _setup, _iteration, _assess, _finish, _kkt_step
    prepare, prepare_w, newton_w = _prepare, _prepare_w, _newton_w
    hold_impedance, within_tank, minimum = _hold_impedance, _within_tank, _minimum
    book_impedance = _book_impedance
    solve_w = impedance_step_w = None  # DAQP's C functions are called from compiled code only
