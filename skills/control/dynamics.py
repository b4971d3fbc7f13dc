"""Rigid-body terms of the arm for one control step, computed once per step with pinocchio.

`ArmModel` describes the arm (a pinocchio model with a tool-centre-point frame, joint, torque and
torque-rate limits); `skills.control.robot` builds it and a backend hands it to the controller.
`ArmDynamics.update(q, dq)` fills every term the control laws use: the mass matrix M and its
Cholesky factorisation, M^-1 J^T, the task-space inertia Lambda = (J M^-1 J^T)^-1, the non-linear
effects (Coriolis + gravity), the TCP pose, the TCP Jacobian in the base frame, the TCP twist and
its drift acceleration J_dot dq. For a serial chain of revolute joints (the Panda) the pinocchio
terms are one compiled call (`skills.control.rigid_body`, equal to pinocchio's to rounding); other
models use pinocchio's algorithms. The small dense solves run compiled (`skills.control.kernels`),
which costs about a microsecond where numpy.linalg costs tens.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from skills.control import kernels
from skills.control.rigid_body import SerialChain

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SINGULAR_GUARD = 1e-6
"""Added to J M^-1 J^T before inversion: bounds Lambda near singular configurations."""


def terms_size(n: int) -> int:
    """Length of `ArmDynamics.terms` for n joints."""
    return n * n + n + 16 + 6 * n + 6 + 6 * n + 36


@kernels.jit
def terms_views(terms, n):
    """M (n, n), nle (n), the TCP pose H (4, 4), J (6, n), drift (6), M^-1 J^T (n, 6) and Lambda
    (6, 6): views of the flat `ArmDynamics.terms` (the one layout, for Python and compiled code)."""
    M = terms[0:n * n].reshape((n, n))
    o = n * n
    nle = terms[o:o + n]
    o += n
    H = terms[o:o + 16].reshape((4, 4))
    o += 16
    J = terms[o:o + 6 * n].reshape((6, n))
    o += 6 * n
    drift = terms[o:o + 6]
    o += 6
    MinvJt = terms[o:o + 6 * n].reshape((n, 6))
    o += 6 * n
    Lambda = terms[o:o + 36].reshape((6, 6))
    return M, nle, H, J, drift, MinvJt, Lambda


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
        self.terms = np.zeros(terms_size(n))
        """M, nle, the TCP pose, J, drift, M^-1 J^T and Lambda in one buffer (`terms_views`), so that a
        compiled law step takes them as one argument (`skills.control.law_steps`)."""
        views = terms_views(self.terms, n)
        self.M, self.nle, self.homogeneous, self.J, self.drift, self.MinvJt, self.Lambda = views
        """(`homogeneous`: the TCP pose as a 4x4 homogeneous matrix, base frame.)"""
        self.M[:] = np.eye(n)
        self.Lambda[:] = np.eye(6)
        self.homogeneous[:] = np.eye(4)
        self.homogeneous_rows: list[list[float]] = self.homogeneous.tolist()
        self.twist = np.zeros(6)
        self._kin_data = arm.model.createData()
        self.chain = SerialChain.from_model(arm.model, arm.tcp_frame_id)
        """The compiled rigid-body terms, or None where pinocchio's algorithms are used."""
        self._chain_terms = None if self.chain is None else self.chain.bound_terms()
        self.chain_packed = None if self.chain is None else self.chain.packed()
        """The chain's constants in one array, for law steps compiled with the terms
        (`skills.control.law_steps`); None where pinocchio computes the terms."""

    def update(self, q: np.ndarray, dq: np.ndarray, *, task_inertia: bool = True) -> None:
        """All terms at (q, dq); `task_inertia=False` keeps the previous M^-1 J^T and Lambda."""
        self.update_terms(q, dq)
        self.homogeneous_rows = self.homogeneous.tolist()
        self.twist = self.J.dot(dq)
        if task_inertia:
            self.update_task_inertia()

    def update_terms(self, q: np.ndarray, dq: np.ndarray) -> None:
        """The pinocchio terms only: M, C dq + g, the TCP pose, Jacobian and drift J_dot dq (a law
        that does its own arithmetic in a compiled kernel calls this instead of `update`). The
        compiled chain writes them in place: read them within the step, copy what is kept."""
        if self._chain_terms is not None:
            self._chain_terms(q, dq, self.M, self.nle, self.homogeneous, self.J, self.drift)
            return
        m, d, f = self.model, self.data, self.frame
        # the four calls cost less than computeAllTerms, which also computes centroidal terms
        self.M = pin.crba(m, d, q)  # symmetric mass matrix
        self.nle = pin.rnea(m, d, q, dq, self._zero)  # Coriolis + gravity
        pin.computeJointJacobians(m, d, q)
        pin.forwardKinematics(m, d, q, dq, self._zero)  # frame accelerations at ddq = 0: J_dot dq
        self.homogeneous = pin.updateFramePlacement(m, d, f).homogeneous
        self.J = pin.getFrameJacobian(m, d, f, _LWA)
        self.drift = pin.getFrameClassicalAcceleration(m, d, f, _LWA).vector

    def update_task_inertia(self) -> None:
        """M^-1 J^T and Lambda from the current M and J (in place, compiled; a mass matrix that is not
        positive definite, which a rigid arm's never is, keeps the previous values)."""
        kernels.task_inertia(self.M, self.J, SINGULAR_GUARD, self.MinvJt, self.Lambda)

    @property
    def position(self) -> np.ndarray:
        """TCP position (m, base frame) at the last update."""
        return self.homogeneous[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        """TCP rotation (base frame) at the last update."""
        return self.homogeneous[:3, :3]

    def kinematics_at(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP pose (4x4 homogeneous) and base-frame Jacobian at `q` (new arrays; separate scratch data)."""
        if self.chain is not None:
            H, J = np.empty((4, 4)), np.empty((6, self.n))
            self.chain.kinematics(q, H, J)
            return H, J
        d = self._kin_data
        pin.computeJointJacobians(self.model, d, q)
        H = pin.updateFramePlacement(self.model, d, self.frame).homogeneous
        return H, pin.getFrameJacobian(self.model, d, self.frame, _LWA)
