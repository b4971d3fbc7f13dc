"""Discrete dynamic movement primitives (Ijspeert et al. 2013; paper 001 Eq. 14-18, Table 1).

    tau v_dot = alpha_z (beta_z (g - y) - v) + F(x)          (14)
    tau y_dot = v                                            (15)
    F(x) = sum_i psi_i(x) w_i / sum_i psi_i(x) * x * (g - y0) (16)
    psi_i(x) = exp(-h_i (x - c_i)^2)                         (17)
    tau x_dot = -alpha_x x,  x(0) = 1                         (18)

All dimensions share one canonical system. tau = tau_s * duration_s, so the Table 1 gains apply to a
movement of any duration (tau_s = 1 reproduces the demonstrated speed). The basis centres are the
phase at equally spaced times, the widths make neighbouring basis functions overlap at
`basis_overlap`, and alpha_x makes the phase reach 0.01 at t = tau.

Robust when g ~ y0: a dimension whose demonstrated amplitude |g - y0| is below `amplitude_tol` (relative
to the demonstration's range) is fitted and reproduced without the (g - y0) factor, so its weights
stay finite and its shape is kept; the other dimensions use Eq. 16 as written.
`scale_forcing=False` drops the factor for every dimension: that is the variant implemented by
movement-primitives, whose forcing term is not scaled by (g - y0).

Integration is semi-implicit Euler at dt_s (velocity first, then position, forcing term at the end of
the step), the scheme of movement-primitives' "euler" integrators. Because the forcing term depends
on time only, the transformation system is a linear recurrence in the position error driven by F(t);
it is evaluated in one call of `scipy.signal.lfilter`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from skills.learning._checks import as_samples
from skills.learning.io import data_hash


@dataclass(frozen=True)
class DMPParams:
    """DMP hyper-parameters; defaults from paper 001 Table 1 (N = 100, alpha_z = 80, beta_z = 20,
    tau_s = 1). `regularisation` is the ridge coefficient relative to the mean diagonal of the
    regression's normal matrix: it keeps the weights of the last (small-phase) basis functions from
    growing so large that the forcing term still pushes after the movement's duration.

    The names follow paper 001 (Ijspeert et al. 2013). movement_primitives names the same
    quantities differently, and its `alpha_z` is a different gain (use `from_movement_primitives`):

    ==========================  =====================================  ==========================
    here                        meaning                                movement_primitives DMP
    ==========================  =====================================  ==========================
    alpha_z                     transformation-system damping gain     alpha_y (default 25)
    beta_z                      transformation-system stiffness gain   beta_y (default 6.25)
    alpha_x                     canonical-system decay (phase)         alpha_z (-ln 0.01)
    n_basis                     basis functions per dimension          n_weights_per_dim (10)
    regularisation              ridge coefficient (relative)           imitate(regularization_
                                                                       coefficient=...) (absolute)
    scale_forcing=False         forcing term not scaled by (g - y0)    its only variant
    tau_s * duration            temporal scaling tau                   execution_time
    ==========================  =====================================  ==========================
    """

    n_basis: int = 100
    alpha_z: float = 80.0
    beta_z: float = 20.0
    tau_s: float = 1.0
    alpha_x: float = float(np.log(100.0))
    basis_overlap: float = 0.8
    scale_forcing: bool = True
    regularisation: float = 1e-3
    amplitude_tol: float = 1e-3

    def __post_init__(self):
        if isinstance(self.n_basis, bool) or int(self.n_basis) != self.n_basis or self.n_basis < 2:
            raise ValueError(f"n_basis must be a whole number, at least 2; got {self.n_basis}")
        object.__setattr__(self, "n_basis", int(self.n_basis))
        for name in ("alpha_z", "beta_z", "tau_s", "alpha_x"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive; got {getattr(self, name)}")
        if not 0 < self.basis_overlap < 1:
            raise ValueError(f"basis_overlap must be in (0, 1); got {self.basis_overlap}")

    @classmethod
    def from_movement_primitives(cls, *, alpha_y: float = 25.0, beta_y: float = 6.25,
                                 alpha_z: float | None = None, n_weights_per_dim: int = 10,
                                 regularization_coefficient: float = 0.0, **kwargs) -> DMPParams:
        """Parameters named as movement_primitives' `DMP(...)` and `imitate(...)` take them (with
        its defaults), for its variant: forcing term not scaled by (g - y0). Its alpha_y / beta_y
        are our alpha_z / beta_z and its alpha_z (canonical system) is our alpha_x.
        `regularization_coefficient` maps to `regularisation` only for 0 (it is absolute there,
        relative here). Other keywords are DMPParams fields."""
        if regularization_coefficient != 0.0:
            raise ValueError("movement_primitives' regularization_coefficient is absolute and ours "
                             "(regularisation) is relative to the normal matrix; pass regularisation=... "
                             "instead of a non-zero regularization_coefficient")
        clash = {"alpha_x", "beta_z", "n_basis"} & set(kwargs)
        if clash or "alpha_z" in kwargs:
            raise ValueError(f"give movement_primitives' names (alpha_y, beta_y, alpha_z, n_weights_per_dim) "
                             f"here, not ours: {sorted(clash)}")
        kwargs.setdefault("scale_forcing", False)
        kwargs.setdefault("regularisation", 0.0)
        return cls(n_basis=n_weights_per_dim, alpha_z=alpha_y, beta_z=beta_y,
                   alpha_x=float(np.log(100.0)) if alpha_z is None else alpha_z, **kwargs)


class DMP:
    """A fitted discrete DMP over d dimensions."""

    model_type = "dmp"

    def __init__(self, params: DMPParams, weights, y0, goal, duration_s: float, scaled):
        self.params = params
        self.weights = np.asarray(weights, float)  # (d, n_basis)
        self.y0 = np.asarray(y0, float)
        self.goal = np.asarray(goal, float)
        self.duration_s = float(duration_s)
        self.scaled = np.asarray(scaled, bool)
        self.centres, self.widths = basis(params)
        self.training_data_hash: str | None = None

    @property
    def n_dims(self) -> int:
        return self.y0.size

    # ----- basis and forcing term ----------------------------------------------------------------
    def features(self, x: np.ndarray) -> np.ndarray:
        """x * psi_i(x) / sum_j psi_j(x), shape (len(x), n_basis)."""
        psi = np.exp(-self.widths * (x[:, None] - self.centres) ** 2)
        return x[:, None] * psi / psi.sum(1, keepdims=True)

    def phase(self, t: np.ndarray, tau: float) -> np.ndarray:
        return np.exp(-self.params.alpha_x * t / tau)

    # ----- fitting -------------------------------------------------------------------------------
    @classmethod
    def fit(cls, demos, params: DMPParams | None = None) -> DMP:
        """Fit from one or more demonstrations, each (t (N,), y (N, d)) with zero final velocity:
        one (t, y) tuple, or a list or tuple of such pairs.

        The forcing-term targets of all demonstrations are stacked into one ridge regression.
        """
        params = params or DMPParams()
        demos = demonstration_list(demos)
        model = None
        rows, targets, raw = [], [], []
        dim = None
        for i, (t, y) in enumerate(demos):
            t = np.asarray(t, float).ravel()
            y = as_samples(y, f"demo {i} positions", min_samples=3)
            dim = y.shape[1] if dim is None else dim
            if y.shape != (t.size, dim):
                raise ValueError(f"demo {i}: expected {t.size} samples of {dim} dimensions, got {y.shape}")
            if not np.all(np.diff(t) > 0):
                raise ValueError(f"demo {i}: times must be strictly increasing")
            raw.append(np.c_[t, y])
        ys = [np.asarray(d[1], float).reshape(len(d[0]), -1) for d in demos]
        amplitudes = np.array([y[-1] - y[0] for y in ys])
        ranges = np.array([np.ptp(y, axis=0) for y in ys])
        scaled = np.full(dim, params.scale_forcing)
        scaled &= np.all(np.abs(amplitudes) > params.amplitude_tol * np.maximum(ranges, 1e-300), axis=0)
        durations = []
        for (t, _), y, amp in zip(demos, ys, amplitudes, strict=True):
            t = np.asarray(t, float).ravel()
            T = t[-1] - t[0]
            durations.append(T)
            tau = params.tau_s * T
            F = forcing_targets(t, y, params, tau)
            if model is None:
                model = cls(params, np.zeros((dim, params.n_basis)), y[0], y[-1], T, scaled)
            rows.append(model.features(model.phase(t - t[0], tau)))
            targets.append(np.where(scaled, F / np.where(scaled, amp, 1.0), F))
        Phi, Ft = np.vstack(rows), np.vstack(targets)
        A = Phi.T @ Phi
        A += params.regularisation * np.trace(A) / params.n_basis * np.eye(params.n_basis)
        model.weights = np.linalg.solve(A, Phi.T @ Ft).T
        model.y0 = np.mean([y[0] for y in ys], axis=0)
        model.goal = np.mean([y[-1] for y in ys], axis=0)
        model.duration_s = float(np.mean(durations))
        model.training_data_hash = data_hash(*raw)
        return model

    # ----- reproduction --------------------------------------------------------------------------
    def forcing(self, t: np.ndarray, y0, goal, tau: float) -> np.ndarray:
        """F at times t (N, d) for a movement from y0 to goal."""
        f = self.features(self.phase(t, tau)) @ self.weights.T
        return np.where(self.scaled, f * (goal - y0), f)

    def rollout(self, y0=None, goal=None, duration_s: float | None = None, dt_s: float = 0.001,
                run_time_s: float | None = None):
        """Integrate from y0 (rest) towards goal: returns t (N,), y (N, d), y_dot (N, d).

        Defaults: the demonstrated start, goal and duration. run_time_s may exceed the duration.
        """
        y0 = self.y0 if y0 is None else np.asarray(y0, float).ravel()
        goal = self.goal if goal is None else np.asarray(goal, float).ravel()
        duration_s = self.duration_s if duration_s is None else float(duration_s)
        if y0.size != self.n_dims or goal.size != self.n_dims:
            raise ValueError(f"start and goal must have {self.n_dims} entries")
        if not (duration_s > 0 and dt_s > 0) or not (np.isfinite(y0).all() and np.isfinite(goal).all()):
            raise ValueError("duration_s and dt_s must be positive, start and goal finite")
        run_time_s = duration_s if run_time_s is None else run_time_s
        n = int(round(run_time_s / dt_s))
        t = np.arange(n + 1) * dt_s
        tau = self.params.tau_s * duration_s
        f = self.forcing(t, y0, goal, tau)
        az, bz = self.params.alpha_z, self.params.beta_z
        a1 = dt_s * dt_s * az * bz / tau**2 + dt_s * az / tau - 2.0
        a2 = 1.0 - dt_s * az / tau
        b0 = dt_s * dt_s / tau**2
        den = np.array([1.0, a1, a2])
        from scipy.signal import lfilter, lfiltic  # here, not at import: scipy.signal takes ~1 s to import

        e = np.empty((n + 1, self.n_dims))
        e0 = y0 - goal
        e[0] = e0
        for j in range(self.n_dims):  # zero initial velocity: e_{-1} = e_0
            zi = lfiltic([b0], den, y=[e0[j], e0[j]])
            e[1:, j] = lfilter([b0], den, f[1:, j], zi=zi)[0]
        y = e + goal
        yd = np.vstack([np.zeros((1, self.n_dims)), np.diff(e, axis=0) / dt_s])
        return t, y, yd

    # ----- serialisation -------------------------------------------------------------------------
    def to_arrays(self):
        return {"n_dims": self.n_dims, "duration_s": self.duration_s, "params": asdict(self.params)}, {
            "weights": self.weights, "y0": self.y0, "goal": self.goal, "scaled": self.scaled}

    @classmethod
    def from_arrays(cls, header, arrays):
        return cls(DMPParams(**header["params"]), arrays["weights"], arrays["y0"], arrays["goal"],
                   header["duration_s"], arrays["scaled"])


DEMOS_FORM = "one (t, y) tuple or a list/tuple of (t, y) pairs, t (N,) times and y (N, d) positions"


def _is_times(value) -> bool:
    try:
        return np.asarray(value, dtype=float).ndim == 1
    except (TypeError, ValueError):  # e.g. a (t, y) pair: not one array
        return False


def demonstration_list(demos) -> list[tuple]:
    """`demos` as a list of (t, y) pairs, accepting one (t, y) tuple for a single demonstration;
    anything else is refused with a message naming the expected form."""
    if isinstance(demos, tuple) and len(demos) == 2 and _is_times(demos[0]):
        return [demos]
    if not isinstance(demos, list | tuple) or len(demos) == 0:
        raise ValueError(f"demos must be {DEMOS_FORM}; got a {type(demos).__name__}"
                         + (" of length 0" if isinstance(demos, list | tuple) else ""))
    for i, d in enumerate(demos):
        if not (isinstance(d, list | tuple) and len(d) == 2 and _is_times(d[0])):
            what = (f"an array of shape {np.shape(d)}" if isinstance(d, np.ndarray) else
                    f"a {type(d).__name__} of length {len(d)}" if isinstance(d, list | tuple) else
                    f"of type {type(d).__name__}")
            single = len(demos) == 2 and _is_times(demos[0])  # [t, y]
            hint = "; for one demonstration pass the tuple (t, y)" if single else ""
            raise ValueError(f"demos must be {DEMOS_FORM}; item {i} is {what}{hint}")
    return list(demos)


def basis(params: DMPParams) -> tuple[np.ndarray, np.ndarray]:
    """Centres: the phase at n_basis equally spaced times over [0, tau]; widths: overlap at the next
    centre equals `basis_overlap` (the last width repeats the previous one)."""
    c = np.exp(-params.alpha_x * np.linspace(0.0, 1.0, params.n_basis))
    h = np.empty(params.n_basis)
    h[:-1] = -np.log(params.basis_overlap) / np.diff(c) ** 2
    h[-1] = h[-2]
    return c, h


def forcing_targets(t, y, params: DMPParams, tau: float) -> np.ndarray:
    """F_target = tau^2 y_ddot - alpha_z (beta_z (g - y) - tau y_dot), with finite differences
    (np.gradient) and zero final velocity and acceleration."""
    dt = np.gradient(t)
    yd = np.gradient(y, axis=0) / dt[:, None]
    yd[-1] = 0.0
    ydd = np.gradient(yd, axis=0) / dt[:, None]
    ydd[-1] = 0.0
    return tau**2 * ydd - params.alpha_z * (params.beta_z * (y[-1] - y) - tau * yd)
