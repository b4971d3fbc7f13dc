"""Meeting users of gmr, scikit-learn, pbdlib, pyriemann and movement_primitives halfway: query
shapes, EM initialisation and regularisation, the per-frame TP-GMM layout, ambient SPD covariances,
DMP parameter names. Numbers are checked against the reference libraries or analytic answers."""

import warnings

import gmr
import numpy as np
import pytest
from movement_primitives.dmp import DMP as ReferenceDMP
from sklearn.mixture import GaussianMixture

from skills.learning import spd
from skills.learning.dmp import DMP, DMPParams
from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.spd_gmm import ManifoldGMM, ManifoldGMR
from skills.learning.tpgmm import TPGMM, Frame

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    try:
        from pyriemann.geometry.tangentspace import log_map_riemann, upper
    except ImportError:  # older pyriemann
        from pyriemann.utils.tangentspace import log_map_riemann, upper


def _blobs(seed=0, n=300):
    rng = np.random.default_rng(seed)
    centres = np.array([[0.0, 0.0, 0.0], [4.0, 1.0, -2.0], [-3.0, 3.0, 1.0]])
    return np.vstack([rng.multivariate_normal(c, np.diag([0.5, 1.0, 0.3]), size=n) for c in centres])


def _two_input_gmr():
    X = _blobs()
    return GMR(GMM.fit(X, EMParams(3, seed=1)), [0, 1]), X


# ----- GMR query shapes --------------------------------------------------------------------------
def test_predict_one_refuses_a_wrongly_sized_query():
    X = _blobs()
    one = GMR(GMM.fit(X, 3), [0])
    np.testing.assert_array_equal(one.predict_one(np.array([0.3])), one.predict_one(0.3))
    with pytest.raises(ValueError, match="one input: give a scalar"):
        one.predict_one(np.array([0.3, 1.0]))  # used to return the prediction at 0.3 silently
    two, _ = _two_input_gmr()
    with pytest.raises(ValueError, match=r"2 inputs: give one query of shape \(2,\)"):
        two.predict_one(np.array([0.3]))  # used to broadcast
    with pytest.raises(ValueError, match="2 inputs"):
        two.predict_one(np.array([0.3, 1.0, 2.0]))


def test_predict_takes_one_1d_query_of_a_multi_input_model():
    two, X = _two_input_gmr()
    q = np.array([0.4, -0.2])
    np.testing.assert_array_equal(two.predict(q), two.predict(q[None]))
    assert two.predict(q).shape == (1, 1)
    np.testing.assert_allclose(two.predict(q)[0], two.predict_one(q), rtol=1e-12)
    ref = gmr.GMM(3, priors=two.gmm.priors, means=two.gmm.means, covariances=two.gmm.covariances)
    np.testing.assert_allclose(two.predict(q), ref.predict(np.array([0, 1]), q[None]), rtol=1e-10)
    with pytest.raises(ValueError, match=r"shape \(3,\), but this model has 2 inputs"):
        two.predict(np.array([0.4, -0.2, 1.0]))
    one = GMR(two.gmm, [0])
    assert one.predict(np.array([0.1, 0.2, 0.3])).shape == (3, 2)  # 1-D: many scalar queries


# ----- EM: initial parameters, tolerance, regularisation ----------------------------------------
def test_fit_from_given_parameters_matches_scikit_learn_step_for_step():
    X = _blobs(1)
    rng = np.random.default_rng(5)
    means0 = X[rng.choice(len(X), 3, replace=False)]
    covs0 = np.repeat(np.eye(3)[None], 3, 0) * np.array([1.0, 2.0, 0.5])[:, None, None]
    w0 = np.array([0.2, 0.3, 0.5])
    for n_iter in (1, 4):
        ours = GMM.fit(X, EMParams(3, max_iter=n_iter, tol=0.0, reg_covar=1e-3, reg_mode="absolute"),
                       init={"weights": w0, "means": means0, "covariances": covs0})
        sk = GaussianMixture(3, covariance_type="full", max_iter=n_iter, tol=0.0, reg_covar=1e-3,
                             weights_init=w0, means_init=means0, precisions_init=np.linalg.inv(covs0))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # sklearn warns that it did not converge
            sk.fit(X)
        # ours stops before the M-step of its last iteration only on convergence: after n_iter
        # iterations without it, both have applied n_iter E- and M-steps
        assert ours.n_iter_ == n_iter and not ours.converged_
        np.testing.assert_allclose(ours.priors, sk.weights_, rtol=1e-10)
        np.testing.assert_allclose(ours.means, sk.means_, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ours.covariances, sk.covariances_, rtol=1e-9, atol=1e-12)


def _start(X, seed=5):
    rng = np.random.default_rng(seed)
    means0 = X[rng.choice(len(X), 3, replace=False)]
    covs0 = np.repeat(np.eye(3)[None], 3, 0) * np.array([1.0, 2.0, 0.5])[:, None, None]
    return {"weights": np.array([0.2, 0.3, 0.5]), "means": means0, "covariances": covs0}


def _max_abs_diff(model, weights, means, covariances):
    return max(np.abs(model.priors - weights).max(), np.abs(model.means - means).max(),
               np.abs(model.covariances - covariances).max())


@pytest.mark.parametrize("tol", [1e-2, 1e-4, 1e-8])
def test_change_stopping_rule_converges_exactly_like_scikit_learn(tol):
    X = _blobs(1)
    start = _start(X)
    ours = GMM.fit(X, EMParams(3, max_iter=500, tol=tol, reg_covar=1e-6, reg_mode="absolute",
                               stopping="change"), init=start)
    sk = GaussianMixture(3, covariance_type="full", max_iter=500, tol=tol, reg_covar=1e-6,
                         weights_init=start["weights"], means_init=start["means"],
                         precisions_init=np.linalg.inv(start["covariances"])).fit(X)
    assert sk.converged_ and ours.converged_ and ours.n_iter_ == sk.n_iter_ > 2
    assert _max_abs_diff(ours, sk.weights_, sk.means_, sk.covariances_) <= 1e-9
    assert ours.log_likelihood_ == pytest.approx(sk.lower_bound_, abs=1e-12)
    # the default rule stops at the same E-step but keeps the parameters it measured there: those
    # of one M-step fewer
    gain = GMM.fit(X, EMParams(3, max_iter=500, tol=tol, reg_covar=1e-6, reg_mode="absolute"), init=start)
    assert gain.converged_ and gain.n_iter_ == sk.n_iter_
    fewer = GMM.fit(X, EMParams(3, max_iter=sk.n_iter_ - 1, tol=0.0, reg_covar=1e-6, reg_mode="absolute",
                                stopping="change"), init=start)
    assert fewer.n_iter_ == sk.n_iter_ - 1 and not fewer.converged_
    assert _max_abs_diff(gain, fewer.priors, fewer.means, fewer.covariances) == 0.0


def test_fixed_iteration_count_matches_gmr():
    """gmr stops on the change of the responsibilities and adds no regularisation: with R_diff = 0
    it runs n_iter iterations, as ours with stopping="change", tol = 0 and reg_covar = 0."""
    X = _blobs(3)
    start = _start(X, seed=8)
    for n_iter in (1, 10):
        ours = GMM.fit(X, EMParams(3, max_iter=n_iter, tol=0.0, reg_covar=0.0, reg_mode="absolute",
                                   stopping="change"), init=start)
        ref = gmr.GMM(3, priors=start["weights"].copy(), means=start["means"].copy(),
                      covariances=start["covariances"].copy()).from_samples(X, R_diff=0.0, n_iter=n_iter)
        assert ours.n_iter_ == n_iter
        assert _max_abs_diff(ours, ref.priors, ref.means, ref.covariances) <= 1e-9


def test_fit_from_responsibilities_and_from_a_fitted_model():
    X = _blobs(2)
    params = EMParams(3, init="time", seed=0)
    base = GMM.fit(X, params)
    t = X[:, 0]  # the "time" initialisation's hard responsibilities, given explicitly
    edges = np.linspace(t.min(), t.max(), 4)
    labels = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, 2)
    same = GMM.fit(X, params, init=np.eye(3)[labels])
    np.testing.assert_array_equal(same.means, base.means)
    np.testing.assert_array_equal(same.covariances, base.covariances)
    again = GMM.fit(X, params, init=base)  # a converged start: EM stops at once
    assert again.converged_ and again.n_iter_ <= 2
    assert again.log_likelihood_ >= base.log_likelihood_ - 1e-12  # EM never decreases it
    np.testing.assert_allclose(again.means, base.means, atol=1e-3)  # base stopped at tol, not exactly
    with pytest.raises(ValueError, match="init means must be finite with shape"):
        GMM.fit(X, params, init={"means": np.zeros((2, 3))})
    with pytest.raises(ValueError, match="symmetric positive definite"):
        GMM.fit(X, params, init={"means": base.means, "covariances": -base.covariances})
    with pytest.raises(ValueError, match="responsibilities of shape"):
        GMM.fit(X, params, init=np.ones((10, 3)))
    assert GMM.fit(X, 3, init="time").em_params.init == "time"  # a string is still the method


@pytest.mark.parametrize("field,value", [("tol", -np.inf), ("tol", np.nan), ("tol", -1e-3),
                                         ("reg_covar", np.inf), ("reg_covar", -1e-6),
                                         ("reg_covar", np.nan), ("reg_mode", "scaled"),
                                         ("stopping", "sklearn")])
def test_em_parameters_are_validated(field, value):
    with pytest.raises(ValueError, match=field):
        EMParams(3, **{field: value})


def test_absolute_and_relative_regularisation_on_one_component():
    """One component: the covariance is the sample covariance plus the regularisation, exactly."""
    X = _blobs(3) * np.array([1.0, 100.0, 0.01])  # features in very different units
    S = np.cov(X.T, bias=True)
    absolute = GMM.fit(X, EMParams(1, reg_covar=0.5, reg_mode="absolute"))
    np.testing.assert_allclose(absolute.covariances[0], S + 0.5 * np.eye(3), rtol=1e-12)
    relative = GMM.fit(X, EMParams(1, reg_covar=0.5))  # the default: relative to each variance
    np.testing.assert_allclose(relative.covariances[0], S + np.diag((0.5 + 1e-12) * X.var(0)), rtol=1e-12)
    ref = gmr.GMM(1, priors=absolute.priors, means=absolute.means, covariances=absolute.covariances)
    np.testing.assert_allclose(np.log(ref.to_probability_density(X)), absolute.score_samples(X), rtol=1e-10)


# ----- SPD-GMR tolerances ------------------------------------------------------------------------
def _stiffness_model():
    rng = np.random.default_rng(4)
    t = np.tile(np.linspace(0, 1, 80), 2)
    base = np.diag([300.0, 120.0, 500.0])
    Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    K = np.array([spd.expm(np.diag([np.sin(3 * s), np.cos(2 * s), s]) * 0.6) for s in t])
    K = (Q @ np.sqrt(base)) @ K @ (np.sqrt(base) @ Q.T)
    K = spd.exp_map(K, spd.sqrtm(K) @ spd.symmetrise(0.03 * rng.normal(size=K.shape)) @ spd.sqrtm(K))
    return ManifoldGMM.fit(t[:, None], K, EMParams(5, init="time"))


def test_predict_one_tolerance_is_explicit_and_can_match_predict():
    model = _stiffness_model()
    reg = ManifoldGMR(model)
    for t in (0.13, 0.5, 0.91):
        batch = reg.predict(np.array([[t]]))[0]
        assert spd.distance(reg.predict_one(t), batch) < 1e-4  # default tol_one = 1e-3
        assert spd.distance(reg.predict_one(t, tol=reg.tol), batch) < 1e-8
        tight = ManifoldGMR(model, tol_one=1e-9)
        np.testing.assert_array_equal(tight.predict_one(t), reg.predict_one(t, tol=1e-9))
    with pytest.raises(ValueError, match="tol_one must be finite and positive"):
        ManifoldGMR(model, tol_one=-np.inf)


# ----- ambient SPD covariances (pbdlib-style) against pyriemann ---------------------------------
def _pyriemann_to_mandel(n):
    """Permutation from pyriemann's `upper` order (row-wise upper triangle) to ours."""
    rows, cols = spd.mandel_indices(n)
    iu = list(zip(*np.triu_indices(n), strict=True))
    return np.array([iu.index((min(r, c), max(r, c))) for r, c in zip(rows, cols, strict=True)])


def test_normal_and_ambient_coordinates_agree_with_pyriemann():
    rng = np.random.default_rng(6)
    n = 3
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    U = 0.3 * rng.normal(size=(200, spd.mandel_dim(n)))
    Y = spd.exp_coords(M, U)
    perm = _pyriemann_to_mandel(n)
    normal = upper(log_map_riemann(Y, M, C12=False))[:, perm]
    ambient = upper(log_map_riemann(Y, M, C12=True))[:, perm]
    np.testing.assert_allclose(normal, U, atol=1e-10)
    J = spd.normal_to_ambient_map(M)
    np.testing.assert_allclose(ambient, U @ J.T, atol=1e-9)
    np.testing.assert_allclose(spd.ambient_to_normal_map(M) @ J, np.eye(6), atol=1e-12)
    # a covariance maps like the vectors: cov(J u) = J cov(u) J^T
    np.testing.assert_allclose(np.cov(ambient.T), J @ np.cov(U.T) @ J.T, rtol=1e-8, atol=1e-12)


def test_manifold_gmm_round_trips_through_ambient_covariances():
    model = _stiffness_model()
    amb = model.ambient_covariances()
    assert amb.shape == model.covariances.shape
    np.testing.assert_array_equal(amb[:, :1, :1], model.covariances[:, :1, :1])  # input block unchanged
    k = 2  # the output block is J_k C J_k^T at that component's mean, checked against pyriemann
    U = np.random.default_rng(7).multivariate_normal(np.zeros(6), model.covariances[k, 1:, 1:], size=4000)
    Y = spd.exp_coords(model.mu_out[k], U)
    ambient = upper(log_map_riemann(Y, model.mu_out[k], C12=True))[:, _pyriemann_to_mandel(3)]
    J = spd.normal_to_ambient_map(model.mu_out[k])
    np.testing.assert_allclose(np.cov(ambient.T), J @ np.cov(U.T) @ J.T, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(amb[k, 1:, 1:], J @ model.covariances[k, 1:, 1:] @ J.T, rtol=1e-12)
    back = ManifoldGMM.from_ambient(model.priors, model.mu_in, model.mu_out, amb)
    np.testing.assert_allclose(back.covariances, model.covariances, rtol=1e-10, atol=1e-14)
    t = np.array([[0.2], [0.7]])
    np.testing.assert_allclose(ManifoldGMR(back).predict(t), ManifoldGMR(model).predict(t), rtol=1e-9)


# ----- per-frame TP-GMM layout against gmr ------------------------------------------------------
def _tpgmm():
    rng = np.random.default_rng(8)
    demos, frames = [], []
    for _ in range(4):
        t = np.linspace(0, 1, 60)
        a, b = rng.normal(size=2), rng.normal(size=2) + 3.0
        th = rng.uniform(-1, 1)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        x = a + (b - a) * t[:, None] + 0.3 * np.sin(np.pi * t)[:, None] * (R @ [0.0, 1.0])
        demos.append((t, x + 0.01 * rng.normal(size=x.shape)))
        frames.append([Frame(np.eye(2), a), Frame(R, b)])
    return TPGMM.fit(demos, frames, EMParams(4, init="time")), frames


def test_tpgmm_round_trips_through_the_per_frame_layout_and_matches_gmr():
    model, frames = _tpgmm()
    priors, means, covs = model.to_frame_layout()
    assert means.shape == (3, 2, 4) and covs.shape == (3, 3, 2, 4)
    back = TPGMM.from_frame_layout(priors, means, covs)
    np.testing.assert_array_equal(back.gmm.means, model.gmm.means)
    np.testing.assert_array_equal(back.gmm.covariances, model.gmm.covariances)
    t = np.linspace(0, 1, 7)
    mu, S = model.predict(t, frames[1], return_covariance=True)
    mu2, S2 = back.predict(t, frames[1], return_covariance=True)
    np.testing.assert_array_equal(mu, mu2)
    # the same reproduction from gmr's conditional Gaussians, built from the layout alone
    precision_sum, info = np.zeros((len(t), 2, 2)), np.zeros((len(t), 2))
    for j, f in enumerate(frames[1]):
        ref = gmr.GMM(4, priors=priors, means=means[:, j, :].T,
                      covariances=covs[:, :, j, :].transpose(2, 0, 1))
        for n, tn in enumerate(t):
            mvn = ref.condition([0], np.array([tn])).to_mvn()
            m_w, S_w = f.rotation @ mvn.mean + f.origin, f.rotation @ mvn.covariance @ f.rotation.T
            Lam = np.linalg.inv(S_w)
            precision_sum[n] += Lam
            info[n] += Lam @ m_w
    S_ref = np.linalg.inv(precision_sum)
    np.testing.assert_allclose(mu, np.einsum("nij,nj->ni", S_ref, info), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(S, S_ref, rtol=1e-8, atol=1e-14)
    with pytest.raises(ValueError, match=r"means must be \(D, F, K\)"):
        TPGMM.from_frame_layout(priors, means, covs[:, :, :1])


# ----- DMP parameter names -----------------------------------------------------------------------
def test_dmp_parameters_under_movement_primitives_names():
    p = DMPParams.from_movement_primitives(alpha_y=30.0, beta_y=7.5, alpha_z=3.0, n_weights_per_dim=12)
    assert (p.alpha_z, p.beta_z, p.alpha_x, p.n_basis) == (30.0, 7.5, 3.0, 12)
    assert not p.scale_forcing and p.regularisation == 0.0
    with pytest.raises(ValueError, match="movement_primitives' names"):
        DMPParams.from_movement_primitives(beta_z=3.0)
    with pytest.raises(ValueError, match="regularization_coefficient is absolute"):
        DMPParams.from_movement_primitives(regularization_coefficient=0.1)
    T = np.linspace(0, 1.2, 241)
    Y = np.c_[np.sin(2 * T), T**2]
    ours = DMP.fit((T, Y), DMPParams.from_movement_primitives(n_weights_per_dim=20))  # its defaults
    ref = ReferenceDMP(n_dims=2, execution_time=1.2, dt=0.001, n_weights_per_dim=20, int_dt=0.001)
    ref.imitate(T, Y)
    _, y_ref = ref.open_loop(step_function="euler-cython")
    np.testing.assert_allclose(ours.rollout(dt_s=0.001)[1], y_ref, atol=1e-6)
