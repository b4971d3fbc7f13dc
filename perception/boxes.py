"""Oriented bounding boxes B = (x_m, y_m, w, h, theta) in a 2D frame (image pixels or the board plane).

Angle convention (the same as OpenCV's RotatedRect and YOLO-OBB): theta rotates the frame's +x axis
towards its +y axis onto the box's w side. In an image (y down) that is clockwise on screen; in the
robot's board plane (x, y, z up) it is counter-clockwise seen from above, i.e. a yaw.
Canonical form: w >= h and theta in [-pi/2, pi/2); a box equals itself rotated by pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["OrientedBox", "angle_difference_deg"]


@dataclass(frozen=True)
class OrientedBox:
    """Centre (x_m, y_m), side lengths w (along theta) and h, angle theta in radians."""

    x_m: float
    y_m: float
    w: float
    h: float
    theta_rad: float

    def canonical(self) -> OrientedBox:
        """The same box with w >= h and theta in [-pi/2, pi/2)."""
        w, h, th = self.w, self.h, self.theta_rad
        if w < h:
            w, h, th = h, w, th + math.pi / 2
        th = (th + math.pi / 2) % math.pi - math.pi / 2
        return OrientedBox(self.x_m, self.y_m, w, h, th)

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.x_m, self.y_m])

    @property
    def axis_w(self) -> np.ndarray:
        """Unit vector along the w side."""
        return np.array([math.cos(self.theta_rad), math.sin(self.theta_rad)])

    def to_cv(self) -> tuple[tuple[float, float], tuple[float, float], float]:
        """OpenCV RotatedRect tuple ((cx, cy), (w, h), angle_deg)."""
        return ((self.x_m, self.y_m), (self.w, self.h), math.degrees(self.theta_rad))

    @staticmethod
    def from_cv(rect: tuple) -> OrientedBox:
        """From an OpenCV RotatedRect tuple ((cx, cy), (w, h), angle_deg), e.g. cv2.minAreaRect."""
        (cx, cy), (w, h), a = rect
        return OrientedBox(float(cx), float(cy), float(w), float(h), math.radians(float(a)))

    def as_dict(self) -> dict:
        return {"x_m": self.x_m, "y_m": self.y_m, "w": self.w, "h": self.h, "theta_rad": self.theta_rad}


def angle_difference_deg(a_rad: float, b_rad: float, symmetry_rad: float = math.pi) -> float:
    """Smallest absolute difference of two angles modulo a symmetry period (pi for a box), degrees."""
    d = (a_rad - b_rad) % symmetry_rad
    return math.degrees(min(d, symmetry_rad - d))
