"""Detection on rendered scenes with the shipped calibration file: a vegetable, an empty board,
two objects, an object partly out of view, an unknown object; the detect skill and CLI."""

import json
import math

import numpy as np
import pytest

from executive.blackboard import Blackboard
from perception.boxes import angle_difference_deg
from perception.calibration.file import default_calibration_path, load_calibration
from perception.cutting import cutting_parameters
from perception.detection import UNKNOWN, make_detector
from sim.session import open_session
from skills.base import SkillContext, Status, get_skill

SCENE = "cutting_vegetable"
CAL = load_calibration(default_calibration_path(SCENE))


class FakeClock:
    def now_s(self) -> float:
        return 0.0


def _frame(scene, seed=0, object_name=None):
    """RGB, depth and scene info of one frame (the session is closed again)."""
    s = open_session(scene, seed=seed, object_name=object_name)
    try:
        return s.camera.rgb(), s.camera.depth_m(), s.scene.info
    finally:
        s.close()


def _errors(det, truth, detector):
    spec = detector.cutting.for_class(det.class_name)
    T = np.array([truth.axis_point_m(t) for t in cutting_parameters(spec)])
    X = det.cutting_points_robot_m
    cut = min(np.linalg.norm(X - T, axis=1).max(), np.linalg.norm(X[::-1] - T, axis=1).max())
    centre = np.linalg.norm(det.centre_robot_m[:2] - truth.position_m[:2])
    return 1000 * centre, angle_difference_deg(det.yaw_rad, truth.yaw_rad), 1000 * cut


@pytest.mark.parametrize("kind, seed", [("potato", 3), ("carrot", 5)])
def test_vegetable_class_box_and_cutting_points(kind, seed):
    rgb, depth, info = _frame("cutting_vegetable", seed, kind)
    detector = make_detector(None, CAL)
    ds = detector.detect(rgb, depth)
    assert len(ds) == 1
    d = ds[0]
    assert d.class_name == kind and not d.truncated
    centre_mm, angle_deg, cut_mm = _errors(d, info["vegetable.truth"], detector)
    assert centre_mm < 3.0 and angle_deg < 3.0 and cut_mm < 5.0
    # the cutting pose: blade horizontal and across the object's axis, tool z down
    V = d.cutting_direction
    axis = np.array([math.cos(d.yaw_rad), math.sin(d.yaw_rad), 0.0])
    assert abs(V @ axis) < 1e-9 and np.isclose(np.linalg.norm(V), 1.0) and V[2] == 0.0
    assert np.isclose(np.linalg.norm(d.cutting_quat_wxyz), 1.0)
    # cutting points lie on the top surface, above the board
    assert np.all(d.cutting_points_robot_m[:, 2] > info["board.top_center_m"][2] + 0.01)


def test_empty_board_gives_no_detection_and_the_skill_fails():
    rgb, depth, _ = _frame("cutting_board")
    assert make_detector(None, CAL).detect(rgb, depth) == []
    s = open_session("cutting_board")
    try:
        skill = get_skill("detect")(SkillContext(FakeClock(), Blackboard(), camera=s.camera, scene=SCENE), {})
        skill.initialise()
        assert skill.update() == Status.FAILURE and "nothing detected" in skill.reason
    finally:
        s.close()


def test_two_objects_are_both_detected_and_localised(scene_with):
    scene = scene_with(
        [
            {
                "type": "vegetable",
                "name": "a",
                "kind": "potato",
                "offset_xy_m": [0.06, -0.08],
                "yaw_rad": 0.4,
            },
            {
                "type": "vegetable",
                "name": "b",
                "kind": "cucumber",
                "offset_xy_m": [-0.05, 0.06],
                "yaw_rad": -1.2,
                "cuttable": False,
            },
        ]
    )
    rgb, depth, info = _frame(scene)
    detector = make_detector(None, CAL)
    ds = detector.detect(rgb, depth)
    assert sorted(d.class_name for d in ds) == ["cucumber", "potato"]
    for d in ds:
        truth = info["a.truth"] if d.class_name == "potato" else info["b.truth"]
        centre_mm, angle_deg, cut_mm = _errors(d, truth, detector)
        assert centre_mm < 3.0 and angle_deg < 3.0 and cut_mm < 5.0
    assert ds[0].class_name == "cucumber"  # sorted by size, largest first


def test_object_partly_out_of_view(scene_with):
    # a cucumber lying across the right image border (y = 0.35 .. 0.55 m; the view ends near 0.48 m)
    scene = scene_with(
        [
            {
                "type": "vegetable",
                "kind": "cucumber",
                "offset_xy_m": [0.0, 0.45],
                "yaw_rad": math.pi / 2,
                "cuttable": False,
            }
        ]
    )
    rgb, depth, _ = _frame(scene)
    # default workspace (the board): the object is outside it, nothing is reported
    assert make_detector(None, CAL).detect(rgb, depth) == []
    # a workspace over the table beside the board: the object is seen, but cut by the image border
    wide = make_detector({"workspace": {"x_range_m": [0.2, 0.9], "y_range_m": [0.2, 0.7]}}, CAL)
    ds = wide.detect(rgb, depth)
    assert len(ds) == 1 and ds[0].truncated
    assert ds[0].size_m[0] < 0.19  # the visible part only


def test_object_over_the_board_edge_is_flagged_and_the_skill_refuses_it(scene_with):
    scene = scene_with(
        [
            {
                "type": "vegetable",
                "kind": "carrot",
                "offset_xy_m": [0.0, 0.16],
                "yaw_rad": math.pi / 2,
                "cuttable": False,
            }
        ]
    )
    s = open_session(scene)
    try:
        ds = make_detector(None, CAL).detect(s.camera.rgb(), s.camera.depth_m())
        assert len(ds) == 1 and ds[0].truncated
        bb = Blackboard()
        ctx = SkillContext(FakeClock(), bb, camera=s.camera, scene=SCENE)
        skill = get_skill("detect")(ctx, {"target": "any"})
        skill.initialise()
        assert skill.update() == Status.FAILURE and "partly out of view" in skill.reason
        skill = get_skill("detect")(
            SkillContext(FakeClock(), bb, camera=s.camera, scene=SCENE),
            {"target": "any", "accept_truncated": True, "out": "target"},
        )
        skill.initialise()
        assert skill.update() == Status.SUCCESS and bb.get("target")["truncated"] is True
    finally:
        s.close()


def test_unknown_object_is_reported_as_unknown(scene_with):
    scene = scene_with(
        [
            {
                "type": "box",
                "name": "block",
                "pos_m": [0.5, 0.0, 0.045],
                "size_m": [0.07, 0.05, 0.05],
                "rgba": [0.2, 0.3, 0.8, 1.0],
            }
        ]
    )
    rgb, depth, _ = _frame(scene)
    ds = make_detector(None, CAL).detect(rgb, depth)
    assert len(ds) == 1 and ds[0].class_name == UNKNOWN


def test_detect_skill_writes_the_detection_to_the_blackboard():
    s = open_session("cutting_vegetable", seed=2, object_name="eggplant")
    try:
        bb = Blackboard()
        ctx = SkillContext(FakeClock(), bb, camera=s.camera, scene=SCENE)
        skill = get_skill("detect")(ctx, {"target": "eggplant", "out": "target"})
        skill.initialise()
        assert skill.update() == Status.SUCCESS
        t = bb.get("target")
        assert t["class"] == "eggplant" and len(t["cut_point"]) == 3 and len(t["cut_quat_wxyz"]) == 4
        assert np.allclose(t["cut_pose"]["position_m"], t["cut_point"])
        assert len(t["cutting_points_m"]) == 5 and t["n_detections"] == 1
        truth = s.scene.info["vegetable.truth"]
        assert np.linalg.norm(np.array(t["centre_m"][:2]) - truth.position_m[:2]) < 0.003
        skill = get_skill("detect")(ctx, {"target": "carrot", "out": "other"})
        skill.initialise()
        assert skill.update() == Status.FAILURE and "no carrot" in skill.reason and "eggplant" in skill.reason
        assert bb.get("other") is None
    finally:
        s.close()


def test_detect_command_writes_image_and_json(tmp_path):
    from executive.cli import main

    out = tmp_path / "seen"
    assert main(["detect", "--object", "cucumber", "--seed", "4", "--out", str(out)]) == 0
    doc = json.loads((out / "detections.json").read_text())
    assert [d["class"] for d in doc["detections"]] == ["cucumber"]
    assert (out / "annotated.png").stat().st_size > 1000 and (out / "rgb.png").is_file()
    assert main(["detect", "--calibration", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "x")]) == 1
    assert not (tmp_path / "x").exists()
