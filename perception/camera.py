"""The `Camera` interface (RGB-D) and its pinhole intrinsics."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics, distortion-free, in pixels."""

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]])


class Camera(ABC):
    """An RGB-D camera. Images follow OpenCV conventions (x right, y down, z forward)."""

    intrinsics: CameraIntrinsics

    @abstractmethod
    def rgb(self) -> np.ndarray:
        """H x W x 3 uint8, RGB order."""

    @abstractmethod
    def depth_m(self) -> np.ndarray:
        """H x W float, metres along the optical axis (z), inf where nothing is seen."""
