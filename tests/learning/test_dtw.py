"""DTW: paths and distances against tslearn (numpy backend), bands, alignment of demonstrations."""

import numpy as np
import pytest
from tslearn.metrics import dtw_path as tslearn_dtw_path

from skills.learning.dtw import align_to_reference, dtw, dtw_batch


def _pair(n, m, d, seed):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=(n, d)), 0), np.cumsum(rng.normal(size=(m, d)), 0)


CASES = [(40, 40, None), (50, 35, None), (30, 45, 3), (45, 30, 4), (20, 20, 0)]


@pytest.mark.parametrize("n, m, radius", CASES)
def test_agrees_with_tslearn(n, m, radius):
    a, b = _pair(n, m, 3, seed=n + m)
    kwargs = {} if radius is None else {"global_constraint": "sakoe_chiba", "sakoe_chiba_radius": radius}
    path_ref, dist_ref = tslearn_dtw_path(a, b, be="numpy", **kwargs)
    path, dist = dtw(a, b, radius=radius)
    assert dist == pytest.approx(dist_ref, abs=1e-6)
    assert path == [tuple(p) for p in path_ref]


def test_analytic_cases():
    x = np.sin(np.linspace(0, 3, 30))
    assert dtw(x, x)[1] == 0.0
    assert dtw(x, x)[0] == [(i, i) for i in range(30)]
    stretched = np.repeat(x, 2)  # the same series at half speed warps to zero distance
    assert dtw(x, stretched, return_path=False) == pytest.approx(0.0, abs=1e-12)
    assert dtw([0.0, 1.0], [0.0, 3.0], return_path=False) == pytest.approx(2.0)


def test_batch_matches_single_calls():
    rng = np.random.default_rng(0)
    A, B = rng.normal(size=(4, 25, 2)), rng.normal(size=(4, 30, 2))
    paths, dists = dtw_batch(A, B, radius=6)
    for k in range(4):
        p, d = dtw(A[k], B[k], radius=6)
        assert p == paths[k] and d == pytest.approx(dists[k], abs=1e-12)


@pytest.mark.parametrize("n, m, radius", CASES)
def test_batch_equals_tslearn_pair_by_pair(n, m, radius):
    """One accumulated-cost buffer serves every pair of a batch: each pair still gets tslearn's path
    and, bit for bit, its distance (the same sums in the same order)."""
    rng = np.random.default_rng(n * m)
    A, B = rng.normal(size=(6, n, 2)).cumsum(1), rng.normal(size=(6, m, 2)).cumsum(1)
    A[3] = A[2][::-1]  # pairs whose paths run far apart in the buffer
    kwargs = {} if radius is None else {"global_constraint": "sakoe_chiba", "sakoe_chiba_radius": radius}
    paths, dists = dtw_batch(A, B, radius=radius)
    assert np.array_equal(dtw_batch(A, B, radius=radius, return_path=False), dists)
    for k in range(6):
        path_ref, dist_ref = tslearn_dtw_path(A[k], B[k], be="numpy", **kwargs)
        assert paths[k] == [tuple(p) for p in path_ref]
        assert dists[k] == dist_ref


def test_alignment_recovers_a_common_timeline():
    t = np.linspace(0, 1, 100)
    ref = np.c_[np.sin(2 * np.pi * t), t]
    demos = []
    for warp in (lambda s: s**1.3, lambda s: s**0.8, lambda s: 0.5 * (s + s**2)):
        s = warp(np.linspace(0, 1, 130))
        demos.append(np.c_[np.sin(2 * np.pi * s), s])
    aligned = align_to_reference(ref, demos, radius=40)
    assert aligned.shape == (3, 100, 2)
    naive = np.stack([d[np.linspace(0, 129, 100).round().astype(int)] for d in demos])  # uniform resampling
    assert np.abs(aligned - ref).max() < 0.1  # within about one sample step of the sparsest warp
    assert np.abs(aligned - ref).mean() < 0.2 * np.abs(naive - ref).mean()


def test_bad_series_are_refused():
    with pytest.raises(ValueError, match="dimensions"):
        dtw(np.zeros((5, 2)), np.zeros((5, 3)))
    with pytest.raises(ValueError, match="a series to align needs at least one sample"):
        dtw(np.zeros((0, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        dtw(np.array([0.0, np.nan]), np.zeros(3))
    with pytest.raises(ValueError, match="radius"):
        dtw(np.zeros(5), np.zeros(5), radius=-1)


@pytest.mark.parametrize("n, m, radius", CASES)
def test_compiled_and_numpy_paths_agree_exactly(n, m, radius):
    from skills.learning import dtw as dtw_module

    if not dtw_module.COMPILED:
        pytest.skip("numba is not installed: only the numpy path exists")
    a, b = _pair(n, m, 2, seed=7 * n + m)
    D_numpy = dtw_module.accumulated_cost(dtw_module.local_cost(a, b), radius)  # whole-row numpy
    D_compiled = dtw_module._accumulated_cost_of_series(a, b, radius)  # band-only costs, compiled
    finite = np.isfinite(D_numpy)
    assert np.array_equal(finite, np.isfinite(D_compiled))
    np.testing.assert_allclose(D_compiled[finite], D_numpy[finite], rtol=1e-12, atol=1e-9)
    assert dtw_module.warping_path(D_numpy, compiled=True) == dtw_module.warping_path(D_numpy, compiled=False)


def test_numpy_fallback_gives_the_compiled_results(monkeypatch):
    from skills.learning import dtw as dtw_module

    if not dtw_module.COMPILED:
        pytest.skip("numba is not installed: only the numpy path exists")
    rng = np.random.default_rng(11)
    A, B = rng.normal(size=(3, 30, 2)).cumsum(1), rng.normal(size=(3, 40, 2)).cumsum(1)
    compiled = [dtw_batch(A, B, radius=r) for r in (None, 5)] + [dtw(A[0], B[0])]
    monkeypatch.setattr(dtw_module, "COMPILED", False)
    fallback = [dtw_batch(A, B, radius=r) for r in (None, 5)] + [dtw(A[0], B[0])]
    for (p_c, d_c), (p_f, d_f) in zip(compiled, fallback, strict=True):
        assert p_c == p_f
        np.testing.assert_allclose(d_f, d_c, rtol=1e-12)
