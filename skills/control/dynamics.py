"""Rigid-body terms of the arm for one control step, computed once per step with pinocchio.

`ArmModel` describes the arm (a pinocchio model with a tool-centre-point frame, joint, torque and
torque-rate limits); `skills.control.robot` builds it and a backend hands it to the controller.
`ArmDynamics.update(q, dq)` fills every term the control laws use: the mass matrix M and its
Cholesky factorisation, M^-1 J^T, the task-space inertia Lambda = (J M^-1 J^T)^-1, the non-linear
effects (Coriolis + gravity), the TCP pose, the TCP Jacobian in the base frame, the TCP twist and
its drift acceleration J_dot dq. Small dense solves use eigenpy (Eigen), which costs a few
microseconds where numpy.linalg costs tens.
"""

from __future__ import annotations

from dataclasses import dataclass

import eigenpy
import numpy as np
import pinocchio as pin

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class ArmModel:
    """A torque-controlled arm: pinocchio model, TCP frame id, joint limits, torque and torque-rate
    limits (the controller's always-on saturation), joint names (the backend's joint order)."""

    model: pin.Model
    tcp_frame_id: int
    torque_limits_Nm: np.ndarray
    q_min: np.ndarray
    q_max: np.ndarray
    torque_rate_limit_Nm_s: float
    joint_names: tuple[str, ...]

    @property
    def nq(self) -> int:
        return self.model.nq


class ArmDynamics:
    """Pinocchio terms at the current (q, dq); call `update` once per control step."""

    def __init__(self, arm: ArmModel) -> None:
        self.arm = arm
        self.model = arm.model
        self.data = arm.model.createData()
        self.frame = arm.tcp_frame_id
        n = arm.model.nv
        self.n = n
        self._zero = np.zeros(n)
        self._eye6 = np.eye(6)
        self._singular_guard = 1e-6 * np.eye(6)
        self._llt_M = eigenpy.LLT(np.eye(n))
        self._llt_L = eigenpy.LLT(np.eye(6))
        self.M = np.eye(n)
        self.nle = np.zeros(n)
        self.J = np.zeros((6, n))
        self.MinvJt = np.zeros((n, 6))
        self.Lambda = np.eye(6)
        self.homogeneous = np.eye(4)
        """TCP pose as a 4x4 homogeneous matrix (base frame)."""
        self.homogeneous_rows: list[list[float]] = self.homogeneous.tolist()
        self.twist = np.zeros(6)
        self.drift = np.zeros(6)
        self._kin_data = arm.model.createData()

    def update(self, q: np.ndarray, dq: np.ndarray, *, task_inertia: bool = True) -> None:
        """All terms at (q, dq); `task_inertia=False` keeps the previous M^-1 J^T and Lambda."""
        m, d, f = self.model, self.data, self.frame
        # the four calls cost less than computeAllTerms, which also computes centroidal terms
        self.M = M = pin.crba(m, d, q)  # symmetric mass matrix
        self.nle = pin.rnea(m, d, q, dq, self._zero)  # Coriolis + gravity
        pin.computeJointJacobians(m, d, q)
        pin.forwardKinematics(m, d, q, dq, self._zero)  # frame accelerations at ddq = 0: J_dot dq
        self.homogeneous = H = pin.updateFramePlacement(m, d, f).homogeneous
        self.homogeneous_rows = H.tolist()
        self.J = J = pin.getFrameJacobian(m, d, f, _LWA)
        self.twist = J.dot(dq)
        self.drift = pin.getFrameClassicalAcceleration(m, d, f, _LWA).vector
        if task_inertia:
            self._llt_M.compute(M)
            self.MinvJt = X = self._llt_M.solve(J.T)
            L_inv = J.dot(X)
            L_inv += self._singular_guard  # bounds Lambda near singular configurations
            self._llt_L.compute(L_inv)
            self.Lambda = self._llt_L.solve(self._eye6)

    @property
    def position(self) -> np.ndarray:
        """TCP position (m, base frame) at the last update."""
        return self.homogeneous[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        """TCP rotation (base frame) at the last update."""
        return self.homogeneous[:3, :3]

    def kinematics_at(self, q: np.ndarray) -> tuple[list[list[float]], np.ndarray]:
        """TCP pose (4x4 as nested lists) and base-frame Jacobian at `q` (separate scratch data)."""
        d = self._kin_data
        pin.computeJointJacobians(self.model, d, q)
        H = pin.updateFramePlacement(self.model, d, self.frame).homogeneous.tolist()
        return H, pin.getFrameJacobian(self.model, d, self.frame, _LWA)
