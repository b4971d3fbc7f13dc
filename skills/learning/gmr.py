"""Gaussian mixture regression: p(x_out | x_in) of a GMM for any split of its dimensions.

The per-component conditioning (Cholesky factor of S_II, gain S_OI S_II^-1, conditional covariance,
log normaliser) is computed once when the regressor is built, so a prediction is a few small array
operations: `predict` is vectorised over many query points and `predict_one` is the single-query fast
path a skill pays on every tick.
"""

from __future__ import annotations

import numpy as np

from skills.learning._checks import as_samples
from skills.learning.gaussian import LOG_2PI, lower_factor_inverse
from skills.learning.gmm import GMM


def _split(n_features: int, in_idx, out_idx) -> tuple[np.ndarray, np.ndarray]:
    in_idx = np.atleast_1d(np.asarray(in_idx, dtype=int))
    if out_idx is None:
        out_idx = np.setdiff1d(np.arange(n_features), in_idx)
    out_idx = np.atleast_1d(np.asarray(out_idx, dtype=int))
    every = np.concatenate([in_idx, out_idx])
    if in_idx.size == 0 or out_idx.size == 0 or every.min() < 0 or every.max() >= n_features:
        raise ValueError(
            f"input indices {in_idx.tolist()} and output indices {out_idx.tolist()} must be non-empty "
            f"and lie in [0, {n_features})"
        )
    if np.unique(every).size != every.size:
        raise ValueError(f"input indices {in_idx.tolist()} and output indices {out_idx.tolist()} overlap")
    return in_idx, out_idx


class GMR:
    """Regression x_out = E[x_out | x_in] (and its covariance) from a fitted GMM."""

    def __init__(self, gmm: GMM, in_idx, out_idx=None):
        self.gmm = gmm
        self.training_data_hash = gmm.training_data_hash
        self.in_idx, self.out_idx = _split(gmm.n_features, in_idx, out_idx)
        I, O = self.in_idx, self.out_idx
        K, dI = gmm.n_components, I.size
        self.mu_in = gmm.means[:, I].copy()
        self.mu_out = gmm.means[:, O].copy()
        self.L_inv = np.empty((K, dI, dI))
        self.gain = np.empty((K, O.size, dI))
        self.cond_cov = np.empty((K, O.size, O.size))
        self.log_norm = np.empty(K)
        with np.errstate(divide="ignore"):
            log_priors = np.log(gmm.priors)
        for k, S in enumerate(gmm.covariances):
            S_II, S_OI = S[np.ix_(I, I)], S[np.ix_(O, I)]
            L, L_inv = lower_factor_inverse(S_II)
            self.L_inv[k] = L_inv
            gain_T = L_inv.T @ (L_inv @ S_OI.T)  # S_II^-1 S_IO from the same factor
            self.gain[k] = gain_T.T
            C = S[np.ix_(O, O)] - S_OI @ gain_T
            self.cond_cov[k] = 0.5 * (C + C.T)
            self.log_norm[k] = log_priors[k] - np.log(np.diag(L)).sum() - 0.5 * dI * LOG_2PI
        # Single-query fast path: log weights are shifted by max(log_norm) so exp() cannot overflow;
        # a trailing column of ones (means) / zeros (gains) yields the normaliser in the same product.
        self._shift = self.log_norm - self.log_norm.max()
        self._mu_aug = np.hstack([self.mu_out, np.ones((K, 1))])
        self._gain_cat = np.ascontiguousarray(self.gain.transpose(1, 0, 2).reshape(O.size, K * dI))
        self._scalar_in = dI == 1
        self._in_shape = (dI,)
        self._half_prec = -0.5 * self.L_inv[:, 0, 0] ** 2
        self._mu_in0 = self.mu_in[:, 0].copy()
        self._gain_aug = np.hstack([self.gain[:, :, 0], np.zeros((K, 1))])

    @property
    def n_inputs(self) -> int:
        return self.in_idx.size

    @property
    def n_outputs(self) -> int:
        return self.out_idx.size

    def _queries(self, X_in) -> np.ndarray:
        """Queries as (n_points, n_inputs): a 1-D array is n_points scalar queries of a one-input
        model, or one query of a multi-input model when its length is n_inputs."""
        X_in = np.asarray(X_in, dtype=float)
        if X_in.ndim == 1 and self.n_inputs > 1:
            if X_in.size != self.n_inputs:
                raise ValueError(
                    f"X_in has shape {X_in.shape}, but this model has {self.n_inputs} inputs: give one "
                    f"query as an array of {self.n_inputs} values or many as (n_points, {self.n_inputs})")
            X_in = X_in[None]
        return as_samples(X_in, "X_in", n_features=self.n_inputs)

    def weights(self, X_in) -> np.ndarray:
        """Responsibilities h_k(x_in) of each component, shape (n_points, K). X_in as in `predict`."""
        X_in = self._queries(X_in)
        D = X_in[:, None, :] - self.mu_in[None]
        return self._weights(D)

    def _weights(self, D):
        Z = np.einsum("kij,nkj->nki", self.L_inv, D)
        log_w = self.log_norm - 0.5 * np.einsum("nki,nki->nk", Z, Z)
        log_w -= log_w.max(1, keepdims=True)
        w = np.exp(log_w)
        return w / w.sum(1, keepdims=True)

    def predict(self, X_in, return_covariance: bool = False):
        """Conditional means (n_points, n_out) and optionally covariances (n_points, n_out, n_out).

        X_in is (n_points, n_in); a 1-D array is n_points scalar queries when the model has one input
        and one query (a batch of one) when its length is the number of inputs."""
        X_in = self._queries(X_in)
        D = X_in[:, None, :] - self.mu_in[None]
        h = self._weights(D)
        cm = self.mu_out[None] + np.einsum("koi,nki->nko", self.gain, D)
        mean = np.einsum("nk,nko->no", h, cm)
        if not return_covariance:
            return mean
        second = np.einsum("nk,kop->nop", h, self.cond_cov) + np.einsum("nk,nko,nkp->nop", h, cm, cm)
        cov = second - mean[:, :, None] * mean[:, None, :]
        return mean, 0.5 * (cov + np.swapaxes(cov, 1, 2))

    def predict_one(self, x_in) -> np.ndarray:
        """Conditional mean for a single query (n_in,) or a scalar: the per-tick fast path.

        The query's size is checked (a wrongly sized array raises); its values are assumed finite
        (use `predict` for fully checked calls).
        """
        if self._scalar_in:
            if type(x_in) is float:
                x = x_in
            else:
                arr = np.asarray(x_in, float)
                if arr.size != 1:
                    raise ValueError(f"this model has one input: give a scalar query (or a 1-element "
                                     f"array); got shape {arr.shape} (use predict for many queries)")
                x = float(arr.reshape(-1)[0])
            d = x - self._mu_in0
            w = np.exp(d * d * self._half_prec + self._shift)
            total = w @ self._mu_aug + (w * d) @ self._gain_aug
            if total[-1] > 1e-200:
                return total[:-1] / total[-1]
            return self.predict(np.array([[x]]))[0]
        D = np.asarray(x_in, float)
        if D.shape != self._in_shape:
            raise ValueError(f"this model has {self.n_inputs} inputs: give one query of shape "
                             f"{self._in_shape}; got shape {D.shape} (use predict for many queries)")
        D = D - self.mu_in
        Z = self.L_inv @ D[:, :, None]
        w = np.exp(self._shift - 0.5 * (Z * Z).sum((1, 2)))
        total = w @ self._mu_aug
        if total[-1] > 1e-200:
            return (total[:-1] + self._gain_cat @ (w[:, None] * D).ravel()) / total[-1]
        return self.predict(np.asarray(x_in, float)[None])[0]

    # ----- serialisation: a GMR is its GMM plus the split ----------------------------------------
    model_type = "gmr"

    def to_arrays(self) -> tuple[dict, dict]:
        header, arrays = self.gmm.to_arrays()
        header.update(in_idx=self.in_idx.tolist(), out_idx=self.out_idx.tolist())
        return header, arrays

    @classmethod
    def from_arrays(cls, header: dict, arrays: dict) -> GMR:
        return cls(GMM.from_arrays(header, arrays), header["in_idx"], header["out_idx"])
