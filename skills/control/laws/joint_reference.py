"""Desired joints from the smoothed Cartesian reference, for the joint-space laws (paper 000 Eq. 24).

q_d integrates the damped pseudo-inverse J^T (J J^T + l I)^-1 of (v_d + k_ik e), the reference twist
plus the pose error at q_d (closed-loop inverse kinematics), plus a posture velocity projected into
J's null space. The posture velocity is low-passed at w_n (a second-order pull), so it starts from
zero instead of jumping to w_n (q_post - q_d) when the law starts or the posture changes. The
inertial feed-forward ddq_d is dq_d differentiated and filtered over 10 ms. The compiled law steps
run the same period inside their one call (`skills.control.law_steps.advance_joints`).
"""

from __future__ import annotations

import numpy as np

from skills.control.kernels import joint_reference_step
from skills.control.law_steps import joint_reference_params
from skills.control.laws.base import LawContext


class JointReference:
    """q_d, dq_d and ddq_d (filtered) tracking the smoothed reference; `advance` once per step."""

    def __init__(self, context: LawContext, ik_gain_1_s: float, nullspace_frequency_rad_s: float) -> None:
        self.context = context
        self.ik_gain_1_s = float(ik_gain_1_s)
        self.nullspace_frequency_rad_s = float(nullspace_frequency_rad_s)
        n = context.arm.model.nv
        self._n = n
        self.ik_damping = 1e-4
        self.ddq_alpha = min(1.0, context.dt_s / 0.01)
        self.state = np.zeros((4, n))
        """Rows q_d, dq_d, ddq_ff and the posture velocity, updated in place (a compiled law step
        takes the four as one argument)."""
        self.q_d, self.dq_d, self.ddq_ff, self._z_null = self.state
        self.params = joint_reference_params(self.ik_gain_1_s, self.ik_damping,
                                             self.nullspace_frequency_rad_s, context.dt_s, self.ddq_alpha,
                                             context.arm.q_min, context.arm.q_max)
        """The constants above as one array, for the compiled law steps (`law_steps.advance_joints`)."""

    def reset(self, q: np.ndarray) -> None:
        self.state[:] = 0.0
        self.q_d[:] = q

    def advance(self) -> np.ndarray:
        """One control period of Eq. 24 (compiled, `kernels.joint_reference_step`): updates q_d,
        dq_d and ddq_ff in place; returns dq_d."""
        ctx = self.context
        dyn, sm = ctx.dynamics, ctx.reference
        H, Jd = dyn.kinematics_at(self.q_d)
        joint_reference_step(H, Jd, sm.desired, self.ik_gain_1_s, self.ik_damping,
                             ctx.targets.posture_q, self.nullspace_frequency_rad_s, ctx.dt_s, self.ddq_alpha,
                             ctx.arm.q_min, ctx.arm.q_max, self._z_null, self.q_d, self.dq_d, self.ddq_ff)
        return self.dq_d
