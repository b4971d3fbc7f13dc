"""The classical detector: segmentation against board and table, contours and minimum-area
rectangles, features and the trained classifier; then board-plane localisation and cutting points.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.boxes import OrientedBox
from perception.calibration.file import CameraCalibration
from perception.cutting import CuttingSpec
from perception.detection.classifier import FEATURE_NAMES, GaussianClassifier, object_features
from perception.detection.localisation import localise
from perception.detection.result import UNKNOWN, Detection
from perception.detection.segmentation import Segment, Workspace, segment_objects
from perception.projection import project_robot_points

__all__ = ["ClassicalDetector", "CuttingSpecs", "finish_detection", "image_box"]


@dataclass(frozen=True)
class CuttingSpecs:
    """Cutting spec per class name, with a default for the others."""

    default: CuttingSpec = CuttingSpec(n=5, span=(0.25, 0.75))
    per_class: dict[str, CuttingSpec] = field(default_factory=dict)

    def for_class(self, name: str) -> CuttingSpec:
        return self.per_class.get(name, self.default)

    @staticmethod
    def from_mapping(m: dict | None) -> CuttingSpecs:
        m = dict(m or {})
        default = CuttingSpec.from_mapping(m.pop("default", None)) if "default" in m else CuttingSpecs.default
        return CuttingSpecs(default, {k: CuttingSpec.from_mapping(v) for k, v in m.items()})


def image_box(mask: np.ndarray) -> OrientedBox:
    """Minimum-area rectangle of the mask's largest outer contour (image pixels, canonical)."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    c = max(contours, key=cv2.contourArea)
    return OrientedBox.from_cv(cv2.minAreaRect(c)).canonical()


def finish_detection(
    class_name: str,
    confidence: float,
    box_px: OrientedBox,
    segment: Segment,
    rgb: np.ndarray,
    calibration: CameraCalibration,
    specs: CuttingSpecs,
    classifier: GaussianClassifier | None = None,
) -> Detection:
    """Localise a segmented object on the board, classify it if `classifier` is given, cut points."""
    placement = localise(segment.points_robot_m, segment.height_m, segment.surface_z_m)
    feats = object_features(rgb, segment.mask, placement)
    scores: dict[str, float] = {}
    if classifier is not None:
        class_name, confidence, scores = classifier.predict(np.array([feats[k] for k in FEATURE_NAMES]))
    spec = specs.for_class(class_name)
    X, V, q = placement.cutting(spec)
    uv = project_robot_points(calibration.intrinsics, calibration.T_robot_camera, X)
    b = placement.box_board_m
    return Detection(
        class_name=class_name,
        confidence=float(confidence),
        box_px=box_px,
        box_board_m=b,
        centre_robot_m=placement.centre_robot_m,
        size_m=np.array([b.w, b.h, placement.height_m]),
        cutting_points_robot_m=X,
        cutting_points_px=uv,
        cutting_direction=V,
        cutting_quat_wxyz=q,
        truncated=segment.truncated,
        class_scores=scores,
        features=feats,
        mask=segment.mask,
    )


class ClassicalDetector:
    """Objects on the board from one RGB-D frame (see module docstring)."""

    def __init__(
        self,
        calibration: CameraCalibration,
        classifier: GaussianClassifier | None,
        workspace: Workspace | None = None,
        cutting: CuttingSpecs | None = None,
    ) -> None:
        self.calibration = calibration
        self.classifier = classifier
        self.workspace = workspace or Workspace()
        self.cutting = cutting or CuttingSpecs()

    def segments(self, depth_m: np.ndarray) -> list[Segment]:
        segs, _ = segment_objects(
            depth_m, self.calibration.intrinsics, self.calibration.T_robot_camera, self.workspace
        )
        return segs

    def detect(self, rgb: np.ndarray, depth_m: np.ndarray) -> list[Detection]:
        """Detections sorted by size (largest first); an unrecognised object has class "unknown"."""
        _check_frame(rgb, depth_m, self.calibration)
        out = []
        for seg in self.segments(depth_m):
            out.append(
                finish_detection(
                    UNKNOWN,
                    0.0,
                    image_box(seg.mask),
                    seg,
                    rgb,
                    self.calibration,
                    self.cutting,
                    self.classifier,
                )
            )
        out.sort(key=lambda d: -int(d.mask.sum()))
        return out


def _check_frame(rgb: np.ndarray, depth_m: np.ndarray, calibration: CameraCalibration) -> None:
    h, w = calibration.intrinsics.height_px, calibration.intrinsics.width_px
    if rgb.shape[:2] != (h, w) or depth_m.shape != (h, w):
        raise ValueError(
            f"frame size rgb {rgb.shape[:2]} / depth {depth_m.shape} does not match the "
            f"calibration's intrinsics ({h} x {w}); recalibrate for this camera"
        )
