"""The calibration marker: an ArUco marker on a plate at the tool, its texture and its detection.

Marker frame (OpenCV's convention): origin at the marker centre, x to the right and y up on the
printed face, z out of the face. Corners in OpenCV's detection order: top-left, top-right,
bottom-right, bottom-left, i.e. (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.camera import CameraIntrinsics
from perception.projection import back_project

__all__ = ["MarkerSpec", "detect_marker", "marker_corners_3d_from_depth"]


@dataclass(frozen=True)
class MarkerSpec:
    """Which marker: OpenCV dictionary name (e.g. DICT_4X4_50), id, printed side length (black square)."""

    dictionary: str = "DICT_4X4_50"
    marker_id: int = 7
    side_m: float = 0.06

    def __post_init__(self) -> None:
        if not hasattr(cv2.aruco, self.dictionary):
            raise ValueError(f"unknown ArUco dictionary {self.dictionary!r}; use e.g. DICT_4X4_50")
        if self.side_m <= 0:
            raise ValueError(f"marker side must be positive, got {self.side_m} m")

    def cv_dictionary(self):
        return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))

    def corners_marker(self) -> np.ndarray:
        """4 x 3 corners in the marker frame, OpenCV detection order."""
        s = self.side_m / 2.0
        return np.array([[-s, s, 0.0], [s, s, 0.0], [s, -s, 0.0], [-s, -s, 0.0]])

    def texture(self, pixels_per_cell: int = 32, quiet_cells: int = 1) -> np.ndarray:
        """RGB uint8 image of the marker with a white quiet zone of `quiet_cells` cells on each side.

        The black square (marker bits + 1-cell black border) spans the central
        (bits + 2) / (bits + 2 + 2 quiet_cells) of the image.
        """
        d = self.cv_dictionary()
        cells = d.markerSize + 2
        img = cv2.aruco.generateImageMarker(d, self.marker_id, cells * pixels_per_cell, borderBits=1)
        pad = quiet_cells * pixels_per_cell
        img = cv2.copyMakeBorder(img, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
        return np.repeat(img[:, :, None], 3, axis=2)

    def texture_side_m(self, quiet_cells: int = 1) -> float:
        """Side length of the whole texture (marker plus quiet zone) in metres."""
        cells = self.cv_dictionary().markerSize + 2
        return self.side_m * (cells + 2 * quiet_cells) / cells


def detect_marker(rgb: np.ndarray, spec: MarkerSpec) -> np.ndarray | None:
    """Sub-pixel corners (4 x 2, detection order) of the marker `spec.marker_id`, or None if not seen."""
    gray = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    params.cornerRefinementWinSize = 5
    params.cornerRefinementMaxIterations = 100
    params.cornerRefinementMinAccuracy = 0.001
    detector = cv2.aruco.ArucoDetector(spec.cv_dictionary(), params)
    corners, ids, _ = detector.detectMarkers(gray)
    if ids is None:
        return None
    for c, i in zip(corners, ids.ravel(), strict=True):
        if int(i) == spec.marker_id:
            return np.asarray(c, dtype=float).reshape(4, 2)
    return None


def marker_corners_3d_from_depth(
    intrinsics: CameraIntrinsics, depth_m: np.ndarray, corners_px: np.ndarray, min_pixels: int = 30
) -> np.ndarray | None:
    """Camera-frame 3D corners (4 x 3): the corner rays intersected with a plane fitted to the depth
    inside the marker (least squares over all its pixels, robust to depth noise), or None when the
    marker covers too few valid depth pixels.
    """
    h, w = depth_m.shape
    mask = np.zeros((h, w), np.uint8)
    poly = np.round(np.asarray(corners_px) * 16).astype(np.int32)
    cv2.fillConvexPoly(mask, poly, 1, lineType=cv2.LINE_8, shift=4)
    mask = cv2.erode(mask, np.ones((3, 3), np.uint8))
    v, u = np.nonzero(mask)
    d = depth_m[v, u]
    ok = np.isfinite(d) & (d > 0)
    if int(ok.sum()) < min_pixels:
        return None
    P = back_project(intrinsics, np.stack([u[ok], v[ok]], axis=1).astype(float), d[ok])
    centroid = P.mean(axis=0)
    _, _, Vt = np.linalg.svd(P - centroid, full_matrices=False)
    n = Vt[2]
    rays = np.column_stack(
        [
            (corners_px[:, 0] - intrinsics.cx_px) / intrinsics.fx_px,
            (corners_px[:, 1] - intrinsics.cy_px) / intrinsics.fy_px,
            np.ones(len(corners_px)),
        ]
    )
    denom = rays @ n
    if np.any(np.abs(denom) < 1e-6):
        return None
    lam = (centroid @ n) / denom
    return rays * lam[:, None]
