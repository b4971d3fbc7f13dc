"""Inverse kinematics of the TCP (damped least squares within joint limits) and workspace checks.

Skills check a target's reachability before they move (up to 300 iterations per target, several
targets per skill); for a serial-chain arm the iterations run as one compiled call on the chain's
kinematics (`ik_iterations`), otherwise on pinocchio's. The two agree to rounding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from skills.control.dynamics import ArmModel
from skills.control.kernels import cholesky, cholesky_solve, jit
from skills.control.kernels import pose_error as pose_error_into
from skills.control.rigid_body import chain_kinematics_packed
from skills.control.rotations import wxyz_from_rotation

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
             damping: float = 1e-3, margin_rad: float = 0.02, chain: np.ndarray | None = None) -> IkResult:
    """Damped least-squares IK from `q0`, clamped to the joint limits (minus `margin_rad`).

    Pulls the redundant joint towards mid-range in the null space during the first half of the
    iterations. `success` means both errors are
    within tolerance; the result is then a configuration that reaches the pose within limits.
    `chain`: the arm's `SerialChain.packed()` constants, to iterate compiled (`ik_iterations`).
    """
    lo, hi = arm.q_min + margin_rad, arm.q_max - margin_rad
    mid = 0.5 * (arm.q_min + arm.q_max)
    q = np.clip(np.asarray(q0, dtype=float).copy(), lo, hi)
    if chain is not None:
        desired = np.concatenate([np.asarray(p_d, dtype=float), wxyz_from_rotation(R_d)])
        err = np.empty(6)
        it = ik_iterations(chain, desired, q, lo, hi, mid, tol_m, tol_rad, max_iter, damping, err)
    else:
        it, err = _pinocchio_iterations(arm, p_d, R_d, q, lo, hi, mid, tol_m, tol_rad, max_iter, damping)
    pos_err, rot_err = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
    return IkResult(q, pos_err < tol_m and rot_err < tol_rad, pos_err, rot_err, it)


def _pinocchio_iterations(arm: ArmModel, p_d, R_d, q, lo, hi, mid, tol_m, tol_rad, max_iter,
                          damping) -> tuple[int, np.ndarray]:
    """`ik_iterations` on pinocchio's kinematics (any arm): q in place; (iterations, last error)."""
    model, frame = arm.model, arm.tcp_frame_id
    data = model.createData()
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
        q[:] = np.clip(q + step, lo, hi)
    return it, err


@jit
def ik_iterations(chain, desired, q, lo, hi, mid, tol_m, tol_rad, max_iter, damping, err):
    """The iterations of `solve_ik` on a serial chain (`SerialChain.packed()`), q in place, towards
    `desired` (position, quaternion w x y z); `err` ends as the last pose error. Returns the count."""
    n = q.shape[0]
    H, J = np.empty((4, 4)), np.empty((6, n))
    A, L, X = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6))
    pinv, step, e, Jp = np.empty((n, 6)), np.empty(n), np.empty(6), np.empty(6)
    it = 0
    while it < max_iter:
        it += 1
        chain_kinematics_packed(chain, q, H, J)
        pose_error_into(H, desired, err)
        if (math.sqrt(err[0] * err[0] + err[1] * err[1] + err[2] * err[2]) < tol_m
                and math.sqrt(err[3] * err[3] + err[4] * err[4] + err[5] * err[5]) < tol_rad):
            break
        # J^+ = J^T (J J^T + damping I)^-1
        for i in range(6):
            for j in range(6):
                s = damping if i == j else 0.0
                for k in range(n):
                    s += J[i, k] * J[j, k]
                A[i, j] = s
                X[i, j] = 1.0 if i == j else 0.0
        if not cholesky(A, L):
            break  # cannot happen with damping > 0; keeps the last q
        cholesky_solve(L, X, X)
        for k in range(n):
            for j in range(6):
                s = 0.0
                for i in range(6):
                    s += J[i, k] * X[i, j]
                pinv[k, j] = s
        for i in range(6):
            e[i] = min(max(err[i], -0.1), 0.1)
        for k in range(n):
            s = 0.0
            for j in range(6):
                s += pinv[k, j] * e[j]
            step[k] = s
        if it < max_iter // 2:  # the posture pull (I - J^+ J) v, v = 0.05 (mid - q)
            for i in range(6):
                s = 0.0
                for k in range(n):
                    s += J[i, k] * 0.05 * (mid[k] - q[k])
                Jp[i] = s
            for k in range(n):
                s = 0.0
                for j in range(6):
                    s += pinv[k, j] * Jp[j]
                step[k] += 0.05 * (mid[k] - q[k]) - s
        for k in range(n):
            q[k] = min(max(q[k] + step[k], lo[k]), hi[k])
    return it
