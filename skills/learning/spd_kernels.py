"""Compiled SPD kernels for stacks of 3x3 matrices (the stiffness models' EM), with numba.

The SPD fits spend their time in logarithms of whitened matrices, log(A Y_n A) for one A and many
Y_n (the Karcher mean and the tangent coordinates of every E- and M-step). Written with numpy,
each is about ten array operations over the stack (two matrix products, a symmetrisation, the
eigendecomposition, the logarithm and the product that rebuilds the matrix); here one compiled loop
does them per matrix, keeping each matrix in cache.

The loop computes exactly what the numpy expressions compute, in the same order: numpy multiplies
3x3 matrices with OpenBLAS's FMA kernels (each entry a fused multiply-add chain over k = 0, 1, 2),
which `_fma` reproduces; the eigendecomposition is the same compiled Jacobi routine
(`small_eigh.jacobi_eigh3_into`); numpy's and the compiled log agree bit for bit. The results are therefore
the same to the bit, which tests check against the numpy expressions. Without numba the numpy
expressions run (`COMPILED` is False).
"""

from __future__ import annotations

import math

import numpy as np

from skills.learning.small_eigh import COMPILED as _HAVE_NUMBA
from skills.learning.small_eigh import jacobi_eigh3_into

COMPILED = _HAVE_NUMBA
"""True when `whitened_logm` runs as one compiled loop."""

if COMPILED:
    from numba import njit, types
    from numba.extending import intrinsic

    @intrinsic
    def _fma(typingctx, a, b, c):
        """a * b + c rounded once (LLVM's fma intrinsic: the hardware instruction where there is one)."""
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context, builder, signature, args):
            d = context.get_value_type(types.float64)
            return builder.call(builder.module.declare_intrinsic("llvm.fma", [d, d, d]), args)

        return sig, codegen

    @njit(cache=True, nogil=True)
    def _whitened_logm_loop(A, Y, out):
        """out[n] = symmetrise(V diag(log w) V^T), (w, V) = eigh(symmetrise(A @ Y[n] @ A)); returns
        False (with `out` incomplete) if some eigenvalue is <= 0."""
        T = np.empty((3, 3))
        C = np.empty((3, 3))
        S = np.empty((3, 3))
        scratch = np.empty((3, 3))
        P = np.empty((3, 3))
        w = np.empty(3)
        V = np.empty((3, 3))
        for n in range(Y.shape[0]):
            for i in range(3):
                for j in range(3):
                    T[i, j] = _fma(A[i, 2], Y[n, 2, j], _fma(A[i, 1], Y[n, 1, j], A[i, 0] * Y[n, 0, j]))
            for i in range(3):
                for j in range(3):
                    C[i, j] = _fma(T[i, 2], A[2, j], _fma(T[i, 1], A[1, j], T[i, 0] * A[0, j]))
            for i in range(3):
                for j in range(3):
                    S[i, j] = 0.5 * (C[i, j] + C[j, i])
            jacobi_eigh3_into(S, w, V, scratch)
            for k in range(3):
                if w[k] <= 0.0:
                    return False
            for k in range(3):
                f = math.log(w[k])
                for i in range(3):
                    P[i, k] = V[i, k] * f
            for i in range(3):
                for j in range(3):
                    C[i, j] = _fma(P[i, 2], V[j, 2], _fma(P[i, 1], V[j, 1], P[i, 0] * V[j, 0]))
            for i in range(3):
                for j in range(3):
                    out[n, i, j] = 0.5 * (C[i, j] + C[j, i])
        return True


    @njit(cache=True, nogil=True)
    def _mul3(A, B, out):
        """out = A @ B for 3x3 matrices, as numpy (OpenBLAS) computes it."""
        for i in range(3):
            for j in range(3):
                out[i, j] = _fma(A[i, 2], B[2, j], _fma(A[i, 1], B[1, j], A[i, 0] * B[0, j]))

    @njit(cache=True, nogil=True)
    def _rebuild3(V, f, out, work, divide=False):
        """out = symmetrise((V * f) @ V^T), as `spd.eig_apply` forms it (V / f with `divide`)."""
        for i in range(3):
            for k in range(3):
                work[i, k] = V[i, k] / f[k] if divide else V[i, k] * f[k]
        for i in range(3):
            for j in range(3):
                out[i, j] = _fma(work[i, 2], V[j, 2], _fma(work[i, 1], V[j, 1], work[i, 0] * V[j, 0]))
        for i in range(3):
            for j in range(i):
                out[i, j] = out[j, i] = 0.5 * (out[i, j] + out[j, i])

    @njit(cache=True, nogil=True)
    def _symmetric_eigh3(X, w, V):
        """eigh(symmetrise(X)) for one 3x3 X."""
        S = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                S[i, j] = 0.5 * (X[i, j] + X[j, i])
        jacobi_eigh3_into(S, w, V, np.empty((3, 3)))

    @njit(cache=True, nogil=True)
    def _sqrt_pair3(X, root, inv_root):
        """`spd.sqrt_pair` of one 3x3 X; False if an eigenvalue is <= 0."""
        w, V, work = np.empty(3), np.empty((3, 3)), np.empty((3, 3))
        _symmetric_eigh3(X, w, V)
        for k in range(3):
            if not w[k] > 0.0:
                return False
        s = np.sqrt(w)
        _rebuild3(V, s, root, work)
        _rebuild3(V, s, inv_root, work, True)
        return True

    @njit(cache=True, nogil=True)
    def _exp_congruence3(G, U, nu, out):
        """out = symmetrise(G @ expm(nu U) @ G) for 3x3 G, U, as numpy computes it."""
        w, V, work = np.empty(3), np.empty((3, 3)), np.empty((3, 3))
        E, T = np.empty((3, 3)), np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                T[i, j] = nu * U[i, j]
        _symmetric_eigh3(T, w, V)
        _rebuild3(V, np.exp(w), E, work)
        _mul3(G, E, T)
        _mul3(T, G, work)
        for i in range(3):
            for j in range(3):
                out[i, j] = 0.5 * (work[i, j] + work[j, i])


def sqrt_pair3(X: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(X^1/2, X^-1/2) of one 3x3 X exactly as `spd.sqrt_pair` computes them; None where the compiled
    routine does not apply or X is not positive definite (numpy then reports it)."""
    if not COMPILED or X.shape != (3, 3):
        return None
    root, inv_root = np.empty((3, 3)), np.empty((3, 3))
    ok = _sqrt_pair3(np.ascontiguousarray(X, dtype=float), root, inv_root)
    return (root, inv_root) if ok else None


def exp_congruence3(G: np.ndarray, U: np.ndarray, nu: float) -> np.ndarray | None:
    """symmetrise(G @ expm(nu * U) @ G) for 3x3 G and U (the Karcher step Exp from G^2), exactly as
    numpy computes it; None where the compiled routine does not apply."""
    if not COMPILED or G.shape != (3, 3) or U.shape != (3, 3):
        return None
    out = np.empty((3, 3))
    G, U = np.ascontiguousarray(G, dtype=float), np.ascontiguousarray(U, dtype=float)
    _exp_congruence3(G, U, float(nu), out)
    return out


def whitened_logm(A: np.ndarray, Y: np.ndarray) -> np.ndarray | None:
    """log(A Y_n A) for one symmetric A (3, 3) and a stack Y (N, 3, 3), exactly as
    `spd.logm(A @ Y @ A)` computes it; None where the compiled loop does not apply (no numba, other
    shapes) or an eigenvalue is not positive (the caller's numpy path then reports it)."""
    if not COMPILED or A.shape != (3, 3) or Y.ndim != 3 or Y.shape[1:] != (3, 3):
        return None
    A = np.ascontiguousarray(A, dtype=float)
    Y = np.ascontiguousarray(Y, dtype=float)
    out = np.empty(Y.shape)
    return out if _whitened_logm_loop(A, Y, out) else None
