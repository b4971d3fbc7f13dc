"""A globally asymptotically stable dynamical system x_dot = f(x) learned from demonstrations.

Paper 003 section III-B asks for x_dot = f(x) encoded by a GMM and stable at its attractor x*.
This is the linear-parameter-varying form (LPV-DS, Figueroa & Billard 2018):

    f(x) = sum_k h_k(x) A_k (x - x*),   h_k(x) = posterior of component k of a GMM on positions,

with a quadratic Lyapunov function V(x) = (x - x*)^T P (x - x*), P = R^T R. Figueroa & Billard ask
for A_k^T P + P A_k < 0 (negative definite). That alone lets a component sit at the stability margin,
with a mode so slow that a rollout crawls to the goal many demonstration durations late. Here every
component satisfies the decay-rate form of the constraint (Boyd, El Ghaoui, Feron & Balakrishnan,
"Linear Matrix Inequalities in System and Control Theory", SIAM 1994, sec. 5.1.1):

    A_k^T P + P A_k <= -2 c P,   i.e. sym(R A_k R^-1) <= -c I,

so dV/dt <= -2 c V for every x (h_k >= 0, sum_k h_k = 1) and |x(t) - x*|_P <= exp(-c t) |x(0) - x*|_P
from any start, whatever the data: a guaranteed arrival time, not only stability. c is a fraction
(`LPVDSParams.margin`) of the demonstrated contraction rate, and `select_model` chooses that fraction
together with the number of components, on the training data: the best-following model among those
that arrive on time from the training starts and from the corners of 1.5x the training data's
box.

Fitting: (1) a GMM on positions and velocity directions gives the activations h_k (its position
marginal); (2) P is chosen to make the demonstrated velocities as compatible as possible with
decreasing V (a small smooth optimisation over P = L L^T, in the spirit of the LPV-DS papers' P
estimation); (3) with N_k = R A_k R^-1 the constraint reads sym(N_k) <= -c I, a convex set with an
exact projection (clip the eigenvalues of the symmetric part), and the velocity error is a convex
quadratic in N_k, so the constrained least-squares problem is solved to optimality by accelerated
projected gradient (FISTA).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np
from scipy.optimize import minimize

from skills.learning._checks import as_samples
from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.io import data_hash

MOVING_SPEED_FRACTION = 0.01
"""Samples slower than this fraction of the fastest demonstrated speed count as resting (recorded
demonstrations often rest at the goal); the contraction rate behind the stability margin is measured
on the others."""

ARRIVAL_TOL_FRACTION = 0.01
"""Default arrival tolerance of `LPVDS.rollout`: this fraction of the demonstrations' extent (the
largest distance of a demonstrated position from the attractor), so it suits data in any unit."""


BOX_SCALE = 1.5
"""`select_model` checks arrival from this multiple of the training data's bounding box."""

MARGIN_CANDIDATES = (0.02, 0.05, 0.1, 0.2, 0.3, 0.5)
"""Rate margins `select_model` tries (fractions of the demonstrated contraction rate)."""

ARRIVAL_BUDGET = (2.0, 4.5)
"""`select_model`'s arrival deadlines in demonstration durations: from the training starts, and
from the corners and edge midpoints of 1.5x the training data's box."""


@dataclass(frozen=True)
class LPVDSParams:
    """n_components: GMM components; margin: the guaranteed contraction rate as a fraction of the
    demonstrated one (median speed over median distance to the attractor of the moving samples):
    every component satisfies sym(R A_k R^-1) <= -margin * rate * I with P = R^T R, so the distance
    in the P-metric shrinks at least like exp(-margin * rate * t); fista_iter: iterations of the
    constrained least squares; seed: GMM initialisation."""

    n_components: int = 8
    margin: float = 0.3
    fista_iter: int = 3000
    seed: int = 0


class LPVDS:
    """x_dot = sum_k h_k(x) A_k (x - x*), stable at the attractor x* with Lyapunov matrix P."""

    model_type = "lpv_ds"

    def __init__(self, gmm: GMM, A, P, attractor, params: LPVDSParams | None = None,
                 arrival_tol: float | None = None):
        self.gmm = gmm
        self.A = np.asarray(A, float)
        self.P = np.asarray(P, float)
        self.attractor = np.asarray(attractor, float)
        self.params = params or LPVDSParams()
        self.dim = self.attractor.size
        self._gate = GMR(_padded(gmm), np.arange(self.dim))  # only its responsibilities are used
        if arrival_tol is None:  # a file without it: the extent estimated from the component means
            arrival_tol = ARRIVAL_TOL_FRACTION * np.linalg.norm(gmm.means - self.attractor, axis=1).max()
        self.arrival_tol = float(arrival_tol)
        self.training_data_hash: str | None = None

    # ----- evaluation ----------------------------------------------------------------------------
    def activations(self, X) -> np.ndarray:
        X = as_samples(X, "positions", n_features=self.dim)
        return self._gate.weights(X)

    def velocity(self, X) -> np.ndarray:
        """f(x) for positions X (N, d)."""
        return self._velocity(as_samples(X, "positions", n_features=self.dim))

    def _velocity(self, X: np.ndarray) -> np.ndarray:
        """f(x) for a checked (N, d) float array (the integrator's inner loop)."""
        h = self._gate._weights(X[:, None, :] - self._gate.mu_in[None])
        return np.einsum("nk,kij,nj->ni", h, self.A, X - self.attractor)

    def lyapunov_rates(self) -> np.ndarray:
        """Largest eigenvalue of A_k^T P + P A_k for each component (all negative)."""
        Q = np.swapaxes(self.A, 1, 2) @ self.P + self.P @ self.A
        return np.linalg.eigvalsh(Q).max(1)

    def contraction_rates(self) -> np.ndarray:
        """Largest eigenvalue of sym(R A_k R^-1), P = R^T R, for each component: with c the largest
        of them (negative), |x(t) - x*|_P <= exp(c t) |x(0) - x*|_P from any start."""
        R = np.linalg.cholesky(self.P).T
        N = R @ self.A @ np.linalg.inv(R)
        return np.linalg.eigvalsh(0.5 * (N + np.swapaxes(N, 1, 2))).max(1)

    def rollout(self, x0, dt_s: float, *, tol: float | None = None, max_time_s: float = 60.0,
                stop_on_arrival: bool = True) -> np.ndarray:
        """Integrate from start(s) x0 ((d,) or (S, d)) with RK4 until every state is within `tol` of
        the attractor (in the data's units; default `arrival_tol`, 1% of the demonstrations' extent)
        or max_time_s passes. Returns (N, S, d) (or (N, d)).

        stop_on_arrival=False integrates to max_time_s whatever the distance: the form to measure
        with (a final error of a rollout stopped on arrival is bounded by the stopping rule)."""
        X = np.atleast_2d(np.asarray(x0, float))
        if X.shape[1] != self.dim or not np.isfinite(X).all():
            raise ValueError(f"start must be finite with {self.dim} entries per row")
        tol = self.arrival_tol if tol is None else tol
        if not tol > 0:
            raise ValueError(f"tol must be positive (a distance in the data's units); got {tol}")
        if not (dt_s > 0 and max_time_s > 0):
            raise ValueError(f"dt_s and max_time_s must be positive; got {dt_s} and {max_time_s}")
        n_steps = int(np.ceil(max_time_s / dt_s))
        out = np.empty((n_steps + 1,) + X.shape)
        out[0] = X
        n = n_steps
        for i in range(1, n_steps + 1):
            k1 = self._velocity(X)
            k2 = self._velocity(X + 0.5 * dt_s * k1)
            k3 = self._velocity(X + 0.5 * dt_s * k2)
            k4 = self._velocity(X + dt_s * k3)
            X = X + dt_s / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            out[i] = X
            if stop_on_arrival and np.all(np.linalg.norm(X - self.attractor, axis=1) < tol):
                n = i
                break
        traj = out[:n + 1]
        return traj[:, 0] if np.ndim(x0) == 1 else traj

    # ----- fitting -------------------------------------------------------------------------------
    @classmethod
    def fit(cls, positions, velocities, attractor=None, params: LPVDSParams | None = None) -> LPVDS:
        """positions, velocities: lists of (N_i, d) arrays (one per demonstration) or stacked arrays.
        attractor defaults to the mean of the demonstrations' final positions."""
        params = params or LPVDSParams()
        return _Stage(positions, velocities, attractor, params).model(params.margin)

    # ----- serialisation -------------------------------------------------------------------------
    def to_arrays(self):
        g_header, g_arrays = self.gmm.to_arrays()
        return {"dim": self.dim, "gmm": g_header, "params": asdict(self.params),
                "arrival_tol": self.arrival_tol}, {
            **{f"gmm_{k}": v for k, v in g_arrays.items()}, "A": self.A, "P": self.P,
            "attractor": self.attractor}

    @classmethod
    def from_arrays(cls, header, arrays):
        gmm = GMM.from_arrays(header["gmm"], {k[4:]: v for k, v in arrays.items() if k.startswith("gmm_")})
        return cls(gmm, arrays["A"], arrays["P"], arrays["attractor"], LPVDSParams(**header["params"]),
                   header.get("arrival_tol"))


class _Stage:
    """The parts of a fit that do not depend on the rate margin (data, activations, P), so that model
    selection refits only the constrained least squares for each margin."""

    def __init__(self, positions, velocities, attractor, params: LPVDSParams):
        self.params = params
        pos_list = positions if isinstance(positions, list | tuple) else [positions]
        vel_list = velocities if isinstance(velocities, list | tuple) else [velocities]
        if len(pos_list) != len(vel_list):
            raise ValueError(f"{len(pos_list)} position arrays but {len(vel_list)} velocity arrays")
        X = np.vstack([as_samples(p, f"positions[{i}]") for i, p in enumerate(pos_list)])
        V = np.vstack([as_samples(v, f"velocities[{i}]") for i, v in enumerate(vel_list)])
        if X.shape != V.shape:
            raise ValueError(f"positions {X.shape} and velocities {V.shape} must have the same shape")
        as_samples(X, "positions", min_samples=max(3 * params.n_components, 2 * X.shape[1] + 2))
        d = X.shape[1]
        x_star = (np.mean([np.asarray(p, float)[-1] for p in pos_list], axis=0) if attractor is None
                  else np.asarray(attractor, float).ravel())
        if x_star.size != d:
            raise ValueError(f"attractor must have {d} entries")
        E = X - x_star
        distance = np.linalg.norm(E, axis=1)
        speed = np.linalg.norm(V, axis=1, keepdims=True)
        moving = speed[:, 0] > MOVING_SPEED_FRACTION * speed.max()
        if not moving.any():
            raise ValueError("the demonstrated velocities are all zero; give velocities of the movement "
                             "(e.g. np.gradient(positions, dt, axis=0))")
        # (1) activations: GMM on positions and velocity directions (EM is invariant to their relative
        # scale), position marginal
        direction = V / np.maximum(speed, 1e-12)
        joint = GMM.fit(np.hstack([X, direction]), EMParams(params.n_components, seed=params.seed))
        self.gmm = GMM(joint.priors, joint.means[:, :d], joint.covariances[:, :d, :d])
        self.h = GMR(_padded(self.gmm), np.arange(d)).weights(X)
        # (2) Lyapunov matrix P = R^T R
        self.P = _fit_lyapunov_matrix(E, V)
        self.R = np.linalg.cholesky(self.P).T
        # the demonstrated contraction rate, from the moving samples (with the demonstrations resting
        # at the goal, the median over all samples can be 0)
        self.rate = float(np.median(speed[moving, 0]) / max(np.median(distance[moving]), 1e-12))
        self.X, self.V, self.E, self.x_star = X, V, E, x_star
        self.pos_list, self.vel_list = pos_list, vel_list
        self.arrival_tol = ARRIVAL_TOL_FRACTION * distance.max()

    def model(self, margin: float) -> LPVDS:
        """(3) the constrained least squares for a contraction rate margin * rate."""
        if not margin > 0:
            raise ValueError(f"margin must be positive (a fraction of the demonstrated rate); got {margin}")
        A = _fit_lpv_matrices(self.E, self.V, self.h, self.R, margin * self.rate, self.params.fista_iter)
        params = replace(self.params, margin=float(margin))
        model = LPVDS(self.gmm, A, self.P, self.x_star, params, self.arrival_tol)
        model.training_data_hash = data_hash(self.X, self.V)
        if not np.all(model.lyapunov_rates() < 0):  # cannot happen after the projection
            raise RuntimeError("stability constraint violated after the fit")
        return model


def box_starts(positions, scale: float = BOX_SCALE, pad: float = 0.0) -> np.ndarray:
    """Corners and edge midpoints (3^d - 1 points) of the positions' bounding box scaled by `scale`
    about its centre and widened by `pad` on every side: deterministic starts for checking arrival."""
    X = np.vstack([np.atleast_2d(np.asarray(p, float)) for p in positions])
    lo, hi = X.min(0), X.max(0)
    centre, half = 0.5 * (lo + hi), 0.5 * scale * (hi - lo) + pad
    grid = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * X.shape[1], indexing="ij")).reshape(X.shape[1], -1).T
    grid = grid[np.abs(grid).sum(1) > 0]
    return centre + grid * half


def check_starts(positions) -> list[tuple[np.ndarray, float]]:
    """(starts, deadline in demonstration durations) that `select_model` checks: the training starts
    by ARRIVAL_BUDGET[0], the corners and edge midpoints of 1.5x the data's box by ARRIVAL_BUDGET[1]."""
    starts = np.array([np.asarray(p, float)[0] for p in positions])
    return [(starts, ARRIVAL_BUDGET[0]), (box_starts(positions), ARRIVAL_BUDGET[1])]


def select_model(positions, velocities, dt_s: float, candidates=(6, 8, 10, 12), attractor=None,
                 params: LPVDSParams | None = None, *, margins=MARGIN_CANDIDATES,
                 sample_dt_s: float | None = None) -> tuple[LPVDS, dict[tuple[int, float], float]]:
    """Fit one LPV-DS per candidate number of components and rate margin, and keep the one whose
    rollouts from the training demonstrations' starts follow them best (mean DTW RMS) among those
    that arrive on time. Uses training data only.

    With `sample_dt_s` (the demonstrations' sampling interval) a candidate arrives on time when its
    rollouts from `check_starts` are within `arrival_tol` of the attractor by their deadlines (in
    units of the mean demonstration duration T; the rollouts stop once all have arrived). If none
    does, the least late wins (largest distance at a deadline over arrival_tol). Without
    `sample_dt_s` only the DTW counts. Returns the model and the DTW score of every (K, margin).
    """
    params = params or LPVDSParams()
    pos_list = positions if isinstance(positions, list | tuple) else [positions]
    vel_list = velocities if isinstance(velocities, list | tuple) else [velocities]
    scores, ranked = {}, []
    T = None if sample_dt_s is None else sample_dt_s * float(np.mean([len(p) - 1 for p in pos_list]))
    checks = check_starts(pos_list)
    for k in candidates:
        stage = _Stage(pos_list, vel_list, attractor, replace(params, n_components=k))
        for margin in margins:
            model = stage.model(margin)
            scores[(k, margin)] = score = evaluate(model, pos_list, vel_list, dt_s)["dtw_rms"]
            late = 0.0 if T is None else _lateness(model, checks, dt_s, T)
            ranked.append((late >= 1.0, late if late >= 1.0 else 0.0, score, k, margin, model))
    best = min(ranked, key=lambda r: r[:5])
    return best[5], scores


def _lateness(model: LPVDS, checks, dt_s: float, T: float) -> float:
    """Largest distance to the attractor at the deadlines of `check_starts`, over `arrival_tol`
    (< 1: on time). One rollout of all starts, stopped once every one has arrived."""
    starts = np.vstack([x0 for x0, _ in checks])
    traj = model.rollout(starts, dt_s, max_time_s=max(b for _, b in checks) * T)
    late, first = 0.0, 0
    for x0, budget in checks:
        step = min(int(np.ceil(budget * T / dt_s)), len(traj) - 1)
        end = traj[step, first:first + len(x0)]
        late = max(late, float(np.linalg.norm(end - model.attractor, axis=1).max()) / model.arrival_tol)
        first += len(x0)
    return late


def _padded(gmm: GMM) -> GMM:
    """The positions GMM with one dummy output column, so GMR's gating can be reused."""
    K, d = gmm.means.shape
    covs = np.zeros((K, d + 1, d + 1))
    covs[:, :d, :d] = gmm.covariances
    covs[:, d, d] = 1.0
    return GMM(gmm.priors, np.hstack([gmm.means, np.zeros((K, 1))]), covs)


def _fit_lyapunov_matrix(E: np.ndarray, V: np.ndarray) -> np.ndarray:
    """P = L L^T (trace 1) minimising the mean squared positive part of the normalised dV/dt of the
    data, cos-like terms e^T P v / (|e| |v| |P|), plus a mild pull towards isotropy."""
    d = E.shape[1]
    norm = np.linalg.norm(E, axis=1) * np.linalg.norm(V, axis=1)
    keep = norm > 1e-12 * norm.max()
    E, V, norm = E[keep], V[keep], norm[keep]
    il = np.tril_indices(d)

    def unpack(theta):
        L = np.zeros((d, d))
        L[il] = theta
        P = L @ L.T + 1e-6 * np.eye(d)
        return P / np.trace(P)

    def loss(theta):
        P = unpack(theta)
        c = np.einsum("ni,ij,nj->n", E, P, V) / norm
        viol = np.maximum(c + 0.01, 0.0)
        return (viol**2).mean() + 1e-3 * ((P - np.eye(d) / d) ** 2).sum()

    theta0 = np.eye(d)[il] / np.sqrt(d)
    # the same tolerances under each method's own option names
    method, tolerances = (("Nelder-Mead", {"xatol": 1e-8, "fatol": 1e-12}) if d <= 2
                          else ("Powell", {"xtol": 1e-8, "ftol": 1e-12}))
    res = minimize(loss, theta0, method=method, options={"maxiter": 4000, **tolerances})
    P = unpack(res.x if res.fun <= loss(theta0) else theta0)
    return 0.5 * (P + P.T)


def _project(M: np.ndarray, eps: float) -> np.ndarray:
    """Frobenius projection onto {M : sym(M) <= -eps I}: keep the skew part, clip the symmetric part."""
    S = 0.5 * (M + np.swapaxes(M, 1, 2))
    W = M - S
    w, Q = np.linalg.eigh(S)
    S = (Q * np.minimum(w, -eps)[:, None, :]) @ np.swapaxes(Q, 1, 2)
    return S + W


def _fit_lpv_matrices(E, V, h, R, rate, n_iter) -> np.ndarray:
    """A_k = R^-1 N_k R minimising sum_n |v_n - sum_k h_nk A_k e_n|^2 s.t. sym(N_k) <= -rate I, by
    FISTA (P = R^T R; in the coordinates y = R e the system is y_dot = sum_k h_k N_k y)."""
    N, d = E.shape
    K = h.shape[1]
    R_inv = np.linalg.solve(R, np.eye(d))
    Y = E @ R.T
    # prediction = sum_k h_nk R^-1 N_k y_n; as a linear map of vec(N) (row-major per k):
    # d pred_i / d N_k[a, b] = h_nk R^-1[i, a] y_n[b]
    G = np.einsum("nk,ia,nb->nikab", h, R_inv, Y).reshape(N * d, K * d * d)
    y = V.reshape(N * d)
    H = G.T @ G / N
    g = G.T @ y / N
    L = np.linalg.eigvalsh(H).max()
    step = 1.0 / max(L, 1e-300)
    # start from the projected unconstrained solution
    m = np.linalg.lstsq(H + 1e-9 * L * np.eye(K * d * d), g, rcond=None)[0]
    x = _project(m.reshape(K, d, d), rate)
    z, t = x.copy(), 1.0
    for _ in range(n_iter):
        grad = (H @ z.ravel() - g).reshape(K, d, d)
        x_new = _project(z - step * grad, rate)
        t_new = 0.5 * (1 + np.sqrt(1 + 4 * t * t))
        z = x_new + (t - 1) / t_new * (x_new - x)
        x, t = x_new, t_new
    return R_inv @ x @ R


def arrival_time(traj: np.ndarray, attractor, dt_s: float, radius: float) -> np.ndarray:
    """For a rollout (N, S, d) or (N, d) sampled every dt_s: the first time after which each state
    stays within `radius` of the attractor until the end (inf if it is outside at the end)."""
    traj = np.asarray(traj, float)
    dist = np.linalg.norm(traj - np.asarray(attractor, float), axis=-1)
    dist = dist[:, None] if dist.ndim == 1 else dist
    outside = dist >= radius
    last_out = np.where(outside.any(0), outside.shape[0] - 1 - np.argmax(outside[::-1], 0), -1)
    t = (last_out + 1) * dt_s
    t = np.where(outside[-1], np.inf, t)
    return t if traj.ndim == 3 else t[0]


def evaluate(model: LPVDS, positions, velocities, dt_s: float, *, tol: float | None = None,
             max_time_s: float = 60.0, sample_dt_s=None, radius: float | None = None):
    """Metrics of rollouts from the demonstrations' starts, for held-out demonstrations.

    Shape: velocity RMSE, mean direction error (degrees), DTW distance of the rollouts stopped within
    `tol` of the attractor (default the model's `arrival_tol`), final distance at that stop.
    Timing (when `sample_dt_s`, the demonstrations' sampling interval, is given): the rollouts then
    run to max_time_s without stopping; `time_rmse` compares rollout and demonstration at equal times
    over the demonstration's duration T, `arrival_T` is the time after which each rollout stays within
    `radius` (default `tol`) of the attractor, in units of its T (max over the demonstrations),
    `distance_at_2T` the largest distance to the attractor at 2 T.
    """
    from skills.learning.dtw import dtw

    tol = model.arrival_tol if tol is None else tol
    timed = sample_dt_s is not None
    vel_err, ang, dtw_dist, dtw_rms, final = [], [], [], [], []
    starts = np.array([np.asarray(p)[0] for p in positions])
    traj = model.rollout(starts, dt_s, tol=tol, max_time_s=max_time_s, stop_on_arrival=not timed)
    full = traj
    if timed:  # the shape metrics on the rollout as the stopping rule would have cut it
        arrived = np.all(np.linalg.norm(traj - model.attractor, axis=2) < tol, axis=1)
        arrived[0] = False
        traj = traj[: int(np.argmax(arrived)) + 1] if arrived.any() else traj
        sample_dt = np.broadcast_to(np.asarray(sample_dt_s, float), (len(positions),))
        radius = tol if radius is None else radius
        t_roll = dt_s * np.arange(full.shape[0])
        arrival = arrival_time(full, model.attractor, dt_s, radius)
        time_rmse, arrival_T, at_2T = [], [], []
    for i, (p, v) in enumerate(zip(positions, velocities, strict=True)):
        p, v = np.asarray(p, float), np.asarray(v, float)
        f = model.velocity(p)
        vel_err.append(((f - v) ** 2).sum(1))
        sp = np.linalg.norm(f, axis=1) * np.linalg.norm(v, axis=1)
        ok = sp > 1e-9 * max(sp.max(), 1e-300)
        cos = np.clip((f * v).sum(1)[ok] / sp[ok], -1, 1)
        ang.append(np.degrees(np.arccos(cos)))
        roll = traj[:, i]
        path, dist = dtw(roll[:: max(1, len(roll) // 1000)], p)
        dtw_dist.append(dist)
        dtw_rms.append(dist / np.sqrt(len(path)))
        final.append(np.linalg.norm(roll[-1] - model.attractor))
        if timed:
            T = sample_dt[i] * (len(p) - 1)
            t_demo = sample_dt[i] * np.arange(len(p))
            at = np.stack([np.interp(t_demo, t_roll, full[:, i, j]) for j in range(model.dim)], 1)
            time_rmse.append(np.sqrt(((at - p) ** 2).sum(1).mean()))
            arrival_T.append(arrival[i] / T)
            x2 = [np.interp(2 * T, t_roll, full[:, i, j]) for j in range(model.dim)]
            at_2T.append(np.linalg.norm(np.array(x2) - model.attractor) if 2 * T <= t_roll[-1] else np.nan)
    out = {
        "velocity_rmse": float(np.sqrt(np.concatenate(vel_err).mean())),
        "direction_error_deg": float(np.concatenate(ang).mean()),
        "dtw_distance": float(np.mean(dtw_dist)),
        "dtw_rms": float(np.mean(dtw_rms)),
        "final_distance_max": float(np.max(final)),
        "rollout_steps": int(traj.shape[0]),
    }
    if timed:
        out.update(time_rmse=float(np.mean(time_rmse)), arrival_T=float(np.max(arrival_T)),
                   distance_at_2T=float(np.max(at_2T)))
    return out
