"""The manifold of symmetric positive-definite (SPD) matrices with the affine-invariant metric.

Paper 000 Eq. 3-6 and 10. Matrix functions use symmetric eigendecompositions (batched and compiled
for small matrices, `skills.learning.small_eigh`) and every result is re-symmetrised. All functions
are batched over leading axes.

Mandel vectorisation (Eq. 10), ordering used throughout the project: the l diagonal entries first,
then the off-diagonal entries of the upper triangle row by row, each multiplied by sqrt(2).
For 3x3: [K00, K11, K22, sqrt2 K01, sqrt2 K02, sqrt2 K12]. It preserves the Frobenius inner product.

Tangent vectors are handled in two forms: ambient symmetric matrices V at a point X (Eq. 5-6), and
"normal coordinates" u = mandel(X^-1/2 V X^-1/2), in which the metric of Eq. 3 is the Euclidean one,
so Gaussians on the manifold are ordinary Gaussians on u (Eq. 9).
"""

from __future__ import annotations

import functools

import numpy as np

from skills.learning import spd_kernels
from skills.learning.small_eigh import eigh, eigvalsh

SQRT2 = float(np.sqrt(2.0))


@functools.lru_cache(maxsize=16)
def mandel_indices(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column index of each Mandel component (diagonal first, then upper triangle); read-only
    arrays, made once per n (every Mandel conversion uses them)."""
    iu, ju = np.triu_indices(n, k=1)
    rows, cols = np.concatenate([np.arange(n), iu]), np.concatenate([np.arange(n), ju])
    rows.setflags(write=False)
    cols.setflags(write=False)
    return rows, cols


def mandel_dim(n: int) -> int:
    return n * (n + 1) // 2


def matrix_dim(m: int) -> int:
    n = int(round((np.sqrt(8 * m + 1) - 1) / 2))
    if mandel_dim(n) != m:
        raise ValueError(f"{m} is not a Mandel vector length n(n+1)/2")
    return n


def mandel(S: np.ndarray) -> np.ndarray:
    """Symmetric (..., n, n) -> Mandel vectors (..., n(n+1)/2)."""
    S = np.asarray(S, float)
    n = S.shape[-1]
    i, j = mandel_indices(n)
    v = S[..., i, j].copy()
    v[..., n:] *= SQRT2
    return v


def unmandel(v: np.ndarray) -> np.ndarray:
    """Mandel vectors (..., m) -> symmetric matrices (..., n, n)."""
    v = np.asarray(v, float)
    n = matrix_dim(v.shape[-1])
    i, j = mandel_indices(n)
    S = np.empty(v.shape[:-1] + (n, n))
    S[..., i, j] = v
    S[..., j[n:], i[n:]] = v[..., n:]
    S[..., i[n:], j[n:]] /= SQRT2
    S[..., j[n:], i[n:]] /= SQRT2
    return S


def symmetrise(S: np.ndarray) -> np.ndarray:
    return 0.5 * (S + np.swapaxes(S, -1, -2))


def eig_apply(S: np.ndarray, fn) -> np.ndarray:
    """V fn(w) V^T for the symmetric eigendecomposition S = V diag(w) V^T."""
    w, V = eigh(symmetrise(S))
    return symmetrise((V * fn(w)[..., None, :]) @ np.swapaxes(V, -1, -2))


def _positive(w):
    if np.any(w <= 0):
        raise ValueError(f"matrix is not positive definite (smallest eigenvalue {w.min():.3g})")
    return w


def sqrtm(S):
    return eig_apply(S, lambda w: np.sqrt(_positive(w)))


def invsqrtm(S):
    return eig_apply(S, lambda w: 1.0 / np.sqrt(_positive(w)))


def logm(S):
    return eig_apply(S, lambda w: np.log(_positive(w)))


def expm(S):
    return eig_apply(S, np.exp)


def sqrt_pair(X) -> tuple[np.ndarray, np.ndarray]:
    """(X^1/2, X^-1/2) from one eigendecomposition (one compiled call for one 3x3 X, the same bits)."""
    if np.shape(X) == (3, 3):
        pair = spd_kernels.sqrt_pair3(np.asarray(X))
        if pair is not None:
            return pair
    w, V = eigh(symmetrise(X))
    s = np.sqrt(_positive(w))
    Vt = np.swapaxes(V, -1, -2)
    return symmetrise((V * s[..., None, :]) @ Vt), symmetrise((V / s[..., None, :]) @ Vt)


def log_map(X, Y) -> np.ndarray:
    """Log_X(Y) = X^1/2 log(X^-1/2 Y X^-1/2) X^1/2 (Eq. 5): ambient tangent vector at X."""
    Xs, Xis = sqrt_pair(X)
    return symmetrise(Xs @ logm(Xis @ Y @ Xis) @ Xs)


def exp_map(X, V) -> np.ndarray:
    """Exp_X(V) = X^1/2 exp(X^-1/2 V X^-1/2) X^1/2 (Eq. 6)."""
    Xs, Xis = sqrt_pair(X)
    return symmetrise(Xs @ expm(Xis @ V @ Xis) @ Xs)


def whitened_logm(A, Y) -> np.ndarray:
    """logm(A Y A) for symmetric A: one compiled loop for one 3x3 A and a stack Y (the same bits,
    see `skills.learning.spd_kernels`), numpy otherwise."""
    out = spd_kernels.whitened_logm(A, Y)
    return logm(A @ Y @ A) if out is None else out


def log_normal(X, Y) -> np.ndarray:
    """Log_X(Y) in normal form: the symmetric matrices log(X^-1/2 Y X^-1/2) (`log_coords` is their
    Mandel vector; `karcher_mean` takes them to start from X without recomputing them)."""
    _, Xis = sqrt_pair(X)
    return whitened_logm(Xis, Y)


def log_coords(X, Y) -> np.ndarray:
    """Normal coordinates of Log_X(Y): mandel(log(X^-1/2 Y X^-1/2))."""
    return mandel(log_normal(X, Y))


def exp_coords(X, u) -> np.ndarray:
    """Point reached from X along the tangent vector with normal coordinates u."""
    Xs, _ = sqrt_pair(X)
    return symmetrise(Xs @ expm(unmandel(u)) @ Xs)


def distance(X, Y) -> np.ndarray:
    """Affine-invariant distance ||log(X^-1/2 Y X^-1/2)||_F (Eq. 4)."""
    _, Xis = sqrt_pair(X)
    w = eigvalsh(symmetrise(Xis @ Y @ Xis))
    return np.sqrt((np.log(_positive(w)) ** 2).sum(-1))


def normal_to_ambient_map(X) -> np.ndarray:
    """The matrix J (..., m, m) with mandel(X^1/2 U X^1/2) = J mandel(U): it maps normal coordinates
    at X to ambient tangent coordinates at X (a covariance C in normal coordinates is J C J^T in
    ambient ones, the form pbdlib-style SPD models store)."""
    return _congruence_map(sqrtm(np.asarray(X, float)))


def ambient_to_normal_map(X) -> np.ndarray:
    """The inverse of `normal_to_ambient_map`: mandel(X^-1/2 V X^-1/2) = J^-1 mandel(V)."""
    return _congruence_map(invsqrtm(np.asarray(X, float)))


def _congruence_map(G) -> np.ndarray:
    """The matrix of U -> G U G^T in Mandel coordinates, for symmetric G (..., n, n)."""
    n = G.shape[-1]
    m = mandel_dim(n)
    basis = unmandel(np.eye(m))  # (m, n, n), the j-th Mandel basis matrix
    images = G[..., None, :, :] @ basis @ np.swapaxes(G, -1, -2)[..., None, :, :]
    return np.swapaxes(mandel(images), -1, -2)


def transport_matrix(X, Y) -> np.ndarray:
    """E = (Y X^-1)^1/2 = X^1/2 (X^-1/2 Y X^-1/2)^1/2 X^-1/2: parallel transport is V -> E V E^T."""
    Xs, Xis = sqrt_pair(X)
    return Xs @ sqrtm(Xis @ Y @ Xis) @ Xis


def parallel_transport(X, Y, V) -> np.ndarray:
    """Parallel transport of the ambient tangent vector V from X to Y along their geodesic."""
    E = transport_matrix(X, Y)
    return symmetrise(E @ V @ np.swapaxes(E, -1, -2))


def coords_transport(X, Y) -> np.ndarray:
    """Linear map (m x m) taking normal coordinates at X to the transported normal coordinates at Y.

    It is orthogonal (transport is an isometry); covariances in normal coordinates move as T S T^T.
    """
    Xs, _ = sqrt_pair(X)
    _, Yis = sqrt_pair(Y)
    return rotation_coords_map(Yis @ transport_matrix(X, Y) @ Xs)  # u -> R U R^T in matrix form


def rotation_coords_map(R) -> np.ndarray:
    """Linear map of normal coordinates under K -> R K R^T: u -> mandel(R U R^T) (orthogonal);
    batched over leading axes of R."""
    R = np.asarray(R, float)
    n = R.shape[-1]
    basis = unmandel(np.eye(mandel_dim(n)))
    if R.ndim == 2:
        return mandel(R @ basis @ R.T).T
    images = R[..., None, :, :] @ basis @ np.swapaxes(R, -1, -2)[..., None, :, :]
    return np.swapaxes(mandel(images), -1, -2)


def bound_condition(S, max_condition: float) -> np.ndarray:
    """S with every eigenvalue raised to at least (largest eigenvalue) / max_condition: SPD with a
    condition number <= max_condition (S symmetric with a positive largest eigenvalue).

    A matrix far more ill-conditioned than 1 / eps holds no information about its small eigenvalues
    (they are rounding noise, possibly negative); bounding the condition keeps further SPD operations
    (square roots, logarithms, means) defined. Continuous in S; S is unchanged where already bounded.
    """
    w, V = eigh(symmetrise(S))
    w = np.maximum(w, w[..., -1:] / max_condition)
    return symmetrise((V * w[..., None, :]) @ np.swapaxes(V, -1, -2))


def karcher_mean(S, weights=None, *, tol: float = 1e-10, max_iter: int = 100, init=None,
                 init_logs=None) -> np.ndarray:
    """Weighted Fréchet (Karcher) mean of SPD matrices S (N, n, n) by Riemannian gradient steps
    (from `init`, or from the log-Euclidean mean). `init_logs`, if given, must be
    `log_normal(init, S)`: the first step then uses them instead of computing them again (EM has
    them from its previous step; the result is the same to the bit).

    The full step is the usual fixed-point iteration, which converges for matrices close together;
    for widely spread ones (e.g. extrapolated predictions) it can overshoot and cycle. A step after
    which the gradient (the weighted mean of the logarithms) is not smaller is therefore undone and
    halved (for a short enough step it shrinks: the mean minimises a function convex along
    geodesics), and the iteration stops once the step would shrink below 1e-6, where the gradient
    is at the level of its rounding.
    """
    S = np.asarray(S, float)
    w = np.full(S.shape[0], 1.0 / S.shape[0]) if weights is None else np.asarray(weights, float)
    if w.shape != S.shape[:1] or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"weights must be {S.shape[0]} non-negative numbers with a positive sum")
    w = w / w.sum()
    M = expm(np.einsum("n,nij->ij", w, logm(S))) if init is None else np.asarray(init, float)
    logs = None if init is None else init_logs
    nu, accepted = 1.0, None
    for _ in range(max_iter):
        Ms, Mis = sqrt_pair(M)
        step = np.einsum("n,nij->ij", w, whitened_logm(Mis, S) if logs is None else logs)
        logs = None
        size = np.linalg.norm(step)
        if accepted is not None and not size < accepted[2]:  # overshoot: half the step, from before it
            M, Ms, size, step = accepted
            nu *= 0.5
            if nu < 1e-6:
                return M
        else:
            accepted = (M, Ms, size, step)
        M = spd_kernels.exp_congruence3(Ms, step, nu)
        if M is None:
            M = symmetrise(Ms @ expm(nu * step) @ Ms)
        if size < tol:
            break
    return M


def karcher_means(S, *, tol: float = 1e-10, max_iter: int = 100) -> np.ndarray:
    """Unweighted Karcher means of B sets of F SPD matrices, S (B, F, n, n) -> (B, n, n): for each
    set exactly what `karcher_mean(S[b], tol=tol, max_iter=max_iter)` computes (the same steps,
    each set stopping on its own), with the matrix work done for all sets at once."""
    S = np.asarray(S, float)
    B, F = S.shape[:2]
    w = np.full(F, 1.0 / F)
    w = w / w.sum()
    logs = logm(S)
    M = expm(np.stack([np.einsum("n,nij->ij", w, logs[b]) for b in range(B)]))
    out = np.empty_like(M)
    nu, accepted = np.ones(B), [None] * B
    active = np.arange(B)
    for _ in range(max_iter):
        if active.size == 0:
            break
        Ms, Mis = sqrt_pair(M[active])
        logs = logm(Mis[:, None] @ S[active] @ Mis[:, None])
        base, steps, keep, finished = [], [], [], []
        for a, b in enumerate(active):
            step = np.einsum("n,nij->ij", w, logs[a])
            size = np.linalg.norm(step)
            if accepted[b] is not None and not size < accepted[b][2]:  # overshoot: as karcher_mean
                M_b, Ms_b, size, step = accepted[b]
                nu[b] *= 0.5
                if nu[b] < 1e-6:
                    out[b] = M_b
                    finished.append(b)
                    continue
            else:
                M_b, Ms_b = M[b].copy(), Ms[a]
                accepted[b] = (M_b, Ms_b, size, step)
            base.append(Ms_b)
            steps.append(nu[b] * step)
            keep.append((b, size < tol))
        if base:
            Ms_b = np.stack(base)
            moved = symmetrise(Ms_b @ expm(np.stack(steps)) @ Ms_b)
            for (b, _), M_b in zip(keep, moved, strict=True):
                M[b] = M_b
        stopped = {b for b, done in keep if done}
        for b in stopped:
            out[b] = M[b]
        active = np.array([b for b, _ in keep if b not in stopped], dtype=int)
    out[active] = M[active]
    return out
