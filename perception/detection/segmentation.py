"""Objects against the board and the table, from depth and the calibration.

The depth image is median-filtered (5 x 5) against sensor noise; then every pixel with depth is
back-projected into the robot frame (paper 000 Eq. 13 applied to the whole
image). Inside the workspace (a robot-frame x-y rectangle, by default the board), the support
surface height is the median height of the workspace points (most of them see the board); an object
pixel is one standing `min_height_m` to `max_height_m` above it. Connected regions of object pixels
(after a morphological opening) larger than `min_area_px` are the candidate objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.camera import CameraIntrinsics
from perception.projection import pixel_to_robot

__all__ = ["Segment", "Workspace", "robot_points_image", "segment_objects"]


@dataclass(frozen=True)
class Workspace:
    """Robot-frame region where objects are looked for, and the height band of an object."""

    x_range_m: tuple[float, float] = (0.25, 0.75)
    y_range_m: tuple[float, float] = (-0.20, 0.20)
    min_height_m: float = 0.004
    max_height_m: float = 0.15
    min_area_px: int = 150
    border_margin_px: int = 2

    @staticmethod
    def from_mapping(m: dict | None) -> Workspace:
        m = dict(m or {})
        allowed = {
            "x_range_m",
            "y_range_m",
            "min_height_m",
            "max_height_m",
            "min_area_px",
            "border_margin_px",
        }
        unknown = set(m) - allowed
        if unknown:
            raise ValueError(f"workspace: unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
        kw = {k: (tuple(float(x) for x in v) if k.endswith("range_m") else v) for k, v in m.items()}
        return Workspace(**kw)


@dataclass
class Segment:
    """One candidate object: its pixel mask, its pixels' robot-frame points and heights."""

    mask: np.ndarray
    points_robot_m: np.ndarray
    """N x 3, one per mask pixel (row-major order of np.nonzero(mask))."""
    height_m: np.ndarray
    """N, above the support surface."""
    uv_px: np.ndarray
    """N x 2 pixel coordinates (u, v)."""
    surface_z_m: float
    truncated: bool


def robot_points_image(
    intrinsics: CameraIntrinsics, T_robot_camera: np.ndarray, depth_m: np.ndarray
) -> np.ndarray:
    """H x W x 3 robot-frame points of every pixel (NaN where depth is missing)."""
    h, w = depth_m.shape
    v, u = np.mgrid[0:h, 0:w].astype(float)
    d = np.where(np.isfinite(depth_m) & (depth_m > 0), depth_m, np.nan)
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    return pixel_to_robot(intrinsics, T_robot_camera, uv, d.ravel()).reshape(h, w, 3)


def smooth_depth(depth_m: np.ndarray) -> np.ndarray:
    """5 x 5 median of the depth image: halves per-pixel sensor noise, keeps object edges sharp."""
    d = np.where(np.isfinite(depth_m), depth_m, 1e3).astype(np.float32)
    out = cv2.medianBlur(d, 5).astype(float)
    out[(out >= 1e3 * 0.999) | ~np.isfinite(depth_m)] = np.inf
    return out


def segment_objects(
    depth_m: np.ndarray, intrinsics: CameraIntrinsics, T_robot_camera: np.ndarray, ws: Workspace
) -> tuple[list[Segment], float | None]:
    """Candidate objects in the workspace, and the support surface height (None if nothing seen)."""
    P = robot_points_image(intrinsics, T_robot_camera, smooth_depth(depth_m))
    valid = np.isfinite(P[..., 2])
    inside = (
        valid
        & (P[..., 0] >= ws.x_range_m[0])
        & (P[..., 0] <= ws.x_range_m[1])
        & (P[..., 1] >= ws.y_range_m[0])
        & (P[..., 1] <= ws.y_range_m[1])
    )
    if int(inside.sum()) < 100:
        return [], None
    z = P[..., 2]
    surface = float(np.median(z[inside]))
    # the support surface: median height, refined over the points near it (ignores the objects)
    near = inside & (np.abs(z - surface) < 0.01)
    surface = float(np.median(z[near]))
    height = z - surface
    obj = inside & (height > ws.min_height_m) & (height < ws.max_height_m)
    obj = cv2.morphologyEx(obj.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(obj, connectivity=8)
    # the workspace edge in the image: pixels inside whose neighbour is outside (and valid)
    inside_u8 = inside.astype(np.uint8)
    ws_edge = cv2.dilate(1 - inside_u8, np.ones((5, 5), np.uint8)) & inside_u8
    h, w = depth_m.shape
    m = ws.border_margin_px
    segments = []
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] < ws.min_area_px:
            continue
        mask = labels == i
        x0, y0 = stats[i, cv2.CC_STAT_LEFT], stats[i, cv2.CC_STAT_TOP]
        x1, y1 = x0 + stats[i, cv2.CC_STAT_WIDTH] - 1, y0 + stats[i, cv2.CC_STAT_HEIGHT] - 1
        at_image_border = x0 <= m or y0 <= m or x1 >= w - 1 - m or y1 >= h - 1 - m
        grown = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        at_ws_edge = bool(np.any(ws_edge.astype(bool) & grown))
        vv, uu = np.nonzero(mask)
        segments.append(
            Segment(
                mask=mask,
                points_robot_m=P[vv, uu],
                height_m=height[vv, uu],
                uv_px=np.stack([uu, vv], axis=1).astype(float),
                surface_z_m=surface,
                truncated=bool(at_image_border or at_ws_edge),
            )
        )
    return segments, surface
