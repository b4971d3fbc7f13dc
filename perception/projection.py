"""Pinhole projection and back-projection with depth (paper 000 Eq. 13), distortion-free.

Pixel coordinates (u, v) follow OpenCV: u to the right, v down, origin at the centre of the top-left
pixel. Depth d is the z coordinate in the camera frame (metres along the optical axis), as an RGB-D
camera reports it.
"""

from __future__ import annotations

import numpy as np

from perception.camera import CameraIntrinsics
from perception.transforms import apply, invert

__all__ = ["back_project", "pixel_to_robot", "project_points", "project_robot_points", "sample_depth_m"]


def project_points(intrinsics: CameraIntrinsics, p_camera: np.ndarray) -> np.ndarray:
    """Pixels (N x 2) of camera-frame points (N x 3). Points must lie in front of the camera (z > 0)."""
    p = np.atleast_2d(np.asarray(p_camera, dtype=float))
    z = p[:, 2]
    if np.any(z <= 0):
        raise ValueError(f"project_points: {int(np.sum(z <= 0))} point(s) lie behind the camera (z <= 0)")
    u = intrinsics.fx_px * p[:, 0] / z + intrinsics.cx_px
    v = intrinsics.fy_px * p[:, 1] / z + intrinsics.cy_px
    return np.stack([u, v], axis=1)


def project_robot_points(
    intrinsics: CameraIntrinsics, T_robot_camera: np.ndarray, p_robot: np.ndarray
) -> np.ndarray:
    """Pixels (N x 2) of robot-frame points."""
    return project_points(intrinsics, apply(invert(T_robot_camera), p_robot))


def back_project(intrinsics: CameraIntrinsics, uv_px: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    """Camera-frame points (N x 3) of pixels (N x 2) with depth (N): ((u-cx) d/fx, (v-cy) d/fy, d)."""
    uv = np.atleast_2d(np.asarray(uv_px, dtype=float))
    d = np.atleast_1d(np.asarray(depth_m, dtype=float))
    if d.shape[0] != uv.shape[0]:
        raise ValueError(f"back_project: {uv.shape[0]} pixels but {d.shape[0]} depths")
    x = (uv[:, 0] - intrinsics.cx_px) * d / intrinsics.fx_px
    y = (uv[:, 1] - intrinsics.cy_px) * d / intrinsics.fy_px
    return np.stack([x, y, d], axis=1)


def pixel_to_robot(
    intrinsics: CameraIntrinsics, T_robot_camera: np.ndarray, uv_px: np.ndarray, depth_m: np.ndarray
) -> np.ndarray:
    """Robot-frame points of pixels with depth: R_rob_cam back_project(uv, d) + t_rob_cam (Eq. 13)."""
    return apply(T_robot_camera, back_project(intrinsics, uv_px, depth_m))


def sample_depth_m(depth_m: np.ndarray, uv_px: np.ndarray) -> np.ndarray:
    """Bilinear depth at sub-pixel locations (N x 2); inf/NaN where any neighbour is invalid or outside."""
    uv = np.atleast_2d(np.asarray(uv_px, dtype=float))
    h, w = depth_m.shape
    u0 = np.floor(uv[:, 0]).astype(int)
    v0 = np.floor(uv[:, 1]).astype(int)
    out = np.full(len(uv), np.nan)
    ok = (u0 >= 0) & (v0 >= 0) & (u0 + 1 < w) & (v0 + 1 < h)
    if not np.any(ok):
        return out
    a = uv[ok, 0] - u0[ok]
    b = uv[ok, 1] - v0[ok]
    d00 = depth_m[v0[ok], u0[ok]]
    d01 = depth_m[v0[ok], u0[ok] + 1]
    d10 = depth_m[v0[ok] + 1, u0[ok]]
    d11 = depth_m[v0[ok] + 1, u0[ok] + 1]
    val = (1 - a) * (1 - b) * d00 + a * (1 - b) * d01 + (1 - a) * b * d10 + a * b * d11
    val[~np.isfinite(val)] = np.nan
    out[ok] = val
    return out
