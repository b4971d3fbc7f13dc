"""The per-step stiffness QP of paper 002: diagonal stiffness k and damping that make the impedance
force match the desired force, within bounds, inside an energy tank.

Paper 002 (instantaneous form), per control step, for the 3 translational axes i:

    min_{k, xi}  1/2 (||F_ext - F_d||_Q^2 + ||k - k_min||_R^2)
    s.t.  k_min <= k <= k_max,  xi_min <= xi <= xi_max,  F_min <= F_ext <= F_max,  T(x_t) >= epsilon
    F_ext = K x_err + D x_err_dot,  D = 2 xi sqrt(K),  x_err = x - x_d

With the damping written as d_i = 2 xi_i sqrt(k_i m_i) (m_i: the apparent mass of axis i; 1 kg in
the paper's notation), F_ext,i = e_i k_i + v_i d_i is linear in (k, d), the objective is a convex
quadratic in (k, d), the force bounds and the tank (`skills.control.energy_tank`) are linear, and the
damping-ratio bound becomes 0 <= d_i <= c_i sqrt(k_i), c_i = 2 xi_max,i sqrt(m_i): the hypograph of a
concave function, a convex set. The problem in (k, d) is therefore convex with a unique solution
(it is not convex in the paper's (k, xi)). The square-root bound is imposed by tangent cuts

    d_i <= c_i (sqrt(k_j) + (k_i - k_j) / (2 sqrt(k_j)))        (outer approximation at k_j)

at a tangent point k_j, starting from the previous step's k. Each iteration solves the QP with that
tangent and, on the axes where the bound is active, its curvature times its multiplier added to
the Hessian (sequential QP, i.e. Newton's method on the optimality conditions, which converges
quadratically), then moves k_j to the new k. It stops when no axis violates the exact bound by more
than `cut_tolerance` and the Newton step on the active axes is below 1e-4 relative (the next step
would be ~1e-8). The result is the exact optimum to that tolerance (checked against L-BFGS-B to
1e-6 in the tests); the final d is clipped to the exact bound. xi_min > 0 is not convex; it is
applied by clipping xi after the solve (an approximation, exact for the paper's xi_min = 0).

Where the force bounds cannot be met at all (e.g. an axis whose error has the wrong sign for any
positive stiffness to give a force in [F_min, F_max]) that axis's force bound is dropped for the step
(`force_bounds_dropped`); the objective still brings F_ext as close to F_d as it can.

Where the velocity error is zero the paper's objective does not determine d; a tie-break term
R_d (d - d_ref)^2 with a tiny weight (1e-9, like R) prefers the damping at xi_max of the previous k.

Solved with DAQP (dual active-set), warm-started from the previous step's solution; the variables
are scaled (k / k_max, d / d_max) so that the problem is well conditioned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import daqp
import numpy as np

_INF = 1e30
_MAX_ITERATIONS = 12
_STEP_TOLERANCE = 1e-4
"""Newton step (relative) below which the iteration stops: the next one would be ~1e-8."""


@dataclass(frozen=True)
class QpParams:
    """Bounds and weights of the stiffness QP (paper 002 values by default)."""

    k_min_N_m: float = 10.0
    k_max_N_m: float = 5000.0
    xi_min: tuple[float, float, float] = (0.0, 0.0, 0.0)
    xi_max: tuple[float, float, float] = (1.0, 1.0, 0.1)
    weight_force: float = 1.0
    """Q = weight_force I (1/N^2 relative to the other terms; the paper's Q = I)."""
    weight_stiffness: float = 1e-9
    """R = weight_stiffness I (the paper's 1e-9)."""
    weight_damping: float = 1e-9
    """Tie-break weight on d - d_ref (not in the paper; fixes d where the velocity error is zero)."""
    cut_tolerance: float = 1e-9
    """Largest accepted violation of d <= c sqrt(k), relative to c sqrt(k_max)."""

    def __post_init__(self) -> None:
        if not 0.0 < self.k_min_N_m < self.k_max_N_m:
            raise ValueError(f"need 0 < k_min_N_m < k_max_N_m, got {self.k_min_N_m}, {self.k_max_N_m}")
        for lo, hi in zip(self.xi_min, self.xi_max, strict=True):
            if not 0.0 <= lo <= hi:
                raise ValueError(f"need 0 <= xi_min <= xi_max per axis, got {self.xi_min}, {self.xi_max}")


@dataclass
class QpProblem:
    """One step's data: error e = x - x_d (m), error rate v (m/s), desired force F_d (N), force
    bounds (N, None: unbounded), apparent masses m (kg), previous stiffness k_prev (N/m), and the
    tank: the energy available above epsilon (J, None: no tank constraint), the period dt (s) and
    sigma (1 while the tank stores dissipated energy)."""

    e: np.ndarray
    v: np.ndarray
    F_d: np.ndarray
    F_min: np.ndarray | None
    F_max: np.ndarray | None
    mass_kg: np.ndarray
    k_prev: np.ndarray
    tank_headroom_J: float | None = None
    dt_s: float = 0.001
    sigma: float = 1.0


@dataclass
class QpSolution:
    k: np.ndarray
    d: np.ndarray
    xi: np.ndarray
    F_ext: np.ndarray
    solves: int
    force_bounds_dropped: int
    status: int
    """DAQP exit flag of the last solve (1: optimal); 0 if no solve was needed."""


def reachable_forces(e: np.ndarray, v: np.ndarray, c: np.ndarray, k_lo: float,
                     k_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Per axis, the range of e k + v d over k in [k_lo, k_hi], 0 <= d <= c sqrt(k)."""
    lows, highs = [], []
    r_lo, r_hi = math.sqrt(k_lo), math.sqrt(k_hi)
    for ei, vi, ci in zip(e.tolist(), v.tolist(), c.tolist(), strict=True):
        ends = []
        for a in (max(vi, 0.0) * ci, min(vi, 0.0) * ci):  # d at its upper bound helps, or d = 0
            values = [ei * k_lo + a * r_lo, ei * k_hi + a * r_hi]
            if ei != 0.0:
                s = -a / (2.0 * ei)  # stationary sqrt(k) of e k + a sqrt(k)
                if r_lo < s < r_hi:
                    values.append(ei * s * s + a * s)
            ends.append(values)
        highs.append(max(ends[0]))
        lows.append(min(ends[1]))
    return np.array(lows), np.array(highs)


class StiffnessQp:
    """Solves `QpProblem`s step after step, warm-started from the previous solution."""

    def __init__(self, params: QpParams) -> None:
        self.params = p = params
        self.xi_max = np.asarray(p.xi_max, dtype=float)
        self.xi_min = np.asarray(p.xi_min, dtype=float)
        self._z_prev: np.ndarray | None = None
        self._curvature = np.zeros(3)

    def reset(self) -> None:
        self._z_prev = None
        self._curvature = np.zeros(3)

    def solve(self, prob: QpProblem) -> QpSolution:
        # per-axis arithmetic on Python floats: the problem is 6 x 6, numpy's per-call cost dominates
        p = self.params
        k_min, k_max = p.k_min_N_m, p.k_max_N_m
        e, v, F_d = prob.e.tolist(), prob.v.tolist(), [float(f) for f in prob.F_d]
        c = [2.0 * x * math.sqrt(m) for x, m in zip(self.xi_max.tolist(), prob.mass_kg.tolist(), strict=True)]
        root_max = math.sqrt(k_max)
        S_k, S_d = k_max, (max(c) * root_max) or 1.0
        k_prev = [min(max(k, k_min), k_max) for k in prob.k_prev.tolist()]
        a = [x * S_k for x in e]
        b = [x * S_d for x in v]
        Q, R, Rd = p.weight_force, p.weight_stiffness * S_k * S_k, p.weight_damping * S_d * S_d
        u0 = k_min / S_k
        w_ref = [ci * math.sqrt(k) / S_d for ci, k in zip(c, k_prev, strict=True)]
        H_diag = [2.0 * (Q * ai * ai + R) for ai in a] + [2.0 * (Q * bi * bi + Rd) for bi in b]
        H_off = [2.0 * Q * ai * bi for ai, bi in zip(a, b, strict=True)]
        g = [-2.0 * (Q * a[i] * F_d[i] + R * u0) for i in range(3)] + \
            [-2.0 * (Q * b[i] * F_d[i] + Rd * w_ref[i]) for i in range(3)]
        # rows: force (3), tank (1), damping-bound tangents (3); simple bounds on (u, w) first
        rows = [[0.0] * 6 for _ in range(7)]
        lo = [u0] * 3 + [0.0] * 3 + [-_INF] * 7
        hi = [1.0] * 3 + [ci * root_max / S_d for ci in c] + [_INF] * 7
        for i in range(3):
            rows[i][i], rows[i][3 + i] = a[i], b[i]
        dropped = 0
        if prob.F_min is not None or prob.F_max is not None:
            f_lo, f_hi = reachable_forces(prob.e, prob.v, np.array(c), k_min, k_max)
            for i in range(3):
                want_lo = -_INF if prob.F_min is None else float(prob.F_min[i])
                want_hi = _INF if prob.F_max is None else float(prob.F_max[i])
                if max(want_lo, float(f_lo[i])) <= min(want_hi, float(f_hi[i])):
                    lo[6 + i], hi[6 + i] = want_lo, want_hi
                else:
                    dropped += 1
        if prob.tank_headroom_J is not None:
            credit = prob.dt_s * prob.sigma
            rows[3] = [0.5 * x * x * S_k for x in e] + [-credit * x * x * S_d for x in v]
            hi[9] = prob.tank_headroom_J + 0.5 * sum(x * x * k for x, k in zip(e, k_prev, strict=True))
        # sequential QP on the damping bound: its tangent at k_j, with the bound's curvature times its
        # multiplier added to the Hessian (Newton on the optimality conditions), started from the
        # previous step's k and curvature (warm start); an axis whose bound is inactive needs no
        # tangent update unless its solution violates the bound
        tol = p.cut_tolerance * max(c) * root_max
        z = self._z_prev
        status, solves = 0, 0
        k_j = list(k_prev)
        curvature = list(self._curvature)
        z_list: list[float] | None = None
        for _ in range(_MAX_ITERATIONS):
            for i in range(3):
                r = math.sqrt(k_j[i])
                row = rows[4 + i]
                row[i], row[3 + i] = -c[i] / (2.0 * r) * S_k / S_d, 1.0
                hi[10 + i] = c[i] * r / (2.0 * S_d)
            H = np.diag([H_diag[i] + (curvature[i] if i < 3 else 0.0) for i in range(6)])
            for i in range(3):
                H[i, 3 + i] = H[3 + i, i] = H_off[i]
            g_j = [g[i] - curvature[i] * k_j[i] / S_k for i in range(3)] + g[3:]
            z_new, _, status, info = daqp.solve(H, np.array(g_j), np.array(rows), np.array(hi), np.array(lo),
                                                primal_start=z, primal_tol=1e-12)
            solves += 1
            if status < 0 and any(h < _INF for h in hi[6:9]):
                lo[6:9], hi[6:9] = [-_INF] * 3, [_INF] * 3  # the force bounds conflict with the tank
                dropped = 3
                continue
            if status < 0:
                break
            z = np.asarray(z_new, dtype=float)
            z_list = z.tolist()
            lam = info["lam"]
            step, worst, new_curvature = 0.0, -_INF, [0.0, 0.0, 0.0]
            for i in range(3):
                k = min(max(z_list[i] * S_k, k_min), k_max)
                excess = z_list[3 + i] * S_d - c[i] * math.sqrt(k)
                worst = max(worst, excess)
                l_i = abs(float(lam[10 + i]))
                moved = l_i > 0.0 or excess > tol
                if moved or curvature[i] > 0.0:  # where the curvature term shifted this optimum
                    step = max(step, abs(k - k_j[i]) / k)
                if l_i > 0.0:
                    u = k / S_k
                    new_curvature[i] = l_i * (c[i] / S_d) * math.sqrt(S_k) / (4.0 * u * math.sqrt(u))
                if moved:
                    k_j[i] = k
            curvature = new_curvature
            if worst <= tol and step <= _STEP_TOLERANCE:
                break
        self._curvature = np.array(curvature)
        if z is None or status < 0:
            z = np.array([k / S_k for k in k_prev] + w_ref)  # cannot happen with consistent data
        self._z_prev = z
        m = prob.mass_kg
        k = np.minimum(np.maximum(z[:3] * S_k, k_min), k_max)
        root = np.sqrt(k * m)
        d = np.minimum(np.maximum(z[3:] * S_d, 2.0 * self.xi_min * root), 2.0 * self.xi_max * root)
        xi = d / (2.0 * root)
        return QpSolution(k=k, d=d, xi=xi, F_ext=prob.e * k + prob.v * d, solves=solves,
                          force_bounds_dropped=dropped, status=int(status))
