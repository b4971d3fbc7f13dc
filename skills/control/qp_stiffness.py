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

Solved with DAQP (dual active-set) through its reusable workspace (set up once, no allocations per
solve), warm-started from the previous solve's working set and the previous step's curvature; the
variables are scaled (k / k_max, d / d_max) so that the problem is well conditioned. DAQP's C
library is called directly from compiled code (`skills.control.daqp_c`, `qp_kernels.solve_w`), so a
whole step is one compiled call; where the installed daqp is not the version whose C structs that
module was written against, the same iteration drives DAQP's Python `daqp.Model` (slower, same
results).

Every step's first iteration is a DAQP solve. A further Newton iteration only moves the tangent
point, which seldom changes the active set: it is solved first on DAQP's active set from its KKT
system (`qp_kernels.kkt_step`), and that point is accepted only if it satisfies every KKT condition
of the iteration's QP (primal feasibility within 1e-12, multiplier signs); the QP is strictly
convex, so it is then its unique optimum, the one DAQP would return. Otherwise DAQP solves it. The
per-step arithmetic is in `skills.control.qp_kernels` (compiled by numba).
"""

from __future__ import annotations

import ctypes
import math
import weakref
from dataclasses import dataclass

import daqp
import numpy as np

from skills.control import daqp_c
from skills.control import qp_kernels as kernels

_INF = 1e30
_MAX_ITERATIONS = 30
"""Newton iterations at most (DAQP solves and checked KKT steps); some cold starts need 14."""
_PRIMAL_TOLERANCE = 1e-12
_DUAL_TOLERANCE = 1e-12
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
    """DAQP exit flag of the last DAQP solve (1: optimal); 0 if no solve was needed."""
    kkt_steps: int = 0
    """Newton iterations whose QP was solved on the previous iteration's active set (KKT-checked)."""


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
    """Solves `QpProblem`s step after step, warm-started from the previous solution.

    With DAQP's C library at hand (`skills.control.daqp_c.AVAILABLE`) a step is one compiled call
    (`qp_kernels.solve_w`); otherwise (another daqp version) DAQP is driven through its Python
    `daqp.Model`, with the same workspace, warm starts and results. `backend` says which."""

    def __init__(self, params: QpParams) -> None:
        self.params = p = params
        self.xi_max = np.asarray(p.xi_max, dtype=float)
        self.xi_min = np.asarray(p.xi_min, dtype=float)
        self._no_min = np.full(3, -_INF)
        self._no_max = np.full(3, _INF)
        self._W = np.zeros(kernels.WORKSPACE_SIZE)
        self._w = w = kernels.views(self._W)
        w["xi_min"][:], w["xi_max"][:] = self.xi_min, self.xi_max
        w["scalars"][:] = (p.k_min_N_m, p.k_max_N_m, p.weight_force, p.weight_stiffness, p.weight_damping,
                           _STEP_TOLERANCE, _PRIMAL_TOLERANCE, _DUAL_TOLERANCE, p.cut_tolerance,
                           _MAX_ITERATIONS)
        if kernels.solve_w is not None:
            self.backend = "daqp C API"
            self._daqp = _DaqpWorkspace(self._W)
        else:
            why = daqp_c.UNAVAILABLE_REASON or "numba, which calls the C API, is not installed"
            self.backend = f"daqp Python interface ({why})"
            self._daqp = _DaqpModel()

    def reset(self) -> None:
        self._daqp.reset()
        self._w["curvature"][:] = 0.0

    def c_api(self) -> tuple | None:
        """What a compiled caller of `qp_kernels.solve_w` passes for this solver: (workspace buffer,
        handles, problem, workspace, result and settings words, state); None with DAQP's Python
        interface. Ask again after `reset` (DAQP's settings move); after such a call, `check_set_up`."""
        return self._daqp.c_api() if isinstance(self._daqp, _DaqpWorkspace) else None

    def check_set_up(self) -> None:
        """Raise where the last compiled call could not set DAQP up (the workspace is then fresh)."""
        self._daqp.check_set_up()

    def solve(self, prob: QpProblem) -> QpSolution:
        w = self._w
        F_min = self._no_min if prob.F_min is None else prob.F_min
        F_max = self._no_max if prob.F_max is None else prob.F_max
        use_tank = prob.tank_headroom_J is not None
        solves, dropped, status, kkt_steps = self._daqp.solve(
            self, prob.e, prob.v, prob.F_d, prob.mass_kg, prob.k_prev, F_min, F_max,
            prob.F_min is not None or prob.F_max is not None, prob.tank_headroom_J if use_tank else 0.0,
            use_tank, prob.dt_s * prob.sigma)
        k, d, xi, F = w["k"].copy(), w["d"].copy(), w["xi"].copy(), w["F"].copy()
        return QpSolution(k=k, d=d, xi=xi, F_ext=F, solves=solves, force_bounds_dropped=dropped,
                          status=status, kkt_steps=kkt_steps)


class _DaqpWorkspace:
    """A DAQP workspace driven through DAQP's C API: the problem struct points into the solver's
    buffer once and for all, and `qp_kernels.solve_w` updates, solves and iterates in one call."""

    def __init__(self, W: np.ndarray) -> None:
        offset = kernels.OFFSET
        address = W.ctypes.data
        self._W = W

        def at(name: str) -> int:
            return address + 8 * offset[name]

        self._zero_sense = np.zeros(13, dtype=np.intc)
        self._setup_time = np.zeros(1)
        self._problem = daqp_c.Problem(6, 13, 6, at("H"), at("g_j"), at("rows"), at("hi"), at("lo"),
                                       self._zero_sense.ctypes.data, None, 0, 0)
        self._result = daqp_c.Result(at("daqp_x"), at("daqp_lam"))
        self._work = daqp_c.Workspace()
        self._problem_words = daqp_c.struct_words(self._problem, np.int64)
        self._workspace_words = daqp_c.struct_words(self._work, np.int64)
        self._result_ints = daqp_c.struct_words(self._result, np.int32)
        self._handles = np.zeros(kernels.HANDLES, dtype=np.int64)
        self._handles[kernels.HANDLE_SETUP] = daqp_c.SETUP_ADDRESS
        self._handles[kernels.HANDLE_UPDATE] = daqp_c.UPDATE_ADDRESS
        self._handles[kernels.HANDLE_SOLVE] = daqp_c.SOLVE_ADDRESS
        self._handles[kernels.HANDLE_PROBLEM] = ctypes.addressof(self._problem)
        self._handles[kernels.HANDLE_WORKSPACE] = ctypes.addressof(self._work)
        self._handles[kernels.HANDLE_RESULT] = ctypes.addressof(self._result)
        self._handles[kernels.HANDLE_SETUP_TIME] = self._setup_time.ctypes.data
        self._handles[kernels.HANDLE_ZERO_SENSE] = self._zero_sense.ctypes.data
        self._state = np.zeros(kernels.STATE_SIZE, dtype=np.int64)
        self._settings_words = np.zeros(0)
        self._finalizer = weakref.finalize(self, _free_workspace, self._work, self._problem)
        self.reset()

    def reset(self) -> None:
        """A fresh workspace (set up by the next solve), as a new `daqp.Model` would be."""
        _free_workspace(self._work)
        ctypes.memset(ctypes.addressof(self._work), 0, ctypes.sizeof(self._work))
        daqp_c.allocate_daqp_settings(ctypes.addressof(self._work))
        self._settings_words = daqp_c.struct_words(daqp_c.settings_of(self._work), np.float64)
        self._state[:] = 0

    def c_api(self) -> tuple:
        return (self._W, self._handles, self._problem_words, self._workspace_words, self._result_ints,
                self._settings_words, self._state)

    def check_set_up(self) -> None:
        state = self._state
        if state[kernels.STATE_SET_UP] == 0:
            flag = int(state[kernels.STATE_SETUP_FLAG])
            self.reset()  # a failed setup freed DAQP's settings
            raise RuntimeError(f"DAQP could not set up the stiffness QP (exit flag {flag})")

    def solve(self, qp: StiffnessQp, e, v, F_d, m, k_prev, F_min, F_max, use_force, headroom, use_tank,
              credit) -> tuple[int, int, int, int]:
        state = self._state
        kernels.solve_w(self._W, e, v, F_d, m, k_prev, F_min, F_max, use_force, headroom, use_tank, credit,
                        qp.params.cut_tolerance, _MAX_ITERATIONS, _PRIMAL_TOLERANCE, self._handles,
                        self._problem_words, self._workspace_words, self._result_ints, self._settings_words,
                        state)
        self.check_set_up()
        return (int(state[kernels.STATE_SOLVES]), int(state[kernels.STATE_DROPPED]),
                int(state[kernels.STATE_STATUS]), int(state[kernels.STATE_KKT_STEPS]))


def _free_workspace(work: daqp_c.Workspace, problem: daqp_c.Problem | None = None) -> None:
    """Free what DAQP allocated in `work` (as the Python interface's deallocation does); `problem`,
    which `work` points to, is held until then."""
    address = ctypes.addressof(work)
    daqp_c.free_daqp_workspace(address)
    daqp_c.free_daqp_ldp(address)


class _DaqpModel:
    """The same solve driven through DAQP's Python interface (`daqp.Model`), for a daqp version
    whose C structs `skills.control.daqp_c` was not written against."""

    def __init__(self) -> None:
        self._model = None
        self._cold = False
        self._lo_set = np.zeros(13)
        self._no_sense = np.zeros(13, dtype=np.int32)

    def reset(self) -> None:
        self._model = None

    def solve(self, qp: StiffnessQp, e, v, F_d, m, k_prev, F_min, F_max, use_force, headroom, use_tank,
              credit) -> tuple[int, int, int, int]:
        p = qp.params
        k_max = p.k_max_N_m
        W, w = qp._W, qp._w
        H, g_j, rows, lo, hi = w["H"], w["g_j"], w["rows"], w["lo"], w["hi"]
        S_d, dropped, c_max = kernels.prepare_w(W, e, v, F_d, m, k_prev, F_min, F_max, use_force, headroom,
                                                use_tank, credit)
        tol = p.cut_tolerance * c_max * math.sqrt(k_max)
        status, solves, kkt_steps, state = 0, 0, 0, 0
        left = _MAX_ITERATIONS
        model = self._model
        while left > 0:
            if model is None:  # the workspace, once (its memory is reused by every later solve)
                model = self._model = daqp.Model()
                model.setup(H, g_j, rows, hi, lo)
                model.settings = {"primal_tol": _PRIMAL_TOLERANCE}
                self._lo_set = lo.copy()
            elif self._cold:  # after a failure, do not start from its working set
                model.update(H=H, f=g_j, A=rows, bupper=hi, blower=lo, sense=self._no_sense)
                self._lo_set[:] = lo
            elif np.array_equal(lo, self._lo_set):  # warm start: the previous solve's working set
                model.update(H=H, f=g_j, A=rows, bupper=hi)  # (the lower bounds seldom change)
            else:
                model.update(H=H, f=g_j, A=rows, bupper=hi, blower=lo)
                self._lo_set[:] = lo
            z, _, status, info = model.solve()
            solves += 1
            left -= 1
            self._cold = status < 0
            if status < 0 and (hi[6:9] < _INF).any():
                lo[6:9], hi[6:9] = -_INF, _INF  # the force bounds conflict with the tank: drop them
                dropped = 3
                continue
            if status < 0:
                break
            # further Newton iterations on this active set while it stays optimal (KKT-checked)
            state, steps = kernels.newton_w(W, z, info["lam"], m, e, v, S_d, tol, left)
            kkt_steps += steps
            left -= steps
            if state != 0:
                break
        if state == 0:  # no solution (cannot happen with consistent data): keep the previous stiffness
            w["curvature"][:] = 0.0
            kernels.finish(np.concatenate([w["k_prev"] / k_max, w["w_ref"]]), m, qp.xi_min, qp.xi_max,
                           k_max, S_d, p.k_min_N_m, k_max, e, v, w["k"], w["d"], w["xi"], w["F"])
        return solves, dropped, int(status), kkt_steps
