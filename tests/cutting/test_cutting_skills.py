"""Cutting skills' parts: training command, profile reproduction, cut-through recognition, frames."""

import numpy as np
import pytest

from executive.cli import main
from skills.cutting.cut_through import CutThroughDetector, CutThroughParams, board_height_m
from skills.cutting.frames import TOOL_FROM_CUT, cut_rotation
from skills.cutting.landing import LandingLimit, LandingParams
from skills.cutting.profile import CuttingModel, CuttingProfile, reproduce
from skills.cutting.training import groups
from skills.learning.io import load_model


def test_train_writes_loadable_models(tmp_path, capsys):
    assert main(["train", "cutting", "--vegetables", "carrot", "--no-eval", "--out", str(tmp_path)]) == 0
    position = load_model(tmp_path / "carrot_saw_position.npz", "tpgmm")
    stiffness = load_model(tmp_path / "carrot_saw_stiffness.npz", "tp_spd_gmm")
    assert position.gmm.n_components == 4 and position.n_frames == 2
    assert stiffness.n_frames == 1 and stiffness.frame_models[0].n_components == 6


def test_train_rejects_unknown_vegetable(capsys):
    assert main(["train", "cutting", "--vegetables", "onion", "--no-eval"]) == 1
    assert "unknown vegetable" in capsys.readouterr().err


def test_groups_pool_each_style():
    g = groups()
    assert g["slice"] == [("potato", "slice"), ("cucumber", "slice")]
    assert g["saw"] == [("carrot", "saw"), ("eggplant", "saw")]


def test_cut_rotation_points_the_tip_away_and_keeps_z_up():
    R = cut_rotation(np.array([-0.9, 0.1, 0.3]))
    assert R[0, 0] > 0 and np.allclose(R[:, 2], [0, 0, 1])
    assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose((R @ TOOL_FROM_CUT)[:, 2], [0, 0, -1])  # knife z points down
    with pytest.raises(ValueError, match="horizontal"):
        cut_rotation(np.array([0.0, 0.0, 1.0]))


def _shipped_model(name):
    from executive.execute import model_loader

    return CuttingModel.load(model_loader(), name)


def test_reproduced_profile_ends_at_the_detected_point_and_is_spd():
    model = _shipped_model("cutting/carrot_saw")
    R = cut_rotation(np.array([1.0, 0.1, 0.0]))
    end = np.array([0.5, -0.03, 0.02])
    start = end + np.array([-0.11, 0.0, 0.16])
    prof = reproduce(model, start, end, R, np.eye(3))
    np.testing.assert_allclose(prof.x[0], start, atol=1e-12)  # starts at the tool, at rest
    assert np.linalg.norm(prof.v[0]) < 0.01
    assert np.abs(np.diff(prof.v[:60], axis=0)).max() / 0.01 < 2.0  # no acceleration spike (m/s^2)
    assert np.linalg.norm(prof.x[-1, :2] - end[:2]) < 0.03  # the lowest point lies over the cut
    assert prof.x[-1, 2] < end[2] + 0.01
    assert np.linalg.eigvalsh(prof.K).min() > 0
    x, v, K = prof.at(prof.duration_s + 1.0)  # clamped beyond the end
    assert np.allclose(x, prof.x[-1]) and np.allclose(K, prof.K[-1])


def _interpolated_with_numpy(prof: CuttingProfile, t_s: float):
    """The profile's interpolation written with numpy's search and array arithmetic (the reference)."""
    t = prof.t
    s = min(max(t_s, float(t[0])), float(t[-1]))
    i = min(int(np.searchsorted(t, s, side="right")) - 1, t.size - 2)
    a = (s - t[i]) / (t[i + 1] - t[i])
    return tuple((1.0 - a) * rows[i] + a * rows[i + 1] for rows in (prof.x, prof.v, prof.K))


def test_profile_interpolation_equals_numpys_bit_for_bit():
    """The compiled `CuttingProfile.at` gives numpy's numbers exactly: inside intervals, on grid
    points, clamped beyond either end, on grids of two points or uneven spacing."""
    rng = np.random.default_rng(5)
    for _ in range(60):
        n = int(rng.integers(2, 120))
        t = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-4, 0.02, n - 1))])
        prof = CuttingProfile(t, rng.normal(size=(n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3, 3)))
        for t_s in [*rng.uniform(-0.2, t[-1] + 0.2, 20), *t, -1.0, 1e9]:
            for got, want in zip(prof.at(t_s), _interpolated_with_numpy(prof, t_s), strict=True):
                assert got.shape == want.shape and got.tobytes() == want.tobytes(), t_s


def test_stiffness_rotates_with_the_camera_frame():
    """Eq. 21: a rotated camera frame rotates the reproduced stiffness, K -> R K R^T."""
    model = _shipped_model("cutting/potato_slice")
    t = np.array([1.0, 3.0])
    a = 0.4
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1.0]])
    K0 = model.stiffness.predict(t, [np.eye(3)])
    K1 = model.stiffness.predict(t, [Rz])
    assert np.allclose(K1, Rz @ K0 @ Rz.T, rtol=1e-6, atol=1e-6)


def test_cut_through_needs_board_height_force_and_stop_for_the_dwell():
    det = CutThroughDetector(CutThroughParams(tolerance_m=0.0015, force_min_N=3.0, dwell_s=0.1))
    board = 0.02
    assert not det.update(0.0, board + 0.02, board, 15.0, 0.0)  # in the material
    assert not det.update(0.01, board + 0.001, board, 1.0, 0.0)  # at the board, no force
    assert not det.update(0.02, board + 0.001, board, 6.0, -0.05)  # still falling
    assert not det.update(0.03, board + 0.001, board, 6.0, 0.0)  # signature starts
    assert not det.update(0.10, board + 0.001, board, 6.0, 0.0)
    assert det.update(0.13, board + 0.001, board, 6.0, 0.0)  # lasted 0.1 s
    assert "above the board" in det.last


def test_landing_limit_slows_the_last_centimetre_and_bounds_the_depth():
    board, dt = 0.02, 0.01
    limit = LandingLimit(board, LandingParams(height_m=0.01, speed_m_s=0.03, press_depth_m=0.015))
    t = np.arange(0.0, 2.0, dt)
    z_profile = 0.08 - 0.1 * t  # sinks at 100 mm/s, through the board and on below it
    out = [limit(ti, np.array([0.5, 0.0, zi]), np.array([0.0, 0.0, -0.1]))
           for ti, zi in zip(t, z_profile, strict=True)]
    z = np.array([x[2] for x, _ in out])
    vz = np.array([v[2] for _, v in out])
    above = z_profile >= board + 0.01
    np.testing.assert_array_equal(z[above], z_profile[above])  # untouched above the landing height
    assert np.all(vz[above] == -0.1)
    near = ~above
    assert np.diff(z[near]).min() >= -0.03 * dt - 1e-12  # at most 30 mm/s from there on
    assert np.all(vz[near] >= -0.03)
    assert np.isclose(z.min(), board - 0.015) and vz[-1] == 0.0  # stops 15 mm below the board
    assert np.all(np.diff(z) <= 1e-12)  # never rises


def test_landing_limit_passes_a_slow_reference_unchanged():
    limit = LandingLimit(0.02)
    for i, zi in enumerate(np.linspace(0.04, 0.025, 50)):  # sinks at 10 mm/s, above the floor
        x, v = limit(0.03 * i, np.array([0.0, 0.0, zi]), np.array([0.0, 0.0, -0.01]))
        assert x[2] == zi and v[2] == -0.01


def test_board_height_from_the_detection():
    assert board_height_m({"centre_m": [0.5, 0.0, 0.02]}) == 0.02
    with pytest.raises(ValueError, match="centre_m"):
        board_height_m({"class": "carrot"})


def test_material_variant_is_its_base_with_changes():
    from sim.tasks.cutting.materials import material, variant_base, variant_names

    assert "carrot_woody" in variant_names() and variant_base("carrot_woody") == "carrot"
    assert variant_base("carrot") is None
    woody, fresh = material("carrot_woody"), material("carrot")
    assert woody.name == "carrot_woody" and woody.shape == fresh.shape
    assert woody.core.toughness_J_m2 > fresh.core.toughness_J_m2
    assert woody.face_pressure_Pa > fresh.face_pressure_Pa
    assert woody.toughness_J_m2 == fresh.toughness_J_m2  # unchanged fields come from the base
    with pytest.raises(ValueError, match="carrot_woody"):
        material("onion")  # the error lists the variants too


def test_cut_through_and_torque_conditions_validate_their_bodies(tmp_path):
    from executive.errors import ValidationError
    from executive.loader import load_tree

    tree = tmp_path / "bad.yaml"
    tree.write_text(
        "root:\n"
        "  monitor:\n"
        "    abort_if: [{torque_above: -1}]\n"
        "    succeed_if: [{cut_through: {tolerance_mm: 1}}]\n"
        "    child: succeed\n"
    )
    with pytest.raises(ValidationError) as err:
        load_tree(tree)
    text = str(err.value)
    assert "unknown parameter 'tolerance_mm' in condition 'cut_through'" in text
    assert ("parameter 'threshold_Nm' of condition 'torque_above' = -1 N m is below the minimum 0.01 N m"
            in text)


def _model_file(path):
    with np.load(path) as f:
        return {k: f[k] for k in f.files if k != "header"}


def _em_defaults(header):
    """The header with every EM block's `stopping` filled in: the committed files predate that
    field (EMParams.stopping, default "gain", the rule they were trained with)."""
    for part in (header.get("parameters", {}), *header.get("parameters", {}).values()):
        if isinstance(part, dict) and isinstance(part.get("em"), dict):
            part["em"].setdefault("stopping", "gain")
    return header


def test_train_writes_the_committed_models_the_same_for_any_number_of_workers(tmp_path):
    from skills.learning.io import read_header
    from skills.model_store import model_store

    committed = model_store().folders["cutting"]
    one, two = tmp_path / "one", tmp_path / "two"
    assert main(["train", "cutting", "--vegetables", "carrot", "--no-eval", "--workers", "1",
                 "--out", str(one)]) == 0
    assert main(["train", "cutting", "--vegetables", "carrot,eggplant", "--no-eval", "--workers", "2",
                 "--out", str(two)]) == 0
    for name in ("carrot_saw_position", "carrot_saw_stiffness"):  # forked workers: the same bits
        assert (one / f"{name}.npz").read_bytes() == (two / f"{name}.npz").read_bytes()
    for name in ("carrot_saw", "eggplant_saw"):
        for part in ("position", "stiffness"):
            ours, theirs = two / f"{name}_{part}.npz", committed / f"{name}_{part}.npz"
            assert _em_defaults(read_header(ours)) == _em_defaults(read_header(theirs))
            new, old = _model_file(ours), _model_file(theirs)
            assert new.keys() == old.keys()
            for key, value in new.items():
                # equal to rounding: the fits' small products go through numpy's BLAS, whose kernel
                # depends on the CPU (on the machine that trained them: position bit for bit,
                # stiffness within 3e-14 of each array's largest entry)
                assert np.abs(value - old[key]).max() <= 1e-12 * np.abs(old[key]).max(), key
