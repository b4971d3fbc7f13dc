"""End-to-end perception in simulation: calibration with the controller, and the 40-scene evaluation."""

import numpy as np
import pytest

pytestmark = pytest.mark.slow


def test_calibration_in_simulation_recovers_the_camera(tmp_path):
    from executive.cli import main
    from executive.commands.calibrate import calibrate_session, pose_error
    from perception.calibration.file import load_calibration
    from sim.session import open_session

    s = open_session("cutting_vegetable", controller={"mode": "cartesian"})
    try:
        cal, res = calibrate_session(s)
        truth = s.camera.extrinsics()
    finally:
        s.close()
    dp_mm, dr_deg = pose_error(cal.T_robot_camera, truth)
    assert res.n_views >= 12
    assert res.residual_rms_mm < 2.0 and res.reprojection_rms_px < 1.0
    assert dp_mm < 2.0 and dr_deg < 0.5
    out = tmp_path / "cal.yaml"
    assert main(["calibrate", "--quiet", "--out", str(out)]) == 0
    assert np.allclose(load_calibration(out).T_robot_camera, cal.T_robot_camera, atol=1e-6)


def test_forty_scenes_meet_the_acceptance_numbers():
    from perception.calibration.file import default_calibration_path, load_calibration
    from perception.detection import make_detector
    from sim.tasks.cutting.perception_bench import KINDS, evaluate_scene

    det = make_detector(None, load_calibration(default_calibration_path("cutting_vegetable")))
    rows = [evaluate_scene(det, kind, seed) for kind in KINDS for seed in range(10)]
    assert all(r["class"] == r["kind"] for r in rows)
    assert max(r["centre_error_mm"] for r in rows) < 3.0
    assert max(r["angle_error_deg"] for r in rows) < 3.0
    assert max(r["cut_point_error_mm"] for r in rows) < 5.0


def test_tree_detects_then_approaches_the_cut_point(tmp_path):
    """detect -> approach above `target.cut_point` with `target.cut_quat_wxyz`, run by `hybridtree run`."""
    import json

    from executive.cli import main
    from sim.session import open_session

    tree = tmp_path / "look.yaml"
    tree.write_text(
        "name: look\nscene: cutting_vegetable\ntick_hz: 100\nmax_time_s: 20\ncontroller: {mode: cartesian}\n"
        "root:\n  sequence:\n    children:\n      - detect: {target: any, out: target}\n"
        "      - approach: {to: target.cut_point, offset: [0.0, 0.0, 0.05],\n"
        "                   orientation: target.cut_quat_wxyz}\n"
    )
    (tmp_path / "objects").mkdir()
    (tmp_path / "objects" / "carrot.yaml").write_text("{}\n")
    out = tmp_path / "run"
    assert main(["run", str(tree), "--object", "carrot", "--seed", "2", "--out", str(out), "--quiet"]) == 0
    assert json.loads((out / "report.json").read_text())["status"] == "SUCCESS"
    s = open_session("cutting_vegetable", seed=2, object_name="carrot")
    truth = s.scene.info["vegetable.truth"]
    s.close()
    x_end = np.load(out / "timeseries.npz")["x"][-1]
    assert np.linalg.norm(x_end - (truth.axis_point_m(0.5) + [0.0, 0.0, 0.05])) < 0.005
