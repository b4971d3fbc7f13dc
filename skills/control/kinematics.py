"""Inverse kinematics of the TCP (damped least squares within joint limits) and workspace checks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from skills.control.dynamics import ArmModel

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class IkResult:
    """Joint angles reaching the pose (if `success`), with the remaining errors."""

    q: np.ndarray
    success: bool
    position_error_m: float
    orientation_error_rad: float
    iterations: int


def pose_error(p: np.ndarray, R: np.ndarray, p_d: np.ndarray, R_d: np.ndarray) -> np.ndarray:
    """6-vector (p_d - p, log(R_d R^T)) in the base frame."""
    return np.concatenate([p_d - p, pin.log3(R_d @ R.T)])


def solve_ik(arm: ArmModel, p_d: np.ndarray, R_d: np.ndarray, q0: np.ndarray, *,
             tol_m: float = 1e-4, tol_rad: float = 1e-3, max_iter: int = 300,
             damping: float = 1e-3, margin_rad: float = 0.02) -> IkResult:
    """Damped least-squares IK from `q0`, clamped to the joint limits (minus `margin_rad`).

    Pulls the redundant joint towards mid-range in the null space during the first half of the
    iterations. `success` means both errors are
    within tolerance; the result is then a configuration that reaches the pose within limits.
    """
    model, frame = arm.model, arm.tcp_frame_id
    data = model.createData()
    lo, hi = arm.q_min + margin_rad, arm.q_max - margin_rad
    mid = 0.5 * (arm.q_min + arm.q_max)
    q = np.clip(np.asarray(q0, dtype=float).copy(), lo, hi)
    err = np.full(6, np.inf)
    it = 0
    while it < max_iter:
        it += 1
        pin.framesForwardKinematics(model, data, q)
        oMf = data.oMf[frame]
        err = pose_error(oMf.translation, oMf.rotation, p_d, R_d)
        if np.linalg.norm(err[:3]) < tol_m and np.linalg.norm(err[3:]) < tol_rad:
            break
        J = pin.computeFrameJacobian(model, data, q, frame, _LWA)
        JJt = J @ J.T + damping * np.eye(6)
        Jpinv = J.T @ np.linalg.solve(JJt, np.eye(6))
        step = Jpinv @ np.clip(err, -0.1, 0.1)
        if it < max_iter // 2:  # posture pull early on only, so it cannot bias the converged pose
            step += (np.eye(model.nv) - Jpinv @ J) @ (0.05 * (mid - q))
        q = np.clip(q + step, lo, hi)
    pos_err, rot_err = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
    return IkResult(q, pos_err < tol_m and rot_err < tol_rad, pos_err, rot_err, it)
