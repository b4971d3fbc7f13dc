"""The compiled whitened logarithm and single-matrix routines against the numpy expressions they
replace. They compute numpy's expressions in its order (3x3 products as OpenBLAS's fused
multiply-add chains), so on machines whose OpenBLAS kernel uses FMA they agree bit for bit; the
tests ask for agreement to rounding (1e-13 relative), which holds whatever BLAS kernel numpy uses."""

from __future__ import annotations

import numpy as np
import pytest

from skills.learning import spd, spd_kernels
from skills.learning.small_eigh import eigh

pytestmark = pytest.mark.skipif(not spd_kernels.COMPILED, reason="numba is not installed")


def _close(ours, theirs) -> None:
    np.testing.assert_allclose(ours, theirs, rtol=1e-13, atol=1e-13 * np.abs(theirs).max())


def _spd_stack(rng, count, scale):
    A = rng.normal(size=(count, 3, 3))
    return scale * (A @ np.swapaxes(A, 1, 2) + 0.05 * np.eye(3))


@pytest.mark.parametrize("scale", [1e-3, 1.0, 3e3])
def test_whitened_logm_is_numpy_logm_of_the_product(scale):
    rng = np.random.default_rng(int(scale * 1e3))
    Y = _spd_stack(rng, 300, scale)
    _, A = spd.sqrt_pair(Y[:5].mean(0))  # a whitening matrix, as the Karcher mean uses
    ours = spd_kernels.whitened_logm(A, Y)
    assert ours is not None
    _close(ours, spd.logm(A @ Y @ A))


def test_whitened_logm_leaves_what_it_cannot_do_to_numpy():
    rng = np.random.default_rng(3)
    Y = _spd_stack(rng, 4, 1.0)
    assert spd_kernels.whitened_logm(np.eye(2), Y[:, :2, :2]) is None  # not 3x3
    Y[2] = -Y[2]
    assert spd_kernels.whitened_logm(np.eye(3), Y) is None  # not positive definite
    with pytest.raises(ValueError, match="not positive definite"):
        spd.whitened_logm(np.eye(3), Y)
    Y[2, 0, 0] = np.nan  # non-finite: NaN results, as numpy gives them
    assert np.isnan(spd_kernels.whitened_logm(np.eye(3), Y)[2]).all()
    assert np.isnan(spd.logm(Y[2:3])).all()


def test_single_matrix_routines_are_numpy_s_expressions():
    rng = np.random.default_rng(8)
    for X in _spd_stack(rng, 50, 10.0):
        w, V = eigh(spd.symmetrise(X))  # the numpy expressions of spd.sqrt_pair, written out
        s = np.sqrt(w)
        Vt = np.swapaxes(V, -1, -2)
        root, inv_root = spd_kernels.sqrt_pair3(X)
        _close(root, spd.symmetrise((V * s) @ Vt))
        _close(inv_root, spd.symmetrise((V / s) @ Vt))
        U = spd.symmetrise(rng.normal(size=(3, 3)))
        expected = spd.symmetrise(root @ spd.expm(0.5 * U) @ root)
        _close(spd_kernels.exp_congruence3(root, U, 0.5), expected)
    assert spd_kernels.sqrt_pair3(-np.eye(3)) is None
    with pytest.raises(ValueError, match="not positive definite"):
        spd.sqrt_pair(-np.eye(3))
