"""Batched symmetric eigendecomposition of small matrices (the 3x3 stiffness matrices of the SPD
models), by cyclic Jacobi rotations compiled with numba where it is installed.

`numpy.linalg.eigh` on a stack of 3x3 matrices calls LAPACK once per matrix, and that call's set-up
costs more than the decomposition; the compiled loop does the whole stack in one call. Jacobi
rotations are accurate to a few ulps, with small relative error in every eigenvalue of an SPD matrix.
Larger matrices, or a build without numba, use `numpy.linalg.eigh`. Same contract: ascending
eigenvalues, orthonormal eigenvectors in the columns (signs may differ from LAPACK's).
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

COMPILED = njit is not None
"""True when stacks of small matrices are decomposed by the compiled loop."""
MAX_COMPILED_DIM = 6
"""Largest matrix size sent to the compiled loop (beyond it LAPACK is as fast)."""


def _jacobi_stack(A, w, V):
    """w (N, n) ascending and V (N, n, n) of the symmetric A (N, n, n) (lower triangle read)."""
    N, n = A.shape[0], A.shape[1]
    S = np.empty((n, n))
    for b in range(N):
        scale = 0.0
        for i in range(n):
            for j in range(n):
                S[i, j] = A[b, i, j] if i >= j else A[b, j, i]
                V[b, i, j] = 1.0 if i == j else 0.0
                scale += S[i, j] * S[i, j]
        threshold = 1e-300 + (1e-17 * 1e-17) * scale
        for _ in range(100):
            off = 0.0
            for i in range(n):
                for j in range(i):
                    off += S[i, j] * S[i, j]
            if off <= threshold:
                break
            for p in range(n - 1):
                for r in range(p + 1, n):
                    apr = S[p, r]
                    if apr == 0.0:
                        continue
                    theta = (S[r, r] - S[p, p]) / (2.0 * apr)
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    if theta < 0.0:
                        t = -t
                    c = 1.0 / math.sqrt(t * t + 1.0)
                    s = t * c
                    for k in range(n):
                        skp, skr = S[k, p], S[k, r]
                        S[k, p] = c * skp - s * skr
                        S[k, r] = s * skp + c * skr
                    for k in range(n):
                        spk, srk = S[p, k], S[r, k]
                        S[p, k] = c * spk - s * srk
                        S[r, k] = s * spk + c * srk
                    S[p, r] = 0.0
                    S[r, p] = 0.0
                    for k in range(n):
                        vkp, vkr = V[b, k, p], V[b, k, r]
                        V[b, k, p] = c * vkp - s * vkr
                        V[b, k, r] = s * vkp + c * vkr
        for i in range(n):
            w[b, i] = S[i, i]
        for i in range(1, n):  # insertion sort, ascending
            j = i
            while j > 0 and w[b, j - 1] > w[b, j]:
                w[b, j - 1], w[b, j] = w[b, j], w[b, j - 1]
                for k in range(n):
                    V[b, k, j - 1], V[b, k, j] = V[b, k, j], V[b, k, j - 1]
                j -= 1
        for i in range(n):  # a NaN or inf anywhere: NaN eigenvalues (numpy.linalg.eigh's NaN too)
            if not math.isfinite(w[b, i]):
                for k in range(n):
                    w[b, k] = math.nan
                break


_jacobi_compiled = njit(cache=True, nogil=True)(_jacobi_stack) if COMPILED else None


def eigh(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(w, V) with S = V diag(w) V^T for symmetric S (..., n, n); w ascending. The lower triangle
    is read, as by `numpy.linalg.eigh`."""
    S = np.asarray(S, dtype=float)
    n = S.shape[-1]
    if _jacobi_compiled is None or n > MAX_COMPILED_DIM or S.ndim < 2:
        return np.linalg.eigh(S)
    flat = np.ascontiguousarray(S.reshape(-1, n, n))
    w = np.empty(flat.shape[:2])
    V = np.empty(flat.shape)
    _jacobi_compiled(flat, w, V)
    return w.reshape(S.shape[:-1]), V.reshape(S.shape)


def eigvalsh(S: np.ndarray) -> np.ndarray:
    """Eigenvalues (ascending) of symmetric S (..., n, n)."""
    return eigh(S)[0]
