"""Draw detections on an image: oriented boxes, classes and confidences, cutting points and direction."""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

from perception.detection.result import Detection

__all__ = ["annotate"]

PALETTE = ((0, 90, 255), (0, 220, 255), (255, 230, 0), (255, 0, 200), (0, 255, 90), (255, 255, 255))
"""Box colours (RGB); each detection gets the one farthest from the mean colour of its own pixels."""

BLADE_HALF_LENGTH_M = 0.04
"""Half length of the drawn cutting-direction arrow, on the object (m)."""


def contrasting_colour(rgb: np.ndarray, detection: Detection) -> tuple[int, int, int]:
    """The palette colour farthest (RGB distance) from the detected object's mean colour."""
    if detection.mask is not None and detection.mask.shape == rgb.shape[:2] and detection.mask.any():
        pixels = rgb[detection.mask.astype(bool)]
    else:
        inside = np.zeros(rgb.shape[:2], np.uint8)
        cv2.fillPoly(inside, [np.round(cv2.boxPoints(detection.box_px.to_cv())).astype(np.int32)], 1)
        pixels = rgb[inside.astype(bool)]
    mean = pixels.reshape(-1, 3).mean(axis=0) if len(pixels) else np.zeros(3)
    return max(PALETTE, key=lambda c: float(np.linalg.norm(np.asarray(c, float) - mean)))


def annotate(rgb: np.ndarray, detections: list[Detection],
             project: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """A copy of `rgb` (RGB uint8) with every detection drawn on it: the box in a colour that contrasts
    with the object, class and confidence, the cutting points, and, with `project` (robot-frame points
    -> pixels, e.g. from the calibration), the cutting direction as an arrow through the cut point."""
    img = np.ascontiguousarray(rgb).copy()
    for d in detections:
        col = contrasting_colour(rgb, d)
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
        cut = d.cut_point_robot_m
        if project is not None and cut is not None and d.cutting_direction is not None:
            ends = np.array([cut - BLADE_HALF_LENGTH_M * d.cutting_direction,
                             cut + BLADE_HALF_LENGTH_M * d.cutting_direction])
            (u0, v0), (u1, v1) = np.round(project(ends)).astype(int)
            cv2.arrowedLine(img, (int(u0), int(v0)), (int(u1), int(v1)), col, 2, cv2.LINE_AA, tipLength=0.25)
    return img
