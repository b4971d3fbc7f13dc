"""Synthetic cutting demonstrations (sim.tasks.cutting.demonstrator) and the committed data set."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tasks.cutting.demonstrator import STYLES, generate_demonstration, main, min_jerk
from skills.cutting.training import DEFAULT_DATA_DIR as DATA_DIR
from skills.learning.demonstration import load_demonstration, load_demonstrations


@pytest.fixture(scope="module")
def committed():
    return load_demonstrations(DATA_DIR)


def test_committed_set_has_four_demonstrations_per_vegetable_in_its_style(committed):
    counts = {}
    for d in committed:
        assert d.meta["task"] == "cutting" and d.meta["source"] == "synthetic"
        assert d.meta["style"] == STYLES[d.meta["object"]]
        counts[d.meta["object"]] = counts.get(d.meta["object"], 0) + 1
    assert counts == {"potato": 4, "cucumber": 4, "carrot": 4, "eggplant": 4}
    total_bytes = sum(p.stat().st_size for p in DATA_DIR.glob("*.npz"))
    assert total_bytes < 3_000_000


def test_committed_data_is_what_the_generator_makes():
    fresh = generate_demonstration("carrot", 2, seed=0)
    stored = load_demonstration(DATA_DIR / "carrot_saw_2.npz")
    for key in ("t", "x", "q"):  # kinematics: plain numpy from the seed
        np.testing.assert_allclose(getattr(fresh, key), getattr(stored, key), rtol=1e-12, atol=1e-12)
    for key in ("K", "F"):  # from the compiled cutting model: allow for another CPU's rounding
        np.testing.assert_allclose(getattr(fresh, key), getattr(stored, key), rtol=1e-6, atol=1e-6)
    assert fresh.meta["cut_point_m"] == pytest.approx(stored.meta["cut_point_m"])


def test_other_seed_gives_other_demonstrations():
    a = load_demonstration(DATA_DIR / "cucumber_slice_0.npz")
    b = generate_demonstration("cucumber", 0, seed=1)
    assert np.linalg.norm(a.x[0] - b.x[0]) > 1e-3


def test_every_demonstration_cuts_through_and_presses_on_the_board(committed):
    for d in committed:
        assert d.meta["cut_through"], d.meta
        dwell = (d.t > d.meta["cut_through_time_s"]) & (d.x[:, 2] < d.frames["end"].translation[2] + 1e-4)
        assert dwell.sum() >= 5
        assert np.median(d.F[dwell, 2]) > 2.0  # board reaction of the hand's impedance
        F = np.linalg.norm(d.F, axis=1)
        assert 2.0 < F.max() < 60.0
        # the blade ends on the board at the end point, below the cutting point
        assert d.x[:, 2].min() == pytest.approx(d.frames["end"].translation[2], abs=1e-9)


def test_phases_cover_the_demonstration_in_order(committed):
    for d in committed:
        phases = d.meta["phases_s"]
        order = sorted(phases, key=lambda k: phases[k][0])
        assert order == ["approach", "touch_down", "strokes", "board", "lift"]
        bounds = np.array([phases[k] for k in order])
        assert bounds[0, 0] == 0.0 and bounds[-1, 1] == pytest.approx(d.t[-1], abs=0.011)
        assert np.all(bounds[1:, 0] == bounds[:-1, 1]) and np.all(bounds[:, 1] > bounds[:, 0])
        assert phases["strokes"][0] < d.meta["cut_through_time_s"] <= phases["board"][1]


def test_human_variability_between_demonstrations(committed):
    for veg in STYLES:
        ds = [d for d in committed if d.meta["object"] == veg]
        starts = np.array([d.x[0] for d in ds])
        ends = np.array([d.frames["end"].translation for d in ds])
        durations = np.array([d.duration_s for d in ds])
        lengths = np.array([d.meta["stroke_length_m"] for d in ds])
        assert starts.std(axis=0).max() > 0.005
        assert ends[:, :2].std(axis=0).max() > 0.003
        assert durations.std() > 0.1
        assert lengths.std() > 0.001


def test_stiffness_is_spd_anisotropic_and_aligned_with_the_cut(committed):
    for d in committed:
        R = d.frames["end"].rotation  # x along the blade edge, y across the cut, z vertical
        K_cut = np.einsum("ji,njk,kl->nil", R, d.K, R)
        off = K_cut - np.einsum("nii->ni", K_cut)[:, :, None] * np.eye(3)
        assert np.abs(off).max() < 1e-6 * np.abs(K_cut).max()
        eig = np.einsum("nii->ni", K_cut)
        assert eig.min() > 50.0
        ratio = eig.max(axis=1) / eig.min(axis=1)
        assert ratio.min() > 1.3
        # stiffer while cutting than during the approach (co-contraction under load)
        cutting = (d.t > 0.6 * d.meta["cut_through_time_s"]) & (d.t < d.meta["cut_through_time_s"])
        trace = np.trace(d.K, axis1=1, axis2=2)
        assert trace[cutting].mean() > 1.5 * trace[:20].mean()


def test_orientation_keeps_the_blade_vertical_and_along_the_edge(committed):
    d = committed[0]
    w, x, y, z = d.q.T
    tool_z = np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    assert np.all(tool_z[:, 2] < -0.99)


def test_minimum_jerk_profile():
    s = np.linspace(0.0, 1.0, 101)
    p = min_jerk(s)
    assert p[0] == 0.0 and p[-1] == 1.0 and p[50] == pytest.approx(0.5)
    v = np.gradient(p, s)
    assert abs(v[0]) < 1e-2 and abs(v[-1]) < 1e-2 and v.max() == pytest.approx(1.875, rel=1e-2)


def test_command_line_writes_the_requested_demonstrations(tmp_path, capsys):
    assert main(["--seed", "5", "--out", str(tmp_path), "--objects", "cucumber", "--demos", "1"]) == 0
    files = sorted(p.name for p in tmp_path.glob("*.npz"))
    assert files == ["cucumber_slice_0.npz"]
    assert load_demonstration(tmp_path / files[0]).meta["seed"] == 5
    with pytest.raises(SystemExit):
        main(["--objects", "zucchini", "--out", str(tmp_path)])
