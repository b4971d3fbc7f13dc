"""Detector selection from YAML: `detector: {type: classical | yolo_obb, ...}`.

detector:
  type: classical                     # or yolo_obb
  classifier: vegetables              # a file in perception/models/ (name or path)
  workspace: {x_range_m: [0.3, 0.7], y_range_m: [-0.15, 0.15], min_height_m: 0.004}
  cutting:                            # Eq. 12 per class: n points, along the long/short side
    default: {n: 5, along: long, span: [0.25, 0.75]}
    potato: {n: 3, span: [0.3, 0.7]}
  yolo_obb: {model: path/to/model.onnx, classes: [potato, cucumber, carrot, eggplant],
             input_size: 640, conf_threshold: 0.25, nms_threshold: 0.45}
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from perception.calibration.file import CameraCalibration
from perception.detection.classical import ClassicalDetector, CuttingSpecs
from perception.detection.classifier import GaussianClassifier
from perception.detection.segmentation import Workspace

__all__ = ["DEFAULT_DETECTOR_CONFIG", "MODELS_DIR", "make_detector"]

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"

DEFAULT_DETECTOR_CONFIG: dict[str, Any] = {
    "type": "classical",
    "classifier": "vegetables",
    "cutting": {
        "default": {"n": 5, "along": "long", "span": [0.25, 0.75]},
        "potato": {"n": 3, "along": "long", "span": [0.3, 0.7]},
    },
}

_KEYS = {"type", "classifier", "workspace", "cutting", "yolo_obb"}
_YOLO_KEYS = {"model", "classes", "input_size", "conf_threshold", "nms_threshold"}


def classifier_path(name: str) -> Path:
    p = Path(name)
    if p.suffix == ".npz" or p.is_absolute() or len(p.parts) > 1:
        return p
    return MODELS_DIR / f"{name}.npz"


def make_detector(config: dict | None, calibration: CameraCalibration):
    """A detector from its YAML mapping (missing keys from DEFAULT_DETECTOR_CONFIG)."""
    cfg = dict(DEFAULT_DETECTOR_CONFIG)
    cfg.update(config or {})
    unknown = set(cfg) - _KEYS
    if unknown:
        raise ValueError(f"detector: unknown key(s) {sorted(unknown)}; allowed: {sorted(_KEYS)}")
    ws = Workspace.from_mapping(cfg.get("workspace"))
    cutting = CuttingSpecs.from_mapping(cfg.get("cutting"))
    kind = cfg["type"]
    if kind == "classical":
        clf = (
            GaussianClassifier.load(classifier_path(str(cfg["classifier"])))
            if cfg.get("classifier")
            else None
        )
        return ClassicalDetector(calibration, clf, ws, cutting)
    if kind == "yolo_obb":
        from perception.detection.yolo_obb import YoloObbDetector

        y = dict(cfg.get("yolo_obb") or {})
        bad = set(y) - _YOLO_KEYS
        if bad or "model" not in y:
            raise ValueError(
                f"detector.yolo_obb: needs `model` (an .onnx path) and `classes`; unknown key(s) "
                f"{sorted(bad)}; allowed: {sorted(_YOLO_KEYS)}"
            )
        return YoloObbDetector(
            y["model"],
            list(y.get("classes") or []),
            calibration,
            input_size=int(y.get("input_size", 640)),
            conf_threshold=float(y.get("conf_threshold", 0.25)),
            nms_threshold=float(y.get("nms_threshold", 0.45)),
            workspace=ws,
            cutting=cutting,
        )
    raise ValueError(f"detector.type {kind!r} is not known; use classical or yolo_obb")
