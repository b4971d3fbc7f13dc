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


def _jacobi_sized(A, w, V, S, n):
    """w (n) ascending and V (n, n) of the symmetric A (n, n) (lower triangle read), by cyclic
    Jacobi rotations, with S (n, n) as scratch; a NaN or inf anywhere gives NaN eigenvalues (as
    `numpy.linalg.eigh`). Compiled, it is inlined into its callers, so a constant n (3) unrolls
    the loops; the arithmetic is the same for any n."""
    scale = 0.0
    for i in range(n):
        for j in range(n):
            S[i, j] = A[i, j] if i >= j else A[j, i]
            V[i, j] = 1.0 if i == j else 0.0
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
                for k in range(n):  # S <- S G (columns p, r)
                    skp, skr = S[k, p], S[k, r]
                    S[k, p] = c * skp - s * skr
                    S[k, r] = s * skp + c * skr
                for k in range(n):  # S <- G^T S (rows p, r)
                    spk, srk = S[p, k], S[r, k]
                    S[p, k] = c * spk - s * srk
                    S[r, k] = s * spk + c * srk
                S[p, r] = 0.0
                S[r, p] = 0.0
                for k in range(n):
                    vkp, vkr = V[k, p], V[k, r]
                    V[k, p] = c * vkp - s * vkr
                    V[k, r] = s * vkp + c * vkr
    for i in range(n):
        w[i] = S[i, i]
    for i in range(1, n):  # insertion sort, ascending
        j = i
        while j > 0 and w[j - 1] > w[j]:
            w[j - 1], w[j] = w[j], w[j - 1]
            for k in range(n):
                V[k, j - 1], V[k, j] = V[k, j], V[k, j - 1]
            j -= 1
    for i in range(n):
        if not math.isfinite(w[i]):
            for k in range(n):
                w[k] = math.nan
            break


_sized = njit(inline="always", nogil=True)(_jacobi_sized) if COMPILED else _jacobi_sized


def _jacobi_eigh_into(A, w, V, S):
    _sized(A, w, V, S, A.shape[0])


def _jacobi_eigh3_into(A, w, V, S):
    _sized(A, w, V, S, 3)


jacobi_eigh_into = njit(cache=True, nogil=True)(_jacobi_eigh_into) if COMPILED else _jacobi_eigh_into
"""`jacobi_eigh_into(A, w, V, S)`: `jacobi_eigh` with the scratch matrix S given (loops over many
matrices allocate it once)."""
jacobi_eigh3_into = njit(cache=True, nogil=True)(_jacobi_eigh3_into) if COMPILED else _jacobi_eigh3_into
"""`jacobi_eigh_into` for 3x3 matrices only, with the loops unrolled (about 1.5x faster; the same
results to the bit)."""


def _jacobi_eigh(A, w, V):
    """w (n) ascending and V (n, n) of the symmetric A (n, n) (lower triangle read). The sizes the
    controller uses (3, 6, 7) run with the size a constant, which lets the compiler unroll and
    schedule the loops (about 1.3x faster at 7x7); the arithmetic, and so every bit of the result,
    is that of any other size."""
    S = np.empty(A.shape)
    n = A.shape[0]
    if n == 3:
        _sized(A, w, V, S, 3)
    elif n == 6:
        _sized(A, w, V, S, 6)
    elif n == 7:
        _sized(A, w, V, S, 7)
    else:
        _sized(A, w, V, S, n)


jacobi_eigh = njit(cache=True, nogil=True)(_jacobi_eigh) if COMPILED else _jacobi_eigh
"""One symmetric matrix: `jacobi_eigh(A, w, V)` fills w (ascending) and V in place (compiled where
numba is installed; the controller's kernels use it too)."""


def _jacobi_stack(A, w, V):
    """w (N, n) ascending and V (N, n, n) of the symmetric A (N, n, n), one matrix at a time."""
    S = np.empty(A.shape[1:])
    if A.shape[1] == 3:
        for b in range(A.shape[0]):
            jacobi_eigh3_into(A[b], w[b], V[b], S)
    else:
        for b in range(A.shape[0]):
            jacobi_eigh_into(A[b], w[b], V[b], S)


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
