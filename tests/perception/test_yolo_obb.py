"""The YOLO-OBB ONNX path: a tiny ONNX graph built here (no downloaded weights) whose output encodes
known oriented boxes in the YOLOv8-OBB layout, run through cv2.dnn by `YoloObbDetector`."""

import math

import cv2
import numpy as np
import onnx
import pytest
from onnx import TensorProto, helper, numpy_helper

from perception.boxes import OrientedBox, angle_difference_deg
from perception.calibration.file import CameraCalibration
from perception.camera import CameraIntrinsics
from perception.cutting import box_vertices
from perception.detection import make_detector
from perception.detection.yolo_obb import YoloObbDetector, decode_obb_output, letterbox
from perception.transforms import make_T

S = 64  # network input size
CLASSES = ["potato", "carrot"]


def _onnx_model(path, raw: np.ndarray) -> None:
    """images (1 x 3 x S x S) -> raw output: 0 * mean(images) + constant, so the graph uses its input."""
    const = numpy_helper.from_array(raw.astype(np.float32), name="raw")
    zero = numpy_helper.from_array(np.zeros(1, np.float32), name="zero")
    nodes = [
        helper.make_node("ReduceMean", ["images"], ["m"], keepdims=1),
        helper.make_node("Mul", ["m", "zero"], ["m0"]),
        helper.make_node("Reshape", ["m0", "shape"], ["m1"]),
        helper.make_node("Add", ["raw", "m1"], ["output0"]),
    ]
    shape = numpy_helper.from_array(np.array([1, 1, 1], np.int64), name="shape")
    graph = helper.make_graph(
        nodes,
        "obb_stub",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, S, S])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, list(raw.shape))],
        initializer=[const, zero, shape],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))


def _candidates():
    # rows: cx, cy, w, h (network input pixels), score potato, score carrot, angle (rad)
    return np.array(
        [
            [20.0, 30.0, 24.0, 10.0, 0.90, 0.05, 0.3],  # A: potato
            [21.0, 30.5, 23.0, 10.0, 0.70, 0.05, 0.32],  # overlaps A, lower score: removed by NMS
            [45.0, 40.0, 8.0, 20.0, 0.10, 0.80, 0.2],  # B: carrot with w < h -> canonical w >= h
            [
                45.0,
                40.0,
                20.0,
                8.0,
                0.60,
                0.10,
                1.77,
            ],  # same place as B but class potato: kept (per-class NMS)
            [10.0, 50.0, 10.0, 6.0, 0.10, 0.20, 0.0],  # below the score threshold
        ]
    ).T[None]  # 1 x (4 + 2 + 1) x 5


def _truth_in_image(row, scale, pad):
    cx, cy, w, h, *_, a = row
    return OrientedBox((cx - pad[0]) / scale, (cy - pad[1]) / scale, w / scale, h / scale, a).canonical()


def test_letterbox_geometry():
    img = np.zeros((60, 80, 3), np.uint8)
    out, scale, pad = letterbox(img, S)
    assert out.shape == (S, S, 3) and math.isclose(scale, 0.8) and pad == (0.0, 8.0)
    assert (out[:8] == 114).all() and (out[-8:] == 114).all()


@pytest.mark.parametrize("transposed", [False, True])
def test_decoding_through_cv2_dnn(tmp_path, transposed):
    raw = _candidates()
    path = tmp_path / "obb.onnx"
    _onnx_model(path, raw.transpose(0, 2, 1) if transposed else raw)
    cal = CameraCalibration(np.eye(4), CameraIntrinsics(80, 60, 50.0, 50.0, 39.5, 29.5))
    det = YoloObbDetector(path, CLASSES, cal, input_size=S, conf_threshold=0.25, nms_threshold=0.45)
    cands = det.infer(np.zeros((60, 80, 3), np.uint8))
    scale, pad = 0.8, (0.0, 8.0)
    rows = raw[0].T
    assert [(CLASSES[c.class_id], round(c.score, 2)) for c in cands] == [
        ("potato", 0.9),
        ("carrot", 0.8),
        ("potato", 0.6),
    ]
    for cand, k in zip(cands, (0, 2, 3), strict=True):
        truth = _truth_in_image(rows[k], scale, pad)
        b = cand.box_px
        assert b.w >= b.h and -math.pi / 2 <= b.theta_rad < math.pi / 2
        assert np.allclose([b.x_m, b.y_m, b.w, b.h], [truth.x_m, truth.y_m, truth.w, truth.h], atol=1e-3)
        assert angle_difference_deg(b.theta_rad, truth.theta_rad) < 1e-3
    # B was given with w < h at 0.2 rad: the same rectangle is w = 25, h = 10 at 0.2 + pi/2 - pi
    b = cands[1].box_px
    assert (
        np.isclose(b.w, 25.0)
        and np.isclose(b.h, 10.0)
        and np.isclose(b.theta_rad, 0.2 + math.pi / 2 - math.pi)
    )


def test_angle_convention_matches_opencv_and_eq11():
    box = OrientedBox(30.0, 20.0, 24.0, 10.0, 0.4)
    cv_pts = cv2.boxPoints(box.to_cv())
    eq11 = box_vertices(box)
    d = np.linalg.norm(cv_pts[:, None, :] - eq11[None, :, :], axis=2)
    assert np.allclose(d.min(axis=1), 0.0, atol=1e-4)  # the same four corners
    # theta turns +x towards +y: the w side's direction is (cos, sin) in pixel coordinates
    assert np.allclose((eq11[2] - eq11[0]) / 24.0, [math.cos(0.4), math.sin(0.4)])


def test_wrong_output_layout_is_a_clear_error():
    with pytest.raises(ValueError, match="expected 1 x 7 x N"):
        decode_obb_output(np.zeros((1, 9, 5)), 2, 1.0, (0.0, 0.0), 0.25, 0.45)


def test_full_detector_on_a_synthetic_rgbd_frame(tmp_path):
    """Camera 1 m above a board looking straight down; a 4 cm block the model boxes; the block's
    board-plane box comes from depth through the calibration."""
    intr = CameraIntrinsics(80, 60, 50.0, 50.0, 39.5, 29.5)
    R = np.diag([1.0, -1.0, -1.0])  # camera x = robot x, camera z = down
    T_rc = make_T(R, [0.5, 0.0, 1.02])
    depth = np.full((60, 80), 1.0)  # board top at z = 0.02
    depth[25:35, 30:50] = 0.96  # a block 4 cm tall
    rgb = np.zeros((60, 80, 3), np.uint8)
    # the model reports the block: image box centre (39.5, 29.5), 20 x 10 px, angle 0
    scale, pad = 0.8, (0.0, 8.0)
    raw = np.array([[39.5 * scale + pad[0], 29.5 * scale + pad[1], 20 * scale, 10 * scale, 0.9, 0.0, 0.0]]).T[
        None
    ]
    path = tmp_path / "obb.onnx"
    _onnx_model(path, raw)
    cal = CameraCalibration(T_rc, intr)
    det = make_detector(
        {
            "type": "yolo_obb",
            "yolo_obb": {"model": str(path), "classes": CLASSES, "input_size": S},
            "workspace": {"x_range_m": [0.0, 1.0], "y_range_m": [-0.5, 0.5], "min_area_px": 20},
        },
        cal,
    )
    ds = det.detect(rgb, depth)
    assert len(ds) == 1 and ds[0].class_name == "potato" and np.isclose(ds[0].confidence, 0.9)
    c = ds[0].centre_robot_m
    assert np.allclose(c, [0.5, 0.0, 0.02], atol=0.01)  # the block around the optical axis
    assert np.isclose(ds[0].size_m[2], 0.04, atol=0.002)


def test_missing_model_is_a_clear_error(tmp_path):
    cal = CameraCalibration(np.eye(4), CameraIntrinsics(80, 60, 50.0, 50.0, 39.5, 29.5))
    with pytest.raises(ValueError, match="not found"):
        make_detector(
            {"type": "yolo_obb", "yolo_obb": {"model": str(tmp_path / "none.onnx"), "classes": ["a"]}}, cal
        )
    with pytest.raises(ValueError, match="classical or yolo_obb"):
        make_detector({"type": "ssd"}, cal)
