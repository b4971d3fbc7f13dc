"""Output spaces for GMM/GMR on manifolds: Euclidean vectors and SPD matrices.

Each space gives, in normal coordinates (see `skills.learning.spd`): the logarithm of many points seen
from one base point, the parallel transport of coordinates from those points to the base, the
exponential map, and a weighted mean. With `EuclideanSpace` every operation reduces to vector
arithmetic, so manifold GMR equals plain GMR (a test checks it).
"""

from __future__ import annotations

import numpy as np

from skills.learning import spd
from skills.learning.small_eigh import eigh, eigvalsh


class EuclideanSpace:
    """R^m: points and tangent coordinates are vectors (shape (..., m))."""

    name = "euclidean"

    def __init__(self, dim: int):
        self.dim = dim
        self.coord_dim = dim

    def check(self, Y) -> np.ndarray:
        Y = np.asarray(Y, float)
        if Y.ndim != 2 or Y.shape[1] != self.dim:
            raise ValueError(f"outputs must have shape (n_samples, {self.dim}); got {Y.shape}")
        return Y

    def log_coords(self, X, Y):
        """Coordinates of Log_X(Y); X (..., m) broadcasts against Y."""
        return Y - X

    def log_normal(self, X, Y):
        """Log_X(Y) in the form `mean` reuses (here the coordinates themselves)."""
        return Y - X

    def coords(self, logs):
        """Coordinates of `log_normal`'s result."""
        return logs

    def exp_coords(self, X, u):
        return X + u

    def log_and_transport(self, X, M):
        """For base points X (N, m) and points M (K, m): Log_X(M) (N, K, m) and transports (None)."""
        return M[None] - X[:, None], None

    def transport_vectors(self, R, v):
        return v

    def transport_covariances(self, R, S):
        return np.broadcast_to(S, S.shape if R is None else R.shape[:2] + S.shape[-2:])

    def mean(self, Y, weights, init=None, init_logs=None):
        w = weights / weights.sum()
        return w @ Y

    def to_coords_world(self, Y):
        return Y


class SPDSpace:
    """SPD matrices (n x n) with the affine-invariant metric; tangent coordinates are Mandel vectors."""

    name = "spd"

    def __init__(self, n: int):
        self.n = n
        self.dim = n
        self.coord_dim = spd.mandel_dim(n)
        self._basis = spd.unmandel(np.eye(self.coord_dim))

    def check(self, Y) -> np.ndarray:
        Y = np.asarray(Y, float)
        if Y.ndim != 3 or Y.shape[1:] != (self.n, self.n):
            raise ValueError(f"SPD outputs must have shape (n_samples, {self.n}, {self.n}); got {Y.shape}")
        if not np.isfinite(Y).all():
            raise ValueError("SPD outputs contain non-finite values")
        if np.abs(Y - np.swapaxes(Y, 1, 2)).max() > 1e-8 * max(1.0, np.abs(Y).max()):
            raise ValueError("SPD outputs must be symmetric matrices")
        w = eigvalsh(Y)
        if w.min() <= 0:
            bad = int(np.argmin(w.min(1)))
            raise ValueError(
                f"SPD outputs must be positive definite; sample {bad} has eigenvalue {w.min():.3g}")
        return spd.symmetrise(Y)

    def log_coords(self, X, Y):
        return spd.log_coords(X, Y)

    def log_normal(self, X, Y):
        """Log_X(Y) as the symmetric matrices log(X^-1/2 Y X^-1/2) (see `spd.log_normal`)."""
        return spd.log_normal(X, Y)

    def coords(self, logs):
        """Normal coordinates (Mandel vectors) of `log_normal`'s matrices."""
        return spd.mandel(logs)

    def exp_coords(self, X, u):
        return spd.exp_coords(X, u)

    def log_and_transport(self, X, M):
        """For base points X (N, n, n) and points M (K, n, n): normal coordinates of Log_X(M_k),
        shape (N, K, m), and R (N, K, n, n) such that coordinates u at M_k transport to
        mandel(R U R^T) at X. With C = X^-1/2 M X^-1/2 the transport M -> X is E = X^1/2 C^-1/2 X^-1/2,
        so R = X^-1/2 E M^1/2 = C^-1/2 X^-1/2 M^1/2 (orthogonal)."""
        Xs, Xis = spd.sqrt_pair(X)
        Ms, _ = spd.sqrt_pair(M)
        C = spd.symmetrise(Xis[:, None] @ M[None] @ Xis[:, None])
        w, Q = eigh(C)  # (N, K) small matrices: one compiled call
        Qt = np.swapaxes(Q, -1, -2)
        log_C = (Q * np.log(w)[..., None, :]) @ Qt
        inv_sqrt_C = (Q / np.sqrt(w)[..., None, :]) @ Qt
        R = inv_sqrt_C @ Xis[:, None] @ Ms[None]
        return spd.mandel(log_C), R

    def transport_vectors(self, R, v):
        U = spd.unmandel(v)
        return spd.mandel(R @ U @ np.swapaxes(R, -1, -2))

    def transport_covariances(self, R, S):
        """Covariances S (..., m, m) in coordinates at M_k moved to X: T S T^T."""
        T = spd.mandel(R[..., None, :, :] @ self._basis @ np.swapaxes(R, -1, -2)[..., None, :, :])
        T = np.swapaxes(T, -1, -2)
        return T @ S @ np.swapaxes(T, -1, -2)

    def mean(self, Y, weights, init=None, init_logs=None):
        """Weighted Karcher mean; init_logs = log_normal(init, Y) if the caller has them."""
        return spd.karcher_mean(Y, weights, tol=1e-9, max_iter=50, init=init, init_logs=init_logs)

    def to_coords_world(self, Y):
        return spd.mandel(spd.logm(Y))
