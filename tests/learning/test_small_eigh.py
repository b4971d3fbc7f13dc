"""The batched small-matrix eigendecomposition against numpy.linalg.eigh."""

from __future__ import annotations

import numpy as np
import pytest

from skills.learning import small_eigh


@pytest.mark.parametrize("n", [2, 3, 6])
def test_equals_numpy_on_random_symmetric_stacks(n):
    rng = np.random.default_rng(n)
    A = rng.normal(size=(200, n, n))
    A = A + np.swapaxes(A, -1, -2)
    A[:50] = A[:50] @ np.swapaxes(A[:50], -1, -2) + 1e-3 * np.eye(n)  # SPD ones too
    w, V = small_eigh.eigh(A)
    w_ref = np.linalg.eigvalsh(A)
    assert np.abs(w - w_ref).max() <= 1e-12 * np.abs(w_ref).max()
    assert np.allclose(np.swapaxes(V, -1, -2) @ V, np.eye(n), atol=1e-13)
    assert np.abs((V * w[..., None, :]) @ np.swapaxes(V, -1, -2) - A).max() <= 1e-12 * np.abs(A).max()


def test_shapes_degenerate_and_non_finite():
    w, V = small_eigh.eigh(np.eye(3))  # one matrix; equal eigenvalues
    assert w.shape == (3,) and np.allclose(w, 1.0) and np.allclose(V @ V.T, np.eye(3))
    A = np.stack([np.diag([3.0, 1.0, 2.0]), np.eye(3)])
    A[1, 0, 0] = np.nan
    w, _ = small_eigh.eigh(A.reshape(1, 2, 3, 3))
    assert w.shape == (1, 2, 3)
    assert np.array_equal(w[0, 0], [1.0, 2.0, 3.0]) and np.isnan(w[0, 1]).all()


def test_unrolled_3x3_routine_gives_the_generic_routine_s_bits():
    if not small_eigh.COMPILED:
        pytest.skip("numba is not installed")
    rng = np.random.default_rng(9)
    A = rng.normal(size=(300, 3, 3))
    A = A @ np.swapaxes(A, -1, -2) + 1e-2 * np.eye(3)
    for name in ("jacobi_eigh_into", "jacobi_eigh3_into"):
        w, V, S = np.empty((300, 3)), np.empty((300, 3, 3)), np.empty((3, 3))
        for b in range(300):
            getattr(small_eigh, name)(A[b], w[b], V[b], S)
        if name == "jacobi_eigh_into":
            expected = w.tobytes() + V.tobytes()
    assert w.tobytes() + V.tobytes() == expected


@pytest.mark.parametrize("n", [3, 6, 7])
def test_jacobi_eigh_at_a_constant_size_gives_the_generic_routine_s_bits(n):
    """`jacobi_eigh` runs 3x3, 6x6 and 7x7 matrices with the size a compile-time constant: the same
    bits as the size read from the array (`jacobi_eigh_into`), on SPD, indefinite, rank-deficient
    and badly scaled matrices."""
    if not small_eigh.COMPILED:
        pytest.skip("numba is not installed")
    rng = np.random.default_rng(20 + n)
    A = rng.normal(size=(300, n, n))
    A[:100] = A[:100] @ np.swapaxes(A[:100], -1, -2) + 1e-3 * np.eye(n)
    A[100:200] = A[100:200] + np.swapaxes(A[100:200], -1, -2)
    J = rng.normal(size=(100, n - 1, n))
    A[200:] = np.swapaxes(J, -1, -2) @ (np.logspace(-3, 4, n - 1)[None, :, None] * J)
    ours, generic, S = np.empty(n), np.empty(n), np.empty((n, n))
    V_ours, V_generic = np.empty((n, n)), np.empty((n, n))
    for b in range(300):
        small_eigh.jacobi_eigh(A[b], ours, V_ours)
        small_eigh.jacobi_eigh_into(A[b], generic, V_generic, S)
        assert ours.tobytes() + V_ours.tobytes() == generic.tobytes() + V_generic.tobytes(), b
