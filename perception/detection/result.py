"""`Detection`: what the detector reports for one object, in the image and in the robot frame."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from perception.boxes import OrientedBox

__all__ = ["UNKNOWN", "Detection"]

UNKNOWN = "unknown"
"""Class of an object the classifier does not recognise (never forced into a known class)."""


@dataclass
class Detection:
    """One detected object.

    box_px: oriented box in the image, pixels (OpenCV minAreaRect / YOLO-OBB); its fields hold pixels
        although the box type names them x_m, y_m (`as_dict` writes x_px, y_px, w_px, h_px, theta_rad).
    box_board_m: oriented box in the board plane, robot frame x-y in metres, theta = yaw about z.
    centre_robot_m: box centre on the board surface (robot frame); size_m: length, width, height.
    cutting_points_robot_m: n x 3 points on the top surface along the box (Eq. 12-13), robot frame.
    cutting_points_px: the same points projected into the image (for drawing).
    cutting_direction: unit horizontal blade direction V_unit (Eq. 14); cutting_quat_wxyz: the
        cutting pose orientation (x = V_unit, z down); cut_point_robot_m: the point the tree cuts
        first (the middle cutting point).
    truncated: the object touches the image border or the edge of the workspace (partly out of view);
        its box and size are then not trustworthy.
    """

    class_name: str
    confidence: float
    box_px: OrientedBox
    box_board_m: OrientedBox | None = None
    centre_robot_m: np.ndarray | None = None
    size_m: np.ndarray | None = None
    cutting_points_robot_m: np.ndarray | None = None
    cutting_points_px: np.ndarray | None = None
    cutting_direction: np.ndarray | None = None
    cutting_quat_wxyz: np.ndarray | None = None
    truncated: bool = False
    class_scores: dict[str, float] = field(default_factory=dict)
    features: dict[str, float] = field(default_factory=dict)
    mask: np.ndarray | None = field(default=None, repr=False)

    @property
    def cut_point_robot_m(self) -> np.ndarray | None:
        if self.cutting_points_robot_m is None or len(self.cutting_points_robot_m) == 0:
            return None
        return self.cutting_points_robot_m[len(self.cutting_points_robot_m) // 2]

    @property
    def yaw_rad(self) -> float | None:
        return None if self.box_board_m is None else self.box_board_m.theta_rad

    def summary(self) -> str:
        """One line for a terminal: class, confidence, centre, yaw and the cut point."""
        cp = self.cut_point_robot_m
        cut = "" if cp is None else f", cut point {[round(float(v), 4) for v in cp]}"
        centre = [round(float(v), 4) for v in self.centre_robot_m]
        edge = ", partly out of view" if self.truncated else ""
        yaw = f"yaw {float(self.yaw_rad):.3f} rad"
        return f"{self.class_name} ({self.confidence:.2f}) at {centre}, {yaw}{cut}{edge}"

    def as_dict(self) -> dict[str, Any]:
        """Plain-Python view for the blackboard and JSON (`class`, `box`, `cut_point`, ...)."""

        def lst(a):
            return None if a is None else np.asarray(a, dtype=float).tolist()

        return {
            "class": self.class_name,
            "confidence": float(self.confidence),
            "box_px": _pixel_box(self.box_px),
            "box_board_m": None if self.box_board_m is None else self.box_board_m.as_dict(),
            "centre_m": lst(self.centre_robot_m),
            "yaw_rad": self.yaw_rad,
            "size_m": lst(self.size_m),
            "cut_point": lst(self.cut_point_robot_m),
            "cut_quat_wxyz": lst(self.cutting_quat_wxyz),
            "cutting_points_m": lst(self.cutting_points_robot_m),
            "cutting_points_px": lst(self.cutting_points_px),
            "cutting_direction": lst(self.cutting_direction),
            "truncated": bool(self.truncated),
            "class_scores": {k: float(v) for k, v in self.class_scores.items()},
            "features": {k: float(v) for k, v in self.features.items()},
        }


def _pixel_box(box: OrientedBox) -> dict[str, float]:
    """An image box with pixel key names (centre x, y, width, height in px; angle in rad)."""
    return {"x_px": float(box.x_m), "y_px": float(box.y_m), "w_px": float(box.w), "h_px": float(box.h),
            "theta_rad": float(box.theta_rad)}
