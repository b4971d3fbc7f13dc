"""Least-squares eye-to-hand calibration (paper 000 section 3.1).

Each view i gives the tool pose T_robot_tool_i (forward kinematics) and the marker's four corners
p_cam_ij in the camera frame (ArUco corners + depth). Unknown: the camera pose T_robot_camera and the
marker's mount on the tool T_tool_marker. Model, for corner m_j of the marker:

    T_robot_camera p_cam_ij = T_robot_tool_i T_tool_marker m_j

Initial guess: the nominal mount, then the rigid fit (Kabsch/Umeyama) of all corners; then
nonlinear least squares over both transforms (12 parameters). The residual is the RMS of the 3D
corner mismatch in the robot frame, in millimetres; the reprojection RMS in pixels is reported too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.camera import CameraIntrinsics
from perception.projection import project_points
from perception.transforms import T_from_rotvec, apply, invert, make_T, rotvec_from_T

__all__ = ["CalibrationResult", "MarkerObservation", "rigid_fit", "solve_eye_to_hand"]


@dataclass(frozen=True)
class MarkerObservation:
    """One calibration view: the tool pose and the marker corners in the image and the camera frame."""

    T_robot_tool: np.ndarray
    corners_px: np.ndarray
    """4 x 2, detection order."""
    corners_camera_m: np.ndarray
    """4 x 3, camera frame."""


@dataclass(frozen=True)
class CalibrationResult:
    T_robot_camera: np.ndarray
    T_tool_marker: np.ndarray
    residual_rms_mm: float
    residual_max_mm: float
    reprojection_rms_px: float
    n_views: int


def rigid_fit(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The rigid transform T minimising sum |T a_k - b_k|^2 (Kabsch/Umeyama without scale)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.shape != B.shape or A.shape[0] < 3:
        raise ValueError(
            f"rigid_fit needs two matching N x 3 point sets with N >= 3, got {A.shape}, {B.shape}"
        )
    ca, cb = A.mean(axis=0), B.mean(axis=0)
    H = (A - ca).T @ (B - cb)
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return make_T(R, cb - R @ ca)


def _residuals(x: np.ndarray, views: list[MarkerObservation], corners_marker: np.ndarray) -> np.ndarray:
    T_rc = T_from_rotvec(x[:6])
    T_tm = T_from_rotvec(x[6:])
    out = []
    for ob in views:
        lhs = apply(T_rc, ob.corners_camera_m)
        rhs = apply(ob.T_robot_tool @ T_tm, corners_marker)
        out.append((lhs - rhs).ravel())
    return np.concatenate(out)


def solve_eye_to_hand(
    observations: list[MarkerObservation],
    corners_marker: np.ndarray,
    T_tool_marker_guess: np.ndarray,
    intrinsics: CameraIntrinsics | None = None,
    refine_mount: bool = True,
) -> CalibrationResult:
    """Solve T_robot_camera (and, if `refine_mount`, T_tool_marker) by least squares.

    Needs at least 3 views; for the mount to be observable the tool must rotate about at least two
    different axes between views.
    """
    views = list(observations)
    if len(views) < 3:
        raise ValueError(f"eye-to-hand calibration needs at least 3 marker views, got {len(views)}")
    corners_marker = np.asarray(corners_marker, dtype=float)
    A = np.concatenate([ob.corners_camera_m for ob in views])
    B = np.concatenate([apply(ob.T_robot_tool @ T_tool_marker_guess, corners_marker) for ob in views])
    T0 = rigid_fit(A, B)
    x0 = np.concatenate([rotvec_from_T(T0), rotvec_from_T(T_tool_marker_guess)])
    from scipy.optimize import least_squares  # on first use: scipy.optimize is slow to import

    if refine_mount:
        sol = least_squares(_residuals, x0, args=(views, corners_marker), method="lm", xtol=1e-12, ftol=1e-12)
        x = sol.x
    else:
        x = x0

        def res_cam(xc: np.ndarray) -> np.ndarray:
            return _residuals(np.concatenate([xc, x0[6:]]), views, corners_marker)

        x = np.concatenate([least_squares(res_cam, x0[:6], method="lm").x, x0[6:]])
    T_rc = T_from_rotvec(x[:6])
    T_tm = T_from_rotvec(x[6:])
    r = _residuals(x, views, corners_marker).reshape(-1, 3)
    dist_mm = np.linalg.norm(r, axis=1) * 1000.0
    reproj = float("nan")
    if intrinsics is not None:
        T_cr = invert(T_rc)
        err = []
        for ob in views:
            pred = project_points(intrinsics, apply(T_cr @ ob.T_robot_tool @ T_tm, corners_marker))
            err.append(np.linalg.norm(pred - ob.corners_px, axis=1))
        reproj = float(np.sqrt(np.mean(np.concatenate(err) ** 2)))
    return CalibrationResult(
        T_robot_camera=T_rc,
        T_tool_marker=T_tm,
        residual_rms_mm=float(np.sqrt(np.mean(dist_mm**2))),
        residual_max_mm=float(dist_mm.max()),
        reprojection_rms_px=reproj,
        n_views=len(views),
    )
