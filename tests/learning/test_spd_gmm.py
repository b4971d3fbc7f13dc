"""GMM/GMR with an SPD output: Euclidean equivalence, a stiffness profile, the single-query path."""

import numpy as np
import pytest

from skills.learning import spd
from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.manifolds import EuclideanSpace
from skills.learning.spd_gmm import ManifoldGMM, ManifoldGMR


def stiffness_profile(t):
    """Time-varying 3x3 stiffness (N/m): rotating principal axes and changing eigenvalues."""
    ang = 1.2 * np.sin(2 * np.pi * t)
    c, s, z, o = np.cos(ang), np.sin(ang), np.zeros_like(t), np.ones_like(t)
    R = np.array([[c, -s, z], [s, c, z], [z, z, o]]).transpose(2, 0, 1)
    eig = np.stack([300 + 250 * np.sin(np.pi * t), 80 + 60 * np.cos(3 * t), 500 + 0 * t], -1)
    return R @ (eig[..., None] * np.swapaxes(R, 1, 2))


def _demos(n_demos=4, n=120, seed=0):
    rng = np.random.default_rng(seed)
    t = np.tile(np.linspace(0, 1, n), n_demos)
    K = stiffness_profile(t)
    half = spd.sqrtm(K)
    K = spd.exp_map(K, half @ spd.symmetrise(0.05 * rng.normal(size=K.shape)) @ half)
    return t, K


@pytest.fixture(scope="module")
def fitted():
    t, K = _demos()
    return ManifoldGMM.fit(t[:, None], K, EMParams(6, init="time")), t, K


def test_manifold_gmr_with_euclidean_output_equals_plain_gmr():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 1, 400)
    Y = np.c_[np.sin(5 * t), t**2] + 0.02 * rng.normal(size=(400, 2))
    params = EMParams(5, init="time")
    manifold = ManifoldGMM.fit(t[:, None], Y, params, space=EuclideanSpace(2))
    plain = GMM.fit(np.c_[t, Y], params)
    np.testing.assert_allclose(manifold.mu_out, plain.means[:, 1:], atol=1e-8)
    q = np.linspace(-0.1, 1.1, 37)[:, None]
    m1, c1 = ManifoldGMR(manifold).predict(q, return_covariance=True)
    m2, c2 = GMR(plain, [0]).predict(q, return_covariance=True)
    np.testing.assert_allclose(m1, m2, atol=1e-8)
    np.testing.assert_allclose(c1, c2, atol=1e-8)


def test_spd_gmr_reproduces_stiffness_better_than_euclidean_gmr(fitted):
    model, t, K = fitted
    tq = np.linspace(0, 1, 101)
    true = stiffness_profile(tq)
    K_spd, cov = ManifoldGMR(model).predict(tq[:, None], return_covariance=True)
    assert np.linalg.eigvalsh(K_spd).min() > 0
    assert np.linalg.eigvalsh(cov).min() > 0
    err_spd = spd.distance(true, K_spd).mean()
    euclid = GMR(GMM.fit(np.c_[t, spd.mandel(K)], EMParams(6, init="time")), [0])
    K_euc = spd.unmandel(euclid.predict(tq[:, None]))
    w_euc = np.linalg.eigvalsh(K_euc)
    # Euclidean GMR on the entries may leave the cone; its error is infinite there, so compare where SPD
    ok = w_euc.min(1) > 0
    err_euc = spd.distance(true[ok], K_euc[ok]).mean()
    err_spd_ok = spd.distance(true[ok], K_spd[ok]).mean()
    print(f"affine-invariant error: SPD-GMR {err_spd:.4f} (all points), {err_spd_ok:.4f} vs Euclidean GMR "
          f"{err_euc:.4f} where Euclidean outputs are SPD ({(~ok).sum()} of {ok.size} are not)")
    assert err_spd < 0.25
    assert err_spd_ok < err_euc


def test_single_query_path_matches_batch(fitted):
    model = fitted[0]
    reg = ManifoldGMR(model)
    for t in (0.0, 0.37, 0.81, 1.3):
        ref = reg.predict(np.array([[t]]))[0]
        assert np.linalg.eigvalsh(ref).min() > 0
        assert spd.distance(reg.predict_one(t, tol=1e-10), ref) < 1e-8
        fast = reg.predict_one(t)  # default tolerance: within about 0.05 * 1e-3 of the fixed point
        assert spd.distance(fast, ref) < 1e-4


def test_save_and_load(fitted, tmp_path):
    from skills.learning.io import load_model, save_model
    model = fitted[0]
    loaded = load_model(save_model(model, tmp_path / "k"), expected_type="spd_gmm")
    q = np.array([[0.2], [0.7]])
    np.testing.assert_allclose(ManifoldGMR(loaded).predict(q), ManifoldGMR(model).predict(q))


def test_bad_spd_training_data_is_refused():
    t = np.linspace(0, 1, 50)
    K = np.tile(np.eye(3), (50, 1, 1))
    with pytest.raises(ValueError, match="positive definite"):
        ManifoldGMM.fit(t[:, None], K * np.array([1.0, 1.0, -1.0]), 2)
    with pytest.raises(ValueError, match="samples but outputs"):
        ManifoldGMM.fit(t[:, None], K[:40], 2)
    K_nan = K.copy()
    K_nan[3, 0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        ManifoldGMM.fit(t[:, None], K_nan, 2)


def test_compiled_single_query_matches_the_numpy_single_query(fitted, monkeypatch):
    from skills.learning import spd_gmm

    if spd_gmm._predict_one_compiled is None:
        pytest.skip("numba is not installed: only the numpy path exists")
    reg = ManifoldGMR(fitted[0])
    queries = (0.0, 0.2, 0.37, 0.81, 1.0, 1.3)
    compiled = [reg.predict_one(t, tol=1e-10) for t in queries]
    monkeypatch.setattr(spd_gmm, "_predict_one_compiled", None)
    for t, X in zip(queries, compiled, strict=True):
        assert spd.distance(X, reg.predict_one(t, tol=1e-10)) < 1e-8


def _rotating_profile_model():
    """SPD-GMM of a stiffness whose axes rotate and whose eigenvalues grow over t in [0, 1]."""
    t = np.linspace(0, 1, 100)
    c, s, z, o = np.cos(2 * t), np.sin(2 * t), 0 * t, 1 + 0 * t
    R = np.array([[c, -s, z], [s, c, z], [z, z, o]]).transpose(2, 0, 1)
    eig = np.c_[800 * (1 + t), 300 + 100 * t, 50 + 100 * t**2]
    K = R @ (eig[..., None] * np.swapaxes(R, 1, 2))
    return ManifoldGMR(ManifoldGMM.fit(t, K, EMParams(5, init="time")))


def test_far_extrapolation_falls_back_to_an_spd_frechet_mean(monkeypatch):
    """Far outside [0, 1] the component predictions reach condition numbers of 1e10-1e16: the
    fallback bounds them and stays SPD, finite and continuous with the in-range output."""
    from skills.learning import spd_gmm

    reg = _rotating_profile_model()
    X = reg.predict(np.array([[5.0], [10.0], [-5.0]]))
    assert reg.fallback_count_ == 3
    assert np.isfinite(X).all() and np.linalg.eigvalsh(X).min() > 0
    for t, ref in zip((5.0, 10.0), X, strict=False):
        fast = reg.predict_one(t)
        assert np.isfinite(fast).all() and spd.distance(fast, ref) < 1e-6
    monkeypatch.setattr(spd_gmm, "_predict_one_compiled", None)
    assert spd.distance(reg.predict_one(10.0), X[1]) < 1e-6
    # continuous across the switch from the iteration to the fallback and across the eigenvalue bound
    q = np.linspace(0.5, 8.0, 751)[:, None]
    path = reg.predict(q)
    steps = spd.distance(path[1:], path[:-1])
    assert 0 < reg.fallback_count_ < len(q)
    assert steps.max() < 1.5 * np.median(steps)
    _, cov = reg.predict(np.array([[10.0]]), return_covariance=True)
    assert np.isfinite(cov).all()
    with pytest.raises(ValueError, match="so far outside the training inputs"):
        reg.predict(np.array([[1e3]]))  # the extrapolated stiffness overflows


def test_frechet_fallback_matches_pyriemann_and_bounds_the_condition():
    from pyriemann.geometry.mean import mean_riemann
    from scipy.linalg import expm, sqrtm

    reg = _rotating_profile_model()
    h = np.array([0.1, 0.2, 0.3, 0.15, 0.25])  # mixed weights: a real Karcher mean
    for t in (2.0, 10.0):
        shift = reg.gain[:, :, 0] * (t - reg.model.mu_in)
        X = reg._frechet_fallback(h, shift, t)
        w = np.linalg.eigvalsh(X)
        assert np.isfinite(X).all() and w[0] > 0
        if t == 2.0:  # condition numbers below 1e6: the plain weighted Frechet mean
            Y = []
            for M, u in zip(reg.model.mu_out, shift, strict=True):
                S = np.real(sqrtm(M))
                Y.append(S @ expm(spd.unmandel(u)) @ S)
            Y = np.array(Y)
            assert (np.linalg.cond(Y) < 1e6).all()
            assert spd.distance(X, mean_riemann(Y, sample_weight=h, tol=1e-12, maxiter=200)) < 1e-6
        else:  # predictions of condition 1e12-1e16, each bounded to 1e6 before averaging
            assert w[-1] / w[0] < 1e7


def test_m_step_residuals_are_the_tangent_residuals_of_its_parameters(fitted):
    """EM's E-step reuses the residuals its M-step computed; they must be what it would recompute."""
    from skills.learning.gmm import regularisation
    from skills.learning.spd_gmm import _m_step

    model, t, K = fitted
    T = t[:, None]
    resp = np.exp(model._e_step(T, K)[0])
    reg = regularisation(np.hstack([T, model.space.to_coords_world(K)]), model.em_params)
    step = _m_step(model.space, T, K, resp, reg, 1, _m_step(model.space, T, K, resp, reg, 1))
    again = ManifoldGMM(model.space, *step.parameters)
    assert again.tangent_residuals(T, K).tobytes() == step.residuals.tobytes()
    assert (again.component_log_densities(T, K, step.residuals).tobytes()
            == again.component_log_densities(T, K).tobytes())
