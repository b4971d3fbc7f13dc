"""GMM and GMR with a Euclidean input (e.g. time) and an output on a manifold (SPD stiffness).

Paper 000 Eq. 8-10 and 15-20. Each component k has an input mean mu_I,k, an output mean M_k on the
manifold and one covariance over [input, normal coordinates of Log_{M_k}(output)] (Eq. 9).

GMR with an SPD output is iterative (Eq. 19-20, with the standard conditioning sign, see below):
starting from an estimate X, each component proposes the tangent vector
    Phi_k = Log_X(M_k) + T_k S_OI,k S_II,k^-1 (t - mu_I,k)
where T_k transports coordinates from M_k to X; then X <- Exp_X(sum_k h_k(t) Phi_k) until the update
vanishes. (Paper 000 prints Log_t(mu_I), i.e. the sign of (mu_I - t); conditioning a Gaussian gives
(t - mu_I). With a Euclidean output this is exactly ordinary GMR, which the tests check.)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from skills.learning import spd
from skills.learning._checks import as_samples
from skills.learning.gaussian import LOG_2PI, lower_factor_inverse, spd_solve
from skills.learning.gmm import EMParams, initial_responsibilities, regularisation
from skills.learning.io import data_hash
from skills.learning.log_domain import logsumexp_rows
from skills.learning.manifolds import EuclideanSpace, SPDSpace
from skills.learning.small_eigh import eigvalsh


def make_space(name: str, dim: int):
    if name == "spd":
        return SPDSpace(dim)
    if name == "euclidean":
        return EuclideanSpace(dim)
    raise ValueError(f"unknown output space {name!r}; use 'spd' or 'euclidean'")


class ManifoldGMM:
    """Mixture over (Euclidean input, manifold output) pairs, fitted by EM in tangent coordinates."""

    model_type = "spd_gmm"

    def __init__(self, space, priors, mu_in, mu_out, covariances):
        self.space = space
        self.priors = np.asarray(priors, float)
        self.mu_in = np.asarray(mu_in, float).reshape(self.priors.size, -1)
        self.mu_out = np.asarray(mu_out, float)
        self.covariances = np.asarray(covariances, float)
        self.em_params: EMParams | None = None
        self.training_data_hash: str | None = None
        self.n_iter_ = 0
        self.log_likelihood_ = np.nan

    @property
    def n_components(self) -> int:
        return self.priors.size

    @property
    def n_inputs(self) -> int:
        return self.mu_in.shape[1]

    # ----- fitting -------------------------------------------------------------------------------
    @classmethod
    def fit(cls, inputs, outputs, params: EMParams | int, space=None, **kwargs) -> ManifoldGMM:
        """Fit to inputs (N, d_in) and outputs (N, n, n) SPD (or (N, m) with an EuclideanSpace)."""
        if not isinstance(params, EMParams):
            params = EMParams(n_components=params, **kwargs)
        K = params.n_components
        T = as_samples(inputs, "inputs", min_samples=max(2 * K, K + 1))
        outputs = np.asarray(outputs, float)
        if space is None:
            space = SPDSpace(outputs.shape[-1]) if outputs.ndim == 3 else EuclideanSpace(outputs.shape[-1])
        if outputs.shape[0] != T.shape[0]:
            raise ValueError(f"inputs have {T.shape[0]} samples but outputs have {outputs.shape[0]}")
        Y = space.check(outputs)
        d_in = T.shape[1]
        features = np.hstack([T, space.to_coords_world(Y)])
        resp = initial_responsibilities(features, params)
        shared = [range(d_in, features.shape[1])] if isinstance(space, SPDSpace) else []  # tangent coords
        reg = regularisation(features, params, shared)
        step = _m_step(space, T, Y, resp, reg, d_in)
        model = cls(space, *step.parameters)
        model.em_params = params
        model.training_data_hash = data_hash(T, Y)
        prev = -np.inf
        for it in range(1, params.max_iter + 1):
            log_resp, ll = model._e_step(T, Y, step.residuals)
            model.n_iter_, model.log_likelihood_ = it, ll
            converged = params.stops(ll, prev)
            if converged and params.stopping == "gain":
                break
            prev = ll
            step = _m_step(space, T, Y, np.exp(log_resp), reg, d_in, step)
            model.priors, model.mu_in, model.mu_out, model.covariances = step.parameters
            if converged:
                break
        return model

    def tangent_residuals(self, T, Y) -> np.ndarray:
        """(K, N, d_in + m): [t - mu_I,k, coordinates of Log_{M_k}(y)] for every component."""
        return np.stack([
            np.hstack([T - self.mu_in[k], self.space.log_coords(self.mu_out[k], Y)])
            for k in range(self.n_components)])

    def component_log_densities(self, T, Y, residuals=None) -> np.ndarray:
        """(N, K) log densities; `residuals`, if given, must be `tangent_residuals(T, Y)` (EM's
        M-step has them for the new parameters)."""
        U = self.tangent_residuals(T, Y) if residuals is None else residuals
        L, L_inv = lower_factor_inverse(self.covariances)
        Z = U @ np.swapaxes(L_inv, -1, -2)
        d = U.shape[-1]
        log_det = np.log(np.diagonal(L, axis1=1, axis2=2)).sum(1)
        return (-0.5 * ((Z * Z).sum(-1) + d * LOG_2PI) - log_det[:, None]).T

    def _e_step(self, T, Y, residuals=None):
        weighted = self.component_log_densities(T, Y, residuals) + np.log(np.maximum(self.priors, 1e-300))
        norm = logsumexp_rows(weighted)
        return weighted - norm, float(norm.mean())

    # ----- conversion to ambient tangent coordinates -------------------------------------------
    def ambient_covariances(self) -> np.ndarray:
        """Covariances (K, d_in + m, d_in + m) with the output block in ambient coordinates:
        mandel(Log_{M_k}(Y)) = mandel(M_k^1/2 logm(M_k^-1/2 Y M_k^-1/2) M_k^1/2), the tangent vectors
        of pbdlib-style SPD models (and pyriemann's log_map_riemann(Y, M_k, C12=True)), instead of
        the normal coordinates mandel(logm(M_k^-1/2 Y M_k^-1/2)) stored here (in which the metric is
        Euclidean). Both use this project's Mandel order (`spd.mandel`)."""
        return _map_output_block(self.covariances, self.mu_out, self.n_inputs, self.space, inverse=False)

    @classmethod
    def from_ambient(cls, priors, mu_in, mu_out, ambient_covariances, space=None) -> ManifoldGMM:
        """A model from covariances whose output block is in ambient coordinates at each mean (the
        inverse of `ambient_covariances`)."""
        mu_out = np.asarray(mu_out, float)
        if space is None:
            n = mu_out.shape[-1]
            space = SPDSpace(n) if mu_out.ndim == 3 else EuclideanSpace(n)
        covs = np.asarray(ambient_covariances, float)
        priors = np.asarray(priors, float)
        n_inputs = covs.shape[-1] - (spd.mandel_dim(space.n) if isinstance(space, SPDSpace) else space.dim)
        return cls(space, priors, np.asarray(mu_in, float).reshape(priors.size, n_inputs), mu_out,
                   _map_output_block(covs, mu_out, n_inputs, space, inverse=True))

    # ----- serialisation -------------------------------------------------------------------------
    def to_arrays(self):
        hyper = None if self.em_params is None else asdict(self.em_params)
        return {"space": self.space.name, "output_dim": self.space.dim, "n_components": self.n_components,
                "n_inputs": self.n_inputs, "em": hyper}, {
            "priors": self.priors, "mu_in": self.mu_in, "mu_out": self.mu_out,
            "covariances": self.covariances}

    @classmethod
    def from_arrays(cls, header, arrays):
        return cls(make_space(header["space"], header["output_dim"]), arrays["priors"], arrays["mu_in"],
                   arrays["mu_out"], arrays["covariances"])


def _map_output_block(covs, mu_out, d_in, space, inverse: bool) -> np.ndarray:
    """C -> J C J^T with J = diag(I, normal-to-ambient map at each mean) (or its inverse)."""
    covs = np.asarray(covs, float)
    if not isinstance(space, SPDSpace):
        return covs.copy()
    m = covs.shape[-1] - d_in
    if covs.ndim != 3 or covs.shape[1] != covs.shape[2] or m != spd.mandel_dim(space.n):
        raise ValueError(f"covariances must be (K, {d_in} + {spd.mandel_dim(space.n)}, same); "
                         f"got {covs.shape}")
    J = np.zeros(covs.shape)
    J[:, :d_in, :d_in] = np.eye(d_in)
    J[:, d_in:, d_in:] = (spd.ambient_to_normal_map if inverse else spd.normal_to_ambient_map)(mu_out)
    out = J @ covs @ np.swapaxes(J, 1, 2)
    return 0.5 * (out + np.swapaxes(out, 1, 2))


@dataclass(frozen=True)
class MStep:
    """One M-step's parameters (priors, mu_in, mu_out, covariances), and what it computed on the way
    that the next E-step and M-step need again: `logs` (K, N, ...), Log_{M_k}(y) in the space's
    `log_normal` form, and `residuals` (K, N, d_in + m), the `tangent_residuals` at the new
    parameters (EM reuses them instead of recomputing the same logarithms)."""

    parameters: tuple
    logs: np.ndarray
    residuals: np.ndarray


def _m_step(space, T, Y, resp, reg, d_in, previous: MStep | None = None) -> MStep:
    """Parameters from the responsibilities; each output mean starts from the previous one."""
    Nk = resp.sum(0) + 10 * np.finfo(float).eps
    K = resp.shape[1]
    mu_in = (resp.T @ T) / Nk[:, None]
    if previous is None:
        mu_out = np.stack([space.mean(Y, resp[:, k] + 1e-300) for k in range(K)])
    else:
        means = previous.parameters[2]
        mu_out = np.stack([space.mean(Y, resp[:, k] + 1e-300, means[k], previous.logs[k])
                           for k in range(K)])
    d = d_in + space.coord_dim
    covs = np.empty((K, d, d))
    logs = np.stack([space.log_normal(mu_out[k], Y) for k in range(K)])
    residuals = np.empty((K, T.shape[0], d))
    for k in range(K):
        U = np.hstack([T - mu_in[k], space.coords(logs[k])])
        residuals[k] = U
        S = (resp[:, k, None] * U).T @ U / Nk[k]
        covs[k] = 0.5 * (S + S.T) + np.diag(reg)
    return MStep((Nk / Nk.sum(), mu_in, mu_out, covs), logs, residuals)


ESTIMATE_MAX_CONDITION = 1e12
"""`ManifoldGMR.predict` iterates only from estimates X whose condition number is below this (and
finite): beyond it X^-1/2 M_k X^-1/2 loses more than about 1e-4 of its accuracy (or X is not SPD in
floating point at all), and the point gets the Frechet-mean fallback."""

FALLBACK_MAX_CONDITION = 1e6
"""Largest condition number of a component prediction in `ManifoldGMR`'s Frechet-mean fallback.

The Karcher iteration whitens each matrix by the current mean (X^-1/2 Y X^-1/2), whose rounding
error relative to its smallest eigenvalue grows like eps cond(X) cond(Y): with both bounded by 1e6
it stays near 1e-4. Stiffnesses far beyond this ratio are not physical."""


class ManifoldGMR:
    """E[output | input] for a ManifoldGMM, with the output covariance in normal coordinates."""

    def __init__(self, model: ManifoldGMM, *, tol: float = 1e-9, max_iter: int = 30,
                 tol_one: float = 1e-3):
        """tol: `predict` stops when the largest normal coordinate of the update is below it;
        tol_one: `predict_one`'s default stop (largest |eigenvalue| of the update; both measures
        are within a factor n of each other and of the update's affine-invariant length). They
        differ on purpose: the per-tick path stops after about 3
        iterations at 1e-3, within about 5e-5 of the fixed point (a stiffness changes by 0.005 %),
        while the batch path iterates to 1e-9; pass tol_one=tol (or predict_one(t, tol=...)) when
        the two must agree to rounding."""
        for name, value in (("tol", tol), ("tol_one", tol_one)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and positive; got {value}")
        self.model = model
        self.space = model.space
        self.tol, self.max_iter, self.tol_one = tol, max_iter, tol_one
        d_in = model.n_inputs
        S = model.covariances
        S_II, S_OI = S[:, :d_in, :d_in], S[:, d_in:, :d_in]
        L, self.L_inv = lower_factor_inverse(S_II)
        gain_T = spd_solve(S_II, np.swapaxes(S_OI, 1, 2))
        self.gain = np.swapaxes(gain_T, 1, 2)  # (K, m, d_in)
        C = S[:, d_in:, d_in:] - S_OI @ gain_T
        self.cond_cov = 0.5 * (C + np.swapaxes(C, 1, 2))
        self.log_norm = (np.log(np.maximum(model.priors, 1e-300))
                         - np.log(np.diagonal(L, axis1=1, axis2=2)).sum(1) - 0.5 * d_in * LOG_2PI)
        self.training_data_hash = model.training_data_hash
        # single-query SPD fast path (scalar input)
        self._shift_mats = None
        if isinstance(self.space, SPDSpace):
            self._M = model.mu_out
            self._M_sqrt = spd.sqrt_pair(model.mu_out)[0]
            self._shift_mats = spd.unmandel(self.gain[:, :, 0]) if d_in == 1 else None
            self._log_M = spd.logm(model.mu_out)
            self._half_prec = -0.5 * self.L_inv[:, 0, 0] ** 2
            self._log_shift = self.log_norm - self.log_norm.max()
            if d_in == 1:
                self._W_unit = self._M_sqrt @ self._shift_mats @ self._M_sqrt
                self._diag = np.arange(model.mu_out.shape[-1])

    def weights(self, T) -> np.ndarray:
        T = as_samples(T, "inputs", n_features=self.model.n_inputs)
        D = T[:, None, :] - self.model.mu_in[None]
        Z = np.einsum("kij,nkj->nki", self.L_inv, D)
        log_w = self.log_norm - 0.5 * (Z * Z).sum(-1)
        return np.exp(log_w - logsumexp_rows(log_w))

    def predict(self, T, return_covariance: bool = False):
        """Outputs for inputs T (N, d_in): (N, n, n) SPD (or (N, m)); optionally covariances (N, m, m)
        in normal coordinates at each output.

        Far outside the training inputs the linear tangent-space extrapolation can be so large that
        the fixed-point iteration diverges; such points (update growing or non-finite) get the
        weighted Frechet mean of the component predictions Exp_{M_k}(shift_k) instead, which is the
        same estimate to first order and always SPD (`self.fallback_count_` counts them).
        """
        T = as_samples(T, "inputs", n_features=self.model.n_inputs)
        h = self.weights(T)  # (N, K)
        D = T[:, None, :] - self.model.mu_in[None]
        shift = np.einsum("kmi,nki->nkm", self.gain, D)  # in coordinates at M_k
        with np.errstate(over="ignore", invalid="ignore"):  # non-finite starts fall back (below)
            X = self._initial(h, shift)
        active = np.ones(len(T), dtype=bool)
        failed = np.zeros(len(T), dtype=bool)
        last = np.full(len(T), np.inf)
        for _ in range(self.max_iter):
            idx = np.flatnonzero(active)
            if isinstance(self.space, SPDSpace):  # an estimate too ill-conditioned to whiten: fall back
                ill = idx[~well_conditioned(X[idx], ESTIMATE_MAX_CONDITION)]
                failed[ill], active[ill] = True, False
                idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            with np.errstate(all="ignore"):
                log_M, R = self.space.log_and_transport(X[idx], self.model.mu_out)
                step = np.einsum("nk,nkm->nm", h[idx], log_M + self.space.transport_vectors(R, shift[idx]))
                size = np.abs(step).max(1)
                bad = ~np.isfinite(size) | ((size > last[idx]) & (size > 1e-3))
                good = idx[~bad]
                X[good] = self.space.exp_coords(X[good], step[~bad])
            failed[idx[bad]] = True
            last[idx] = size
            active[idx[bad | (size < self.tol)]] = False
        failed |= active & (last > 1e-6)
        self.fallback_count_ = int(failed.sum())
        for i in np.flatnonzero(failed):
            X[i] = self._frechet_fallback(h[i], shift[i], T[i])
        if not return_covariance:
            return X
        log_M, R = self.space.log_and_transport(X, self.model.mu_out)
        Phi = log_M + self.space.transport_vectors(R, shift)
        C = self.space.transport_covariances(R, self.cond_cov[None])
        mean_phi = np.einsum("nk,nkm->nm", h, Phi)
        cov = (np.einsum("nk,nkab->nab", h, C) + np.einsum("nk,nka,nkb->nab", h, Phi, Phi)
               - mean_phi[:, :, None] * mean_phi[:, None, :])
        return X, 0.5 * (cov + np.swapaxes(cov, 1, 2))

    def _frechet_fallback(self, h, shift, t):
        """Weighted Frechet mean of the component predictions Exp_{M_k}(shift_k), for one query.

        Far outside the training inputs the predictions are extremely ill-conditioned (their
        eigenvalues grow and shrink exponentially with the input); below about 1e-16 of the largest
        eigenvalue the computed small ones are rounding noise. Each prediction's condition number is
        therefore bounded by FALLBACK_MAX_CONDITION before averaging (no change where it is already
        smaller, so the fallback stays continuous with the in-range output), which keeps every
        matrix in the mean well inside the range where its square roots and logarithms are accurate.
        Components of weight below 1e-12 are left out (as in `predict_one`): their terms are below
        the rounding of the others.
        """
        keep = h >= 1e-12 * h.max()
        with np.errstate(over="ignore", invalid="ignore"):
            Y = self.space.exp_coords(self.model.mu_out[keep], shift[keep])
        if not np.isfinite(Y).all():
            lo, hi = self.model.mu_in.min(0), self.model.mu_in.max(0)
            raise ValueError(f"input {t} is so far outside the training inputs (component means from {lo} "
                             f"to {hi}) that the extrapolated output overflows; query closer to them")
        if not isinstance(self.space, SPDSpace):
            return self.space.mean(Y, h[keep])
        Y = spd.bound_condition(Y, FALLBACK_MAX_CONDITION)
        return spd.karcher_mean(Y, h[keep], tol=1e-9, max_iter=200)

    def _initial(self, h, shift):
        """Log-Euclidean combination of the component predictions (exact when they commute)."""
        if isinstance(self.space, EuclideanSpace):
            return h @ self.model.mu_out
        return spd.expm(np.einsum("nk,nkij->nij", h, spd.logm(self.model.mu_out)[None] + spd.unmandel(shift)))

    def predict_one(self, t: float, tol: float | None = None) -> np.ndarray:
        """SPD output for one scalar input: the per-tick fast path.

        Same iteration as `predict`, written for one query: the estimate is kept as a square-root
        factor X = G G^T (normal coordinates taken with G instead of X^1/2 differ by a rotation, which
        the update undoes), so each iteration costs one batched eigendecomposition of the K matrices
        G^-1 M_k G^-T and one of the update. It stops after applying an update whose largest
        eigenvalue is below `tol`; the iteration contracts by a factor of about 0.05 per step, so the
        result is then within about 0.05 * tol (affine-invariant distance) of the fixed point.
        The start is the log-Euclidean combination of the component predictions.
        tol defaults to the regressor's `tol_one` (1e-3; see the constructor for why it differs from
        `predict`'s).
        """
        tol = self.tol_one if tol is None else tol
        if self._shift_mats is None:
            return self.predict(np.atleast_2d(t))[0]
        if _predict_one_compiled is not None:
            X, ok = _predict_one_compiled(float(t), self.model.mu_in[:, 0], self._half_prec, self._log_shift,
                                          self._log_M, self._shift_mats, self._M, self._W_unit, tol,
                                          self.max_iter)
            return X if ok else self.predict(np.array([[t]]))[0]
        d = t - self.model.mu_in[:, 0]
        w = np.exp(d * d * self._half_prec + self._log_shift)
        s = w.sum()
        if not s > 1e-200:
            return self.predict(np.array([[t]]))[0]
        h = w / s
        K, n = self._M.shape[0], self._M.shape[1]
        log_pred = (self._log_M + self._shift_mats * d[:, None, None]).reshape(K, n * n)
        ws, P = _eigh((h @ log_pred).reshape(n, n))
        G = P * np.exp(0.5 * ws)
        G_inv = (P * np.exp(-0.5 * ws)).T
        # ambient shift at M_k: M_k^1/2 (d_k B_k) M_k^1/2, stacked under M_k to whiten both at once
        stack = np.concatenate([self._M, self._W_unit * d[:, None, None]])
        diag = self._diag
        last = np.inf
        for _ in range(self.max_iter):
            CY = G_inv @ stack @ G_inv.T
            wc, Q = _eigh(CY[:K])
            Qt = Q.transpose(0, 2, 1)
            r = wc**-0.5
            inner = (Qt @ CY[K:] @ Q) * (r[:, :, None] * r[:, None, :])
            inner[:, diag, diag] += np.log(wc)
            S = (h @ (Q @ inner @ Qt).reshape(K, n * n)).reshape(n, n)
            ws, P = _eigh(S)
            size = max(ws[-1], -ws[0])
            if not size <= last or size > 1e3:  # growing or non-finite update: see `predict`
                if not size <= 1e-3:
                    return self.predict(np.array([[t]]))[0]
            last = size
            e = np.exp(0.5 * ws)
            G = G @ (P * e)
            G_inv = (P / e).T @ G_inv
            if size < tol:
                break
        X = G @ G.T
        return 0.5 * (X + X.T)


def well_conditioned(X, max_condition: float) -> np.ndarray:
    """For symmetric matrices X (N, n, n): finite, with eigenvalues in (w_max / max_condition, w_max]."""
    X = np.asarray(X, float)
    ok = np.isfinite(X).all(axis=(-2, -1))
    w = eigvalsh(np.where(ok[:, None, None], X, np.eye(X.shape[-1])))
    return ok & (w[:, 0] > w[:, -1] / max_condition)


def _eigh(A):
    """Symmetric eigendecomposition without numpy.linalg's per-call error-state set-up.

    The single-query path calls it a few times per tick; for tiny matrices the set-up of
    `numpy.linalg.eigh` costs as much as the decomposition. Falls back to the public function.
    """
    try:
        return _EIGH_LO(A)
    except Exception:  # noqa: BLE001 - any failure: use the checked public routine
        return np.linalg.eigh(A)


try:
    from numpy.linalg import _umath_linalg

    _EIGH_LO = _umath_linalg.eigh_lo
except (ImportError, AttributeError):  # pragma: no cover - other numpy builds
    _EIGH_LO = np.linalg.eigh


def _mm(A, B):
    """A @ B for small matrices as loops (a BLAS call costs more than the product at 3x3)."""
    n, m, p = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            a = A[i, k]
            for j in range(p):
                out[i, j] += a * B[k, j]
    return out


def _congruence(G, A):
    """G A G^T for small matrices, symmetrised."""
    X = _mm(_mm(G, A), G.T)
    return 0.5 * (X + X.T)


def _predict_one_loops(t, mu_in, half_prec, log_shift, log_M, shift_mats, M, W_unit, tol, max_iter):
    """`ManifoldGMR.predict_one`'s iteration as plain loops over the components (compiled by numba).

    Returns (X, ok); ok is False where the numpy path would fall back to `predict` (weights that
    underflow, or a growing update). Components whose weight is below 1e-12 are skipped: far from
    the query in time, they change the weighted tangent vector by less than 1e-12 of a term.
    """
    K, n = M.shape[0], M.shape[1]
    d = t - mu_in
    w = np.exp(d * d * half_prec + log_shift)
    s = w.sum()
    if not s > 1e-200:
        return np.eye(n), False
    h = w / s
    L = np.zeros((n, n))
    for k in range(K):
        L += h[k] * (log_M[k] + shift_mats[k] * d[k])
    ws, P = np.linalg.eigh(L)
    G = P * np.exp(0.5 * ws)
    G_inv = (P * np.exp(-0.5 * ws)).T.copy()
    last = np.inf
    for _ in range(max_iter):
        S = np.zeros((n, n))
        for k in range(K):
            if h[k] < 1e-12:
                continue
            wc, Q = np.linalg.eigh(_congruence(G_inv, M[k]))
            r = wc**-0.5
            inner = _congruence(Q.T, _congruence(G_inv, W_unit[k] * d[k]))
            for i in range(n):
                for j in range(n):
                    inner[i, j] *= r[i] * r[j]
                inner[i, i] += np.log(wc[i])
            S += h[k] * _congruence(Q, inner)
        ws, P = np.linalg.eigh(S)
        size = max(ws[-1], -ws[0])
        if not size <= last or size > 1e3:  # growing or non-finite update
            if not size <= 1e-3:
                return np.eye(n), False
        last = size
        e = np.exp(0.5 * ws)
        G = _mm(G, P * e)
        G_inv = _mm((P / e).T, G_inv)
        if size < tol:
            break
    X = _mm(G, G.T)
    return 0.5 * (X + X.T), True


try:
    from numba import njit

    _mm = njit(cache=True)(_mm)
    _congruence = njit(cache=True)(_congruence)
    _predict_one_compiled = njit(cache=True)(_predict_one_loops)
except ImportError:  # pragma: no cover - only where numba has no wheel: the numpy path runs
    _predict_one_compiled = None
