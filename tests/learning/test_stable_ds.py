"""Stable dynamical system (LPV-DS): stability by construction, LASA reproduction."""

import numpy as np
import pytest

from executive.bench.learning import evaluate_lasa_shape, lasa_shape_names, load_lasa
from skills.learning.io import load_model, save_model
from skills.learning.stable_ds import LPVDS, LPVDSParams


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


@pytest.mark.parametrize("shape", ["Angle", "Worm"])
def test_lasa_shapes_train_1_4_test_5_7(shape):
    r = evaluate_lasa_shape(shape, candidates=(8,))
    print(r)
    assert r["final_distance_max"] < 1.0  # mm
    assert r["direction_error_deg"] < 20
    assert r["dtw_rms"] < 5.0  # mm


@pytest.mark.slow
def test_all_26_lasa_shapes_reach_the_target():
    """Fixed K = 8 to keep it short; `hybridtree bench learning --lasa` also chooses K (README table)."""
    results = [evaluate_lasa_shape(name, candidates=(8,)) for name in lasa_shape_names()]
    assert all(r["final_distance_max"] < 1.0 for r in results)
    assert np.mean([r["direction_error_deg"] for r in results]) < 25
