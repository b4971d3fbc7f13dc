"""Draw detections on an image: oriented boxes, classes and confidences, cutting points and direction."""

from __future__ import annotations

import cv2
import numpy as np

from perception.detection.result import UNKNOWN, Detection

__all__ = ["annotate"]

_COLOURS = {
    "potato": (255, 200, 0),
    "cucumber": (0, 255, 120),
    "carrot": (255, 120, 0),
    "eggplant": (220, 0, 255),
    UNKNOWN: (255, 0, 0),
}


def annotate(rgb: np.ndarray, detections: list[Detection]) -> np.ndarray:
    """A copy of `rgb` (RGB uint8) with every detection drawn on it."""
    img = np.ascontiguousarray(rgb).copy()
    for d in detections:
        col = _COLOURS.get(d.class_name, (255, 255, 255))
        pts = np.round(cv2.boxPoints(d.box_px.to_cv())).astype(np.int32)
        cv2.polylines(img, [pts], True, col, 2, cv2.LINE_AA)
        label = f"{d.class_name} {d.confidence:.2f}" + (" (partly out of view)" if d.truncated else "")
        x, y = int(pts[:, 0].min()), int(max(pts[:, 1].min() - 6, 12))
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
        cv2.rectangle(img, (x - 2, y - th - 4), (x + tw + 2, y + 3), col, -1)
        cv2.putText(img, label, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        if d.cutting_points_px is not None:
            for k, (u, v) in enumerate(d.cutting_points_px):
                r = 5 if k == len(d.cutting_points_px) // 2 else 3
                cv2.circle(img, (int(round(u)), int(round(v))), r, (255, 255, 255), -1, cv2.LINE_AA)
                cv2.circle(img, (int(round(u)), int(round(v))), r, (0, 0, 0), 1, cv2.LINE_AA)
    return img
