"""Gaussian mixture model fitted by expectation-maximisation.

Robust numerics: responsibilities in the log domain (log-sum-exp), Cholesky factors and triangular
solves instead of inverses, covariances regularised relative to each feature's variance (so the fit
is invariant to feature scaling), convergence on the mean log-likelihood, seeded initialisation.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from skills.learning._checks import as_samples, check_positive_int
from skills.learning.gaussian import LOG_2PI, lower_factor_inverse
from skills.learning.io import data_hash
from skills.learning.log_domain import logsumexp_rows

INIT_METHODS = ("kmeans++", "time", "random")
REG_MODES = ("relative", "absolute")
STOPPING_RULES = ("gain", "change")


@dataclass(frozen=True)
class EMParams:
    """Hyper-parameters of the EM fit.

    init: "kmeans++" (seeded k-means++ then Lloyd iterations, on standardised data), "time" (equal
    slices of the first column, e.g. time) or "random" (random responsibilities); `GMM.fit` can
    instead start from given parameters or responsibilities (its `init` argument).
    tol: the convergence threshold on the mean log-likelihood per sample (finite, >= 0), tested after
    each E-step as `stopping` says:
      "gain" (the default): stop when the likelihood improves by less than tol, before that
        iteration's M-step, so the model is the one whose likelihood was measured last (tol = 0 runs
        until the likelihood stops increasing or max_iter);
      "change": stop when |change| < tol, after that iteration's M-step (scikit-learn's
        GaussianMixture: the same parameters, n_iter_ and log_likelihood_ as its weights_, means_,
        covariances_, n_iter_ and lower_bound_); tol = 0 runs exactly max_iter iterations.
    reg_covar: added to each covariance diagonal (finite, >= 0). With reg_mode="relative" (the
    default) it is relative to that feature's variance in the data, so the fit is invariant to
    feature scaling (see `covariance_regularisation`); scikit-learn's GaussianMixture(reg_covar=...)
    and gmr add an absolute value in the data's units instead: reg_mode="absolute" does that
    (reg_covar * I, nothing else), and matches scikit-learn's EM step for step.
    """

    n_components: int
    init: str = "kmeans++"
    max_iter: int = 200
    tol: float = 1e-6
    reg_covar: float = 1e-6
    seed: int = 0
    reg_mode: str = "relative"
    stopping: str = "gain"

    def __post_init__(self):
        check_positive_int(self.n_components, "n_components")
        check_positive_int(self.max_iter, "max_iter")
        if self.init not in INIT_METHODS:
            raise ValueError(f"init must be one of {INIT_METHODS}; got {self.init!r}")
        if not (np.isfinite(self.reg_covar) and self.reg_covar >= 0.0):
            raise ValueError(f"reg_covar must be finite and >= 0; got {self.reg_covar}")
        if not (np.isfinite(self.tol) and self.tol >= 0.0):
            raise ValueError(f"tol must be finite and >= 0 (a log-likelihood improvement per sample); "
                             f"got {self.tol}")
        if self.reg_mode not in REG_MODES:
            raise ValueError(f"reg_mode must be one of {REG_MODES}; got {self.reg_mode!r}")
        if self.stopping not in STOPPING_RULES:
            raise ValueError(f"stopping must be one of {STOPPING_RULES}; got {self.stopping!r}")

    def stops(self, log_likelihood: float, previous: float) -> bool:
        """Whether EM has converged, given the mean log-likelihoods of this and the previous E-step."""
        change = log_likelihood - previous
        return abs(change) < self.tol if self.stopping == "change" else change < self.tol


def component_log_densities(X: np.ndarray, means: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """(n_samples, n_components) array of log N(x_n | mu_k, S_k), via Cholesky factors."""
    n, d = X.shape
    out = np.empty((n, means.shape[0]))
    L, L_inv = lower_factor_inverse(covariances)  # all components in one call (the same LAPACK calls)
    half_log_det = np.log(np.diagonal(L, axis1=1, axis2=2)).sum(1)
    for k, mu in enumerate(means):
        Z = (X - mu) @ L_inv[k].T  # whitened residuals: one matrix product per component
        out[:, k] = -0.5 * (np.einsum("ij,ij->i", Z, Z) + d * LOG_2PI) - half_log_det[k]
    return out


def kmeans_plus_plus(X: np.ndarray, n_components: int, rng: np.random.Generator, n_lloyd: int = 20):
    """Seeded k-means++ centres refined by Lloyd iterations; returns hard labels (n_samples,)."""
    n = X.shape[0]
    centres = [X[rng.integers(n)]]
    d2 = ((X - centres[0]) ** 2).sum(1)
    for _ in range(1, n_components):
        total = d2.sum()
        idx = rng.integers(n) if total <= 0 else rng.choice(n, p=d2 / total)
        centres.append(X[idx])
        d2 = np.minimum(d2, ((X - X[idx]) ** 2).sum(1))
    C = np.array(centres)
    sq = (X**2).sum(1)[:, None]
    labels = np.zeros(n, dtype=int)
    for it in range(n_lloyd):
        dist = sq - 2.0 * X @ C.T + (C**2).sum(1)[None, :]
        new_labels = dist.argmin(1)
        if it > 0 and np.array_equal(new_labels, labels):
            break
        labels = new_labels
        for k in range(n_components):
            members = labels == k
            if members.any():
                C[k] = X[members].mean(0)
    return labels


class GMM:
    """Gaussian mixture: priors (K,), means (K, d), covariances (K, d, d)."""

    model_type = "gmm"

    def __init__(self, priors, means, covariances):
        self.priors = np.asarray(priors, float)
        self.means = np.atleast_2d(np.asarray(means, float))
        self.covariances = np.asarray(covariances, float).reshape(self.means.shape + self.means.shape[-1:])
        self.n_iter_ = 0
        self.converged_ = False
        self.log_likelihood_ = np.nan
        self.em_params: EMParams | None = None
        self.training_data_hash: str | None = None

    @property
    def n_components(self) -> int:
        return self.means.shape[0]

    @property
    def n_features(self) -> int:
        return self.means.shape[1]

    # ----- fitting -------------------------------------------------------------------------------
    @classmethod
    def fit(cls, X, params: EMParams | int, *, covariance_blocks=None, unit_groups=(), init=None,
            **kwargs) -> GMM:
        """Fit a GMM to samples X (n_samples, n_features) by EM; `params` may be an int n_components
        (then keyword arguments go to EMParams, e.g. init="time").

        init: where EM starts, instead of `params.init`: a GMM, or a mapping with "means" (K, d) and
        optionally "priors" (or "weights", K) and "covariances" (K, d, d) (EM starts with an E-step
        from these, like scikit-learn's weights_init / means_init / precisions_init; missing
        priors are uniform, missing covariances are the data's regularised covariance), or an
        (n_samples, K) array of responsibilities (EM starts with an M-step). A string is the
        initialisation method (as EMParams.init).

        covariance_blocks: optional sizes of consecutive feature blocks; covariances are then kept
        block-diagonal (the task-parameterised GMM uses one block per frame, so the blocks share
        one set of responsibilities).
        unit_groups: lists of feature indices that share a unit (see `covariance_regularisation`).
        """
        if isinstance(init, str):
            kwargs["init"], init = init, None
        if not isinstance(params, EMParams):
            params = EMParams(n_components=params, **kwargs)
        elif kwargs:
            raise TypeError(f"give either EMParams or keyword arguments, not both: {sorted(kwargs)}")
        K = params.n_components
        X = as_samples(X, "X", min_samples=max(2 * K, K + 1))
        reg = regularisation(X, params, unit_groups)
        given = None
        if init is None:
            resp = initial_responsibilities(X, params)
        else:
            resp, given = _initial_state(X, init, K, reg)
        mask = None
        if covariance_blocks is not None:
            if sum(covariance_blocks) != X.shape[1]:
                raise ValueError(
                    f"covariance_blocks {covariance_blocks} do not add up to {X.shape[1]} features")
            mask = np.zeros((X.shape[1], X.shape[1]), dtype=bool)
            start = 0
            for size in covariance_blocks:
                mask[start:start + size, start:start + size] = True
                start += size
        model = cls(*(_m_step(X, resp, reg, mask) if given is None else given))
        model.em_params = params
        model.training_data_hash = data_hash(X)
        prev = -np.inf
        for it in range(1, params.max_iter + 1):
            log_resp, ll = model._e_step(X)
            model.n_iter_ = it
            model.log_likelihood_ = ll
            model.converged_ = params.stops(ll, prev)
            if model.converged_ and params.stopping == "gain":
                break
            prev = ll
            model.priors, model.means, model.covariances = _m_step(X, np.exp(log_resp), reg, mask)
            if model.converged_:
                break
        return model

    def _e_step(self, X):
        weighted = component_log_densities(X, self.means, self.covariances) + np.log(
            np.maximum(self.priors, 1e-300))
        norm = logsumexp_rows(weighted)
        return weighted - norm, float(norm.mean())

    # ----- evaluation ----------------------------------------------------------------------------
    def score_samples(self, X) -> np.ndarray:
        """log p(x) for each row of X."""
        X = as_samples(X, "X", n_features=self.n_features)
        log_p = component_log_densities(X, self.means, self.covariances) + np.log(self.priors)
        return logsumexp_rows(log_p)[:, 0]

    def responsibilities(self, X) -> np.ndarray:
        """Posterior p(k | x) for each row of X, shape (n_samples, K)."""
        X = as_samples(X, "X", n_features=self.n_features)
        return np.exp(self._e_step(X)[0])

    def sample(self, n_samples: int, seed: int = 0) -> np.ndarray:
        """Draw samples (deterministic for a given seed)."""
        rng = np.random.default_rng(seed)
        counts = rng.multinomial(n_samples, self.priors / self.priors.sum())
        parts = [
            rng.multivariate_normal(mu, S, size=c, method="cholesky")
            for mu, S, c in zip(self.means, self.covariances, counts, strict=True)
        ]
        return np.concatenate(parts)[rng.permutation(n_samples)]

    # ----- serialisation (see skills.learning.io) -----------------------------------------------
    def to_arrays(self) -> tuple[dict, dict]:
        hyper = None if self.em_params is None else asdict(self.em_params)
        return {"n_components": self.n_components, "n_features": self.n_features, "em": hyper}, {
            "priors": self.priors, "means": self.means, "covariances": self.covariances}

    @classmethod
    def from_arrays(cls, header: dict, arrays: dict) -> GMM:
        return cls(arrays["priors"], arrays["means"], arrays["covariances"])


def regularisation(X: np.ndarray, params: EMParams, unit_groups=()) -> np.ndarray:
    """The diagonal term (n_features,) EM adds to every covariance, as `params.reg_mode` says."""
    if params.reg_mode == "absolute":
        return np.full(X.shape[1], float(params.reg_covar))
    return covariance_regularisation(X, params.reg_covar, unit_groups)


def _initial_state(X: np.ndarray, init, K: int, reg: np.ndarray):
    """(responsibilities, None) or (None, (priors, means, covariances)) from `GMM.fit`'s init."""
    n, d = X.shape
    if isinstance(init, GMM):
        init = {"priors": init.priors, "means": init.means, "covariances": init.covariances}
    if isinstance(init, dict):
        unknown = set(init) - {"priors", "weights", "means", "covariances"}
        if unknown or "means" not in init or ("priors" in init and "weights" in init):
            raise ValueError(f"init must give 'means' and optionally 'priors' (or 'weights') and "
                             f"'covariances'; got keys {sorted(init)}")
        means = np.asarray(init["means"], float)
        if means.shape != (K, d) or not np.isfinite(means).all():
            raise ValueError(f"init means must be finite with shape ({K}, {d}); got {means.shape}")
        priors = np.asarray(init.get("priors", init.get("weights", np.full(K, 1.0 / K))), float)
        if priors.shape != (K,) or not np.all(priors > 0) or not np.isfinite(priors).all():
            raise ValueError(f"init priors must be {K} positive numbers; got {priors}")
        if "covariances" in init:
            covs = np.asarray(init["covariances"], float)
            if covs.shape != (K, d, d):
                raise ValueError(f"init covariances must have shape ({K}, {d}, {d}); got {covs.shape}")
            try:
                np.linalg.cholesky(covs)
            except np.linalg.LinAlgError:
                raise ValueError("init covariances must be symmetric positive definite") from None
        else:
            Xc = X - X.mean(0)
            covs = np.repeat((Xc.T @ Xc / n + np.diag(reg))[None], K, axis=0)
        return None, (priors / priors.sum(), means.copy(), covs.copy())
    resp = np.asarray(init, float)
    if resp.shape != (n, K) or not np.isfinite(resp).all() or np.any(resp < 0):
        raise ValueError(f"init must be a GMM, a dict of parameters, or non-negative responsibilities of "
                         f"shape ({n}, {K}); got {type(init).__name__} of shape {np.shape(init)}")
    total = resp.sum(1, keepdims=True)
    if np.any(total <= 0):
        raise ValueError("init responsibilities: every sample needs a positive responsibility")
    return resp / total, None


def covariance_regularisation(X: np.ndarray, reg_covar: float, unit_groups=()) -> np.ndarray:
    """Diagonal term (n_features,) added to every covariance: reg_covar times each feature's own
    variance, plus 1e-12 times the largest variance among the features that share its unit.

    A constant feature counts with its squared value (1 if it is 0), which keeps its term far above
    the rounding of its mean. By default every feature has a unit of its own, so scaling any feature
    scales its term alike and the fit is exactly scale-equivariant (a term shared by all features is
    not). `unit_groups` lists features measured in one unit that a model may rotate into each other
    (the position coordinates of a frame, the tangent coordinates of an SPD output): there the
    shared 1e-12 floor keeps a coordinate that is constant up to rounding from making a rotated
    covariance singular. With reg_covar = 0 the floor keeps the Cholesky factors defined.
    """
    var = X.var(0)
    value = X[0]
    constant = np.all(X == value, axis=0) | ~(var > 0)
    var = np.where(constant, np.where(value != 0, value**2, 1.0), var)
    floor = var.copy()
    for group in unit_groups:
        group = list(group)
        floor[group] = var[group].max()
    return reg_covar * var + 1e-12 * floor


def initial_responsibilities(X: np.ndarray, params: EMParams) -> np.ndarray:
    """Hard (or random) initial responsibilities (n_samples, K) for the chosen init method."""
    n, K = X.shape[0], params.n_components
    rng = np.random.default_rng(params.seed)
    if params.init == "random":
        resp = rng.random((n, K))
        return resp / resp.sum(1, keepdims=True)
    if params.init == "time":
        t = X[:, 0]
        edges = np.linspace(t.min(), t.max(), K + 1)
        labels = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, K - 1)
    else:
        std = X.std(0)
        labels = kmeans_plus_plus((X - X.mean(0)) / np.where(std > 0, std, 1.0), K, rng)
    resp = np.zeros((n, K))
    resp[np.arange(n), labels] = 1.0
    return resp


def _m_step(X: np.ndarray, resp: np.ndarray, reg: np.ndarray, mask=None):
    """Maximisation step: weighted priors, means and regularised covariances."""
    Nk = resp.sum(0) + 10 * np.finfo(float).eps
    means = (resp.T @ X) / Nk[:, None]
    K, d = means.shape
    covs = np.empty((K, d, d))
    for k in range(K):
        Xc = X - means[k]
        S = (resp[:, k, None] * Xc).T @ Xc / Nk[k]
        covs[k] = 0.5 * (S + S.T) + np.diag(reg)
    if mask is not None:
        covs *= mask
    return Nk / Nk.sum(), means, covs
