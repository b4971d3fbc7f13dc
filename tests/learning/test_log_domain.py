"""logsumexp_rows gives scipy's logsumexp(axis=1, keepdims=True) bit for bit, edge rows included."""

import numpy as np
import pytest
from scipy.special import logsumexp

from skills.learning.log_domain import logsumexp_rows


@pytest.mark.parametrize("seed", range(40))
def test_equals_scipy_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    N, K = int(rng.integers(1, 2000)), int(rng.integers(1, 12))
    a = rng.normal(scale=rng.choice([1e-3, 1.0, 30.0, 800.0]), size=(N, K)) + rng.normal(scale=50)
    a[:, rng.integers(K)] = a[:, 0]  # tied maxima
    a[rng.integers(N)] = -690.0  # a row of equal entries (priors of 1e-300)
    a[rng.integers(N), 0] = -np.inf  # an empty component
    if seed % 2:
        a = np.round(a)
    if seed % 5 == 0:
        a[rng.integers(N)] = -np.inf  # a row of -inf: scipy's direct formula
    expected = logsumexp(a, axis=1, keepdims=True)
    with np.errstate(all="ignore"):
        got = logsumexp_rows(a)
    assert got.shape == (N, 1)
    np.testing.assert_array_equal(got, expected)


def test_non_finite_rows_as_scipy():
    a = np.array([[-np.inf, -np.inf], [np.inf, 0.0], [np.nan, 1.0], [0.0, 0.0], [-np.inf, 2.0]])
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(logsumexp_rows(a), logsumexp(a, axis=1, keepdims=True))
    assert logsumexp_rows(np.zeros((0, 3))).shape == (0, 1)
