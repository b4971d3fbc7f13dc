"""SPD manifold operations: analytic answers at the identity and agreement with pyriemann."""

import numpy as np
import pytest
from pyriemann.geometry.distance import distance_riemann
from pyriemann.geometry.mean import mean_riemann
from pyriemann.geometry.tangentspace import exp_map_riemann, log_map_riemann, transport, upper

from skills.learning import spd


def _random_spd(rng, n=3, count=None):
    shape = (n, n) if count is None else (count, n, n)
    A = rng.normal(size=shape)
    return A @ np.swapaxes(A, -1, -2) + 0.5 * np.eye(n)


def test_mandel_ordering_norm_and_round_trip():
    S = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]])
    v = spd.mandel(S)
    np.testing.assert_allclose(v, [1, 4, 6, np.sqrt(2) * 2, np.sqrt(2) * 3, np.sqrt(2) * 5])
    assert np.dot(v, v) == pytest.approx(np.sum(S * S))
    np.testing.assert_allclose(spd.unmandel(v), S)
    # same entries as pyriemann's upper() in another order
    np.testing.assert_allclose(np.sort(v), np.sort(upper(S)))


def test_maps_at_identity_are_matrix_log_and_exp():
    rng = np.random.default_rng(0)
    Y = _random_spd(rng)
    w, V = np.linalg.eigh(Y)
    log_Y = V @ np.diag(np.log(w)) @ V.T
    np.testing.assert_allclose(spd.log_map(np.eye(3), Y), log_Y, atol=1e-12)
    np.testing.assert_allclose(spd.exp_map(np.eye(3), log_Y), Y, atol=1e-12)
    assert spd.distance(np.eye(3), np.diag([np.e, 1.0, 1.0])) == pytest.approx(1.0)
    np.testing.assert_allclose(spd.parallel_transport(np.eye(3), np.eye(3), log_Y), log_Y, atol=1e-12)


def test_agreement_with_pyriemann():
    rng = np.random.default_rng(1)
    X, Y = _random_spd(rng), _random_spd(rng)
    V = spd.log_map(X, Y)
    np.testing.assert_allclose(V, log_map_riemann(Y, X, C12=True), atol=1e-9)
    np.testing.assert_allclose(spd.exp_map(X, V), exp_map_riemann(V, X, Cm12=True), atol=1e-9)
    np.testing.assert_allclose(spd.exp_map(X, V), Y, atol=1e-9)
    assert spd.distance(X, Y) == pytest.approx(distance_riemann(X, Y), abs=1e-9)
    Z = _random_spd(rng)
    np.testing.assert_allclose(spd.parallel_transport(X, Z, V), transport(V, X, Z), atol=1e-9)
    S = _random_spd(rng, count=8)
    weights = rng.random(8)
    ref = mean_riemann(S, sample_weight=weights, tol=1e-12, maxiter=200)
    np.testing.assert_allclose(spd.karcher_mean(S, weights), ref, atol=1e-7)


def test_karcher_mean_of_widely_spread_matrices_matches_pyriemann():
    """Matrices up to 12 apart: the full fixed-point step overshoots and cycles; the halved step
    converges to the mean (zero weighted mean of the logarithms)."""
    rng = np.random.default_rng(5)
    S = spd.expm(spd.symmetrise(rng.normal(scale=2.5, size=(6, 3, 3))))
    weights = rng.uniform(0.2, 1.0, size=6)
    assert spd.distance(S[:, None], S[None]).max() > 10
    ours = spd.karcher_mean(S, weights)
    gradient = np.einsum("n,nm->m", weights / weights.sum(), spd.log_coords(ours, S))
    assert np.linalg.norm(gradient) < 1e-8
    ref = mean_riemann(S, sample_weight=weights, tol=1e-12, maxiter=5000)
    assert spd.distance(ours, ref) < 1e-6


def test_coords_transport_is_isometry_and_matches_ambient_transport():
    rng = np.random.default_rng(2)
    X, Y = _random_spd(rng), _random_spd(rng)
    T = spd.coords_transport(X, Y)
    np.testing.assert_allclose(T @ T.T, np.eye(6), atol=1e-10)
    V = spd.symmetrise(rng.normal(size=(3, 3)))
    Xis, Yis = spd.invsqrtm(X), spd.invsqrtm(Y)
    u = spd.mandel(Xis @ V @ Xis)
    np.testing.assert_allclose(T @ u, spd.mandel(Yis @ spd.parallel_transport(X, Y, V) @ Yis), atol=1e-10)
    np.testing.assert_allclose(spd.exp_coords(X, spd.log_coords(X, Y)), Y, atol=1e-10)


def test_non_spd_input_is_refused():
    with pytest.raises(ValueError, match="not positive definite"):
        spd.logm(np.diag([1.0, -1.0]))


def test_karcher_mean_from_given_logarithms_is_the_same_to_the_bit():
    """EM passes the logarithms it already has at the starting point; the mean must not change."""
    rng = np.random.default_rng(7)
    S = _random_spd(rng, count=50)
    weights = rng.random(50)
    start = _random_spd(rng)
    plain = spd.karcher_mean(S, weights, tol=1e-9, init=start)
    reused = spd.karcher_mean(S, weights, tol=1e-9, init=start, init_logs=spd.log_normal(start, S))
    assert plain.tobytes() == reused.tobytes()
    np.testing.assert_array_equal(spd.mandel(spd.log_normal(start, S)), spd.log_coords(start, S))


@pytest.mark.parametrize("scale", [0.3, 2.5])
def test_karcher_means_of_many_sets_are_each_sets_karcher_mean_to_the_bit(scale):
    """The batched means take each set's own steps (2.5: widely spread sets, halved steps)."""
    rng = np.random.default_rng(11)
    S = spd.expm(spd.symmetrise(rng.normal(scale=scale, size=(20, 3, 3, 3))))
    batched = spd.karcher_means(S)
    for b in range(len(S)):
        assert batched[b].tobytes() == spd.karcher_mean(S[b]).tobytes()
