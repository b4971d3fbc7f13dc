"""Single Gaussians: log-density via Cholesky, conditioning, and the product of Gaussians.

Everything uses Cholesky factors and triangular solves, never explicit inverses of covariances.
"""

from __future__ import annotations

import numpy as np

LOG_2PI = float(np.log(2.0 * np.pi))


def lower_factor_inverse(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cholesky factor L of S (batched over leading axes) and its inverse L^-1 (lower triangular).

    Whitening with L^-1 (z = L^-1 (x - mu)) gives Mahalanobis distances without forming S^-1.
    (A numpy solve is used: on some machines scipy's triangular solvers are very slow for tiny
    matrices because of BLAS threading.)
    """
    L = np.linalg.cholesky(S)
    return L, np.linalg.solve(L, np.broadcast_to(np.eye(S.shape[-1]), S.shape))


def spd_solve(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """S^-1 B for SPD S via its Cholesky factor (two triangular systems, batched)."""
    _, L_inv = lower_factor_inverse(S)
    return np.swapaxes(L_inv, -1, -2) @ (L_inv @ B)


def log_density(X: np.ndarray, mean: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """log N(x | mean, covariance) for each row of X."""
    X = np.atleast_2d(X)
    L, L_inv = lower_factor_inverse(covariance)
    Z = (X - mean) @ L_inv.T
    log_det = 2.0 * np.log(np.diag(L)).sum()
    return -0.5 * (np.einsum("ij,ij->i", Z, Z) + log_det + mean.size * LOG_2PI)


def condition(
    mean: np.ndarray, covariance: np.ndarray, in_idx, x_in: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Conditional p(x_out | x_in) of one Gaussian: mean mu_O + S_OI S_II^-1 (x_in - mu_I), covariance
    S_OO - S_OI S_II^-1 S_IO (output indices are the complement of `in_idx`, in order)."""
    in_idx = np.asarray(in_idx, dtype=int)
    out_idx = np.setdiff1d(np.arange(mean.size), in_idx)
    S_II = covariance[np.ix_(in_idx, in_idx)]
    S_OI = covariance[np.ix_(out_idx, in_idx)]
    gain_T = spd_solve(S_II, S_OI.T)  # S_II^-1 S_IO
    cond_mean = mean[out_idx] + (np.asarray(x_in, float) - mean[in_idx]) @ gain_T
    cond_cov = covariance[np.ix_(out_idx, out_idx)] - S_OI @ gain_T
    return cond_mean, 0.5 * (cond_cov + cond_cov.T)


def product_of_gaussians(means, covariances) -> tuple[np.ndarray, np.ndarray]:
    """Product of Gaussians N(mu_j, S_j) over the first axis (up to normalisation):
    S = (sum_j S_j^-1)^-1 and mu = S sum_j S_j^-1 mu_j.

    `means` is (n_factors, ..., d) and `covariances` (n_factors, ..., d, d); the middle axes (e.g. time
    steps) are batched. Precisions come from Cholesky factors.
    """
    means = np.asarray(means, float)
    covariances = np.asarray(covariances, float)
    if means.shape[0] != covariances.shape[0] or covariances.shape[:-1] != means.shape:
        raise ValueError(
            f"means {means.shape} and covariances {covariances.shape} do not match: "
            "expected (n_factors, ..., d) and (n_factors, ..., d, d)"
        )
    _, L_inv = lower_factor_inverse(covariances)  # triangular factor of each precision
    precisions = np.swapaxes(L_inv, -1, -2) @ L_inv
    precision = precisions.sum(axis=0)
    info = (precisions @ means[..., None]).sum(axis=0)
    _, L_sum_inv = lower_factor_inverse(0.5 * (precision + np.swapaxes(precision, -1, -2)))
    cov = np.swapaxes(L_sum_inv, -1, -2) @ L_sum_inv
    return (cov @ info)[..., 0], 0.5 * (cov + np.swapaxes(cov, -1, -2))
