"""Stable dynamical system (LPV-DS): stability by construction, LASA reproduction."""

import warnings

import numpy as np
import pytest

from executive.bench.learning import evaluate_lasa_shape, lasa_failures, lasa_shape_names, load_lasa
from skills.learning.io import load_model, save_model
from skills.learning.stable_ds import LPVDS, LPVDSParams, arrival_time, box_starts, select_model


def _spiral_demos():
    """Demonstrations that spiral into the origin (velocity not always towards it)."""
    demos = []
    for phase in (0.0, 0.7, 1.9):
        t = np.linspace(0, 4, 400)
        r = 30 * np.exp(-0.8 * t)
        x = np.c_[r * np.cos(2 * t + phase), r * np.sin(2 * t + phase)]
        demos.append((x, np.gradient(x, t, axis=0)))
    return demos


def test_stable_by_construction_from_any_start(tmp_path):
    demos = _spiral_demos()
    model = LPVDS.fit([p for p, _ in demos], [v for _, v in demos], params=LPVDSParams(n_components=5))
    assert np.all(model.lyapunov_rates() < 0)
    assert np.all(np.linalg.eigvalsh(model.P) > 0)
    rng = np.random.default_rng(0)
    starts = rng.uniform(-200, 200, size=(20, 2))  # far outside the demonstrations
    E = starts - model.attractor
    V = model.velocity(starts)
    assert np.all(np.einsum("ni,ij,nj->n", E, model.P, V) < 0)  # dV/dt < 0 everywhere sampled
    traj = model.rollout(starts, dt_s=0.01, tol=0.1, max_time_s=200)
    assert np.all(np.linalg.norm(traj[-1] - model.attractor, axis=1) < 0.1)
    loaded = load_model(save_model(model, tmp_path / "ds"), expected_type="lpv_ds")
    np.testing.assert_allclose(loaded.velocity(starts), V)


def test_bad_input_is_refused():
    x = np.zeros((50, 2))
    with pytest.raises(ValueError, match="same shape"):
        LPVDS.fit(x, np.zeros((40, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        LPVDS.fit(np.full((50, 2), np.nan), x)
    with pytest.raises(ValueError, match="at least"):
        LPVDS.fit(x[:5], x[:5])


def test_lasa_loader_reads_the_bundled_data():
    names = lasa_shape_names()
    assert len(names) == 26 and "Sshape" in names and "Multi_Models_1" not in names
    demos = load_lasa("Angle")
    assert len(demos) == 7
    pos, vel, dt = demos[0]
    assert pos.shape == (1000, 2) and vel.shape == (1000, 2) and dt > 0
    np.testing.assert_allclose(pos[-1], 0.0, atol=1e-9)


@pytest.mark.parametrize("shape", ["Angle", "NShape"])
def test_lasa_shapes_train_1_4_test_5_7(shape):
    """One K and the default margin; NShape's demonstration 7 used to crawl back for 5 T."""
    r = evaluate_lasa_shape(shape, candidates=(8,), margins=(LPVDSParams().margin,))
    print(r)
    assert r["final_distance_max"] < 1.0  # mm
    assert r["direction_error_deg"] < 20
    assert r["dtw_rms"] < 5.0  # mm
    assert r["distance_at_2T"] < 1.0 and r["arrival_T"] < 2.0  # on time from the held-out starts
    assert r["random_distance_at_5T"] < 1.0  # and from random starts in 1.5x the data's box


HARD_LASA_SHAPES = ("Angle", "Leaf_1", "NShape", "RShape", "Sharpc", "Snake", "Trapezoid", "WShape")
"""The shapes that arrived late before the rate margin, or are the slowest or least accurate since."""


@pytest.mark.slow
@pytest.mark.parametrize("shape", HARD_LASA_SHAPES)
def test_hard_lasa_shapes_arrive_on_time(shape):
    """The selection of `hybridtree bench learning --lasa` (which checks all 26 shapes the same way,
    docs/learning.md): every rollout within 1 mm of the target by 2 T from the held-out starts and by
    5 T from random starts in 1.5x the data's box, and no shape metric far off its table entry."""
    r = evaluate_lasa_shape(shape)
    assert not lasa_failures([r])
    assert r["dtw_rms"] < 14.0 and r["direction_error_deg"] < 35  # mm, deg; worst shape Leaf_1: 13.1, 32.7


def _resting_demos():
    """Two reaches in metres that rest at the goal for longer than they move (as recordings do)."""
    s = np.linspace(0, 1, 200)
    p = np.c_[1 - s, 0.2 * np.sin(np.pi * s)]
    p = np.vstack([p, np.repeat(p[-1:], 250, 0)])
    v = np.gradient(p, 0.01, axis=0)
    return [p, p + 0.01], [v, v]


def test_demonstrations_resting_at_the_goal_keep_a_stability_margin():
    positions, velocities = _resting_demos()
    params = LPVDSParams(n_components=6)
    model = LPVDS.fit(positions, velocities, params=params)
    X, V = np.vstack(positions), np.vstack(velocities)
    speed, distance = np.linalg.norm(V, axis=1), np.linalg.norm(X - model.attractor, axis=1)
    assert np.median(speed) == 0  # the median over all samples would give eps = 0
    moving = speed > 0.01 * speed.max()
    rate = np.median(speed[moving]) / np.median(distance[moving])
    c = params.margin * rate
    assert c > 0
    assert model.contraction_rates().max() <= -c * (1 - 1e-9)  # sym(R A R^-1) <= -c I
    Q = np.swapaxes(model.A, 1, 2) @ model.P + model.P @ model.A  # hence A^T P + P A <= -2 c P
    assert np.linalg.eigvalsh(Q + 2 * c * (1 - 1e-9) * model.P).max() <= 1e-12 * np.abs(Q).max()
    traj = model.rollout(positions[0][0], dt_s=0.01, max_time_s=100)
    assert np.linalg.norm(traj[-1] - model.attractor) < model.arrival_tol
    with pytest.raises(ValueError, match="velocities are all zero"):
        LPVDS.fit(positions, [0 * v for v in velocities])


def test_rollout_default_tolerance_follows_the_data_scale(tmp_path):
    """The default arrival tolerance is 1% of the demonstrations' extent: the same in mm and in m."""
    demos = _spiral_demos()
    runs = {}
    for unit, factor in (("mm", 1.0), ("m", 1e-3)):
        pos, vel = [p * factor for p, _ in demos], [v * factor for _, v in demos]
        model = LPVDS.fit(pos, vel, params=LPVDSParams(n_components=5))
        extent = max(np.linalg.norm(p - model.attractor, axis=1).max() for p in pos)
        assert model.arrival_tol == pytest.approx(0.01 * extent, rel=1e-12)
        traj = model.rollout(pos[0][0], dt_s=0.01, max_time_s=100)
        final = np.linalg.norm(traj[-1] - model.attractor)
        assert final < model.arrival_tol and final > 0.5 * model.arrival_tol  # stopped on arrival
        runs[unit] = (len(traj), final / factor)
        explicit = model.rollout(pos[0][0], dt_s=0.01, tol=0.1 * model.arrival_tol, max_time_s=100)
        assert np.linalg.norm(explicit[-1] - model.attractor) < 0.1 * model.arrival_tol
        loaded = load_model(save_model(model, tmp_path / f"ds_{unit}"), expected_type="lpv_ds")
        assert loaded.arrival_tol == model.arrival_tol
        np.testing.assert_array_equal(loaded.rollout(pos[0][0], dt_s=0.01), traj)
    assert runs["m"][0] == runs["mm"][0]  # the same rollout, in other units
    assert runs["m"][1] == pytest.approx(runs["mm"][1], rel=1e-6)
    with pytest.raises(ValueError, match="tol must be positive"):
        model.rollout(pos[0][0], dt_s=0.01, tol=0.0)


def test_a_three_dimensional_fit_runs_its_optimiser_without_warnings():
    s = np.linspace(0, 1, 200)
    p = np.c_[1 - s, 0.2 * np.sin(np.pi * s), 0.1 * s * (1 - s)]
    v = np.gradient(p, 0.01, axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Powell used to warn that it ignores xatol / fatol
        model = LPVDS.fit([p, p + 0.01], [v, v])
    assert np.linalg.norm(model.rollout(p[0], 0.01)[-1] - model.attractor) < 0.05


def _linear_model(rate: float, dim: int = 2) -> LPVDS:
    """One component, A = -rate I, P = I: |x(t)| = exp(-rate t) |x(0)|."""
    from skills.learning.gmm import GMM

    gmm = GMM(np.ones(1), np.zeros((1, dim)), np.eye(dim)[None])
    return LPVDS(gmm, -rate * np.eye(dim)[None], np.eye(dim), np.zeros(dim), arrival_tol=0.1)


def test_rollout_to_a_time_limit_and_the_arrival_time_of_an_analytic_system():
    model = _linear_model(0.5)
    x0 = np.array([[10.0, 0.0], [0.0, 40.0]])
    stopped = model.rollout(x0, dt_s=0.01, max_time_s=30.0)
    timed = model.rollout(x0, dt_s=0.01, max_time_s=30.0, stop_on_arrival=False)
    assert len(timed) == 3001 and len(stopped) < len(timed)
    np.testing.assert_array_equal(stopped, timed[: len(stopped)])  # the same steps
    t = 0.01 * np.arange(len(timed))
    np.testing.assert_allclose(np.linalg.norm(timed, axis=2), np.exp(-0.5 * t)[:, None] * [10.0, 40.0],
                               rtol=1e-8)  # RK4 at dt = 0.01
    arrival = arrival_time(timed, model.attractor, 0.01, radius=1.0)
    np.testing.assert_allclose(arrival, 2 * np.log([10.0, 40.0]), atol=0.011)  # exp(-t/2) d0 = 1
    assert np.isinf(arrival_time(timed[:100], model.attractor, 0.01, radius=1.0)).all()  # not yet
    assert model.contraction_rates() == pytest.approx([-0.5])


def test_rate_margin_guarantees_the_contraction_rate():
    demos = _spiral_demos()
    pos, vel = [p for p, _ in demos], [v for _, v in demos]
    slow = LPVDS.fit(pos, vel, params=LPVDSParams(n_components=5, margin=0.02))
    fast = LPVDS.fit(pos, vel, params=LPVDSParams(n_components=5, margin=0.5))
    assert fast.contraction_rates().max() < 0.5 * slow.contraction_rates().max() < 0
    starts = np.random.default_rng(1).uniform(-100, 100, size=(8, 2))
    c = -fast.contraction_rates().max()
    traj = fast.rollout(starts, dt_s=0.01, max_time_s=5.0, stop_on_arrival=False)
    R = np.linalg.cholesky(fast.P).T
    dP = np.linalg.norm((traj - fast.attractor) @ R.T, axis=2)  # distance in the P-metric
    t = 0.01 * np.arange(len(traj))
    assert np.all(dP <= np.exp(-c * t)[:, None] * dP[0] * (1 + 1e-6))
    with pytest.raises(ValueError, match="margin must be positive"):
        LPVDS.fit(pos, vel, params=LPVDSParams(n_components=5, margin=0.0))


def test_model_selection_prefers_models_that_arrive_on_time():
    demos = _spiral_demos()
    pos, vel = [p[::4] for p, _ in demos], [v[::4] for _, v in demos]
    dt = 4 * 0.01
    model, scores = select_model(pos, vel, dt_s=dt, candidates=(4,), margins=(0.02, 0.5), sample_dt_s=dt)
    assert set(scores) == {(4, 0.02), (4, 0.5)}
    T = dt * (len(pos[0]) - 1)
    for x0 in (np.array([p[0] for p in pos]), box_starts(pos)):
        traj = model.rollout(x0, dt, max_time_s=4.5 * T, stop_on_arrival=False)
        assert np.all(np.linalg.norm(traj[-1] - model.attractor, axis=1) < model.arrival_tol)
