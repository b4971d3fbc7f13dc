"""A YOLO-OBB detector: a user-supplied ONNX model run through OpenCV's DNN module.

Model contract (Ultralytics YOLOv8-OBB export): input 1 x 3 x S x S, RGB in [0, 1], letterboxed
(aspect kept, padded with grey 114); output 1 x (4 + C + 1) x N (or its transpose 1 x N x (4 + C + 1)):
per candidate cx, cy, w, h in input pixels, C class scores in [0, 1], then the angle in radians
(rotation from +x towards +y of the w side, the OpenCV RotatedRect convention).
Decoding: best class and score per candidate, score threshold, boxes mapped back to the image
(undo the letterbox), canonical angle (w >= h, theta in [-pi/2, pi/2)), rotated non-maximum
suppression per class (cv2.dnn.NMSBoxesRotated). The object's pixels inside each box (depth-segmented
as in the classical pipeline) then give its board-plane box and cutting points.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from perception.boxes import OrientedBox
from perception.calibration.file import CameraCalibration
from perception.detection.classical import CuttingSpecs, _check_frame, finish_detection
from perception.detection.result import Detection
from perception.detection.segmentation import Segment, Workspace, segment_objects

__all__ = ["ObbCandidate", "YoloObbDetector", "decode_obb_output", "letterbox"]


@dataclass(frozen=True)
class ObbCandidate:
    class_id: int
    score: float
    box_px: OrientedBox


def letterbox(rgb: np.ndarray, size: int) -> tuple[np.ndarray, float, tuple[float, float]]:
    """Resize keeping the aspect ratio and pad to size x size; returns (image, scale, (pad_x, pad_y))."""
    h, w = rgb.shape[:2]
    scale = min(size / w, size / h)
    nw, nh = int(round(w * scale)), int(round(h * scale))
    resized = cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_LINEAR)
    px, py = (size - nw) / 2.0, (size - nh) / 2.0
    top, left = int(round(py - 0.1)), int(round(px - 0.1))
    out = cv2.copyMakeBorder(
        resized, top, size - nh - top, left, size - nw - left, cv2.BORDER_CONSTANT, value=(114, 114, 114)
    )
    return out, scale, (float(left), float(top))


def decode_obb_output(
    output: np.ndarray,
    n_classes: int,
    scale: float,
    pad: tuple[float, float],
    conf_threshold: float,
    nms_threshold: float,
) -> list[ObbCandidate]:
    """Oriented boxes in image pixels from a raw YOLO-OBB output (see module docstring)."""
    out = np.asarray(output, dtype=np.float32)
    out = out.reshape(out.shape[-2], out.shape[-1]) if out.ndim == 3 else out
    rows = 4 + n_classes + 1
    if out.shape[0] == rows:
        out = out.T
    elif out.shape[1] != rows:
        raise ValueError(
            f"YOLO-OBB output has shape {output.shape}; expected 1 x {rows} x N for "
            f"{n_classes} classes (4 box values, {n_classes} scores, 1 angle): check `classes`"
        )
    scores = out[:, 4 : 4 + n_classes]
    cls = scores.argmax(axis=1)
    conf = scores[np.arange(len(out)), cls]
    keep = conf >= conf_threshold
    out, cls, conf = out[keep], cls[keep], conf[keep]
    cands = []
    for row, c, s in zip(out, cls, conf, strict=True):
        cx = (row[0] - pad[0]) / scale
        cy = (row[1] - pad[1]) / scale
        box = OrientedBox(
            float(cx), float(cy), float(row[2] / scale), float(row[3] / scale), float(row[-1])
        ).canonical()
        cands.append(ObbCandidate(int(c), float(s), box))
    kept: list[ObbCandidate] = []
    for c in sorted({k.class_id for k in cands}):
        group = [k for k in cands if k.class_id == c]
        idx = cv2.dnn.NMSBoxesRotated(
            [k.box_px.to_cv() for k in group], [k.score for k in group], conf_threshold, nms_threshold
        )
        kept += [group[int(i)] for i in np.asarray(idx).ravel()]
    kept.sort(key=lambda k: -k.score)
    return kept


class YoloObbDetector:
    """Runs the ONNX model with cv2.dnn, then localises each box's object with depth."""

    def __init__(
        self,
        model_path: str | Path,
        classes: list[str],
        calibration: CameraCalibration,
        input_size: int = 640,
        conf_threshold: float = 0.25,
        nms_threshold: float = 0.45,
        workspace: Workspace | None = None,
        cutting: CuttingSpecs | None = None,
    ) -> None:
        path = Path(model_path)
        if not path.is_file():
            raise ValueError(
                f"YOLO-OBB model {path} not found; give detector.yolo_obb.model the path of "
                "an exported .onnx file"
            )
        if not classes:
            raise ValueError("YOLO-OBB detector needs `classes`: the model's class names in output order")
        self.net = cv2.dnn.readNetFromONNX(str(path))
        self.classes = list(classes)
        self.calibration = calibration
        self.input_size = int(input_size)
        self.conf_threshold = float(conf_threshold)
        self.nms_threshold = float(nms_threshold)
        self.workspace = workspace or Workspace()
        self.cutting = cutting or CuttingSpecs()

    def infer(self, rgb: np.ndarray) -> list[ObbCandidate]:
        img, scale, pad = letterbox(rgb, self.input_size)
        blob = cv2.dnn.blobFromImage(img, 1.0 / 255.0, (self.input_size, self.input_size), swapRB=False)
        self.net.setInput(blob)
        out = self.net.forward()
        return decode_obb_output(out, len(self.classes), scale, pad, self.conf_threshold, self.nms_threshold)

    def detect(self, rgb: np.ndarray, depth_m: np.ndarray) -> list[Detection]:
        _check_frame(rgb, depth_m, self.calibration)
        segs, _ = segment_objects(
            depth_m, self.calibration.intrinsics, self.calibration.T_robot_camera, self.workspace
        )
        out = []
        for cand in self.infer(rgb):
            seg = _segment_in_box(segs, cand.box_px, rgb.shape[:2])
            if seg is None:
                continue  # a box with no object above the board inside it
            out.append(
                finish_detection(
                    self.classes[cand.class_id],
                    cand.score,
                    cand.box_px,
                    seg,
                    rgb,
                    self.calibration,
                    self.cutting,
                )
            )
        return out


def _segment_in_box(segs: list[Segment], box: OrientedBox, shape: tuple[int, int]) -> Segment | None:
    """The object pixels inside a rotated image box (from all segments), or None if too few."""
    poly = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(poly, np.round(cv2.boxPoints(box.to_cv())).astype(np.int32), 1)
    best = None
    for s in segs:
        inside = poly[s.uv_px[:, 1].astype(int), s.uv_px[:, 0].astype(int)].astype(bool)
        if inside.sum() >= 50 and (best is None or inside.sum() > best[1].sum()):
            best = (s, inside)
    if best is None:
        return None
    s, inside = best
    mask = np.zeros(shape, bool)
    mask[s.uv_px[inside, 1].astype(int), s.uv_px[inside, 0].astype(int)] = True
    return Segment(
        mask, s.points_robot_m[inside], s.height_m[inside], s.uv_px[inside], s.surface_z_m, s.truncated
    )
