"""Desired joints from the smoothed Cartesian reference, for the joint-space laws (paper 000 Eq. 24).

q_d integrates the damped pseudo-inverse J^T (J J^T + l I)^-1 of (v_d + k_ik e), the reference twist
plus the pose error at q_d (closed-loop inverse kinematics), plus a posture velocity projected into
J's null space. The posture velocity is low-passed at w_n (a second-order pull), so it starts from
zero instead of jumping to w_n (q_post - q_d) when the law starts or the posture changes. The
inertial feed-forward ddq_d is dq_d differentiated and filtered over 10 ms.
"""

from __future__ import annotations

import eigenpy
import numpy as np

from skills.control.laws.base import LawContext


class JointReference:
    """q_d, dq_d and ddq_d (filtered) tracking the smoothed reference; `advance` once per step."""

    def __init__(self, context: LawContext, ik_gain_1_s: float, nullspace_frequency_rad_s: float) -> None:
        self.context = context
        self.ik_gain_1_s = ik_gain_1_s
        self.nullspace_frequency_rad_s = nullspace_frequency_rad_s
        n = context.arm.model.nv
        self._n = n
        self._vd6 = np.zeros(6)
        self._ik_damping = 1e-4 * np.eye(6)
        self._llt_ik = eigenpy.LLT(np.eye(6))
        self._ddq_alpha = min(1.0, context.dt_s / 0.01)
        self.q_d = np.zeros(n)
        self.dq_d = np.zeros(n)
        self.ddq_ff = np.zeros(n)
        self._z_null = np.zeros(n)

    def reset(self, q: np.ndarray) -> None:
        self.q_d = q.copy()
        self.dq_d = np.zeros(self._n)
        self.ddq_ff = np.zeros(self._n)
        self._z_null = np.zeros(self._n)

    def advance(self) -> np.ndarray:
        """One control period of Eq. 24: updates q_d, ddq_ff; returns dq_d."""
        ctx = self.context
        dyn, sm, dt = ctx.dynamics, ctx.reference, ctx.dt_s
        H, Jd = dyn.kinematics_at(self.q_d)
        u = self._vd6
        u[:] = sm.twist
        u += self.ik_gain_1_s * np.array(sm.pose_error([H[0][3], H[1][3], H[2][3]],
                                                       [H[0][:3], H[1][:3], H[2][:3]]))
        llt = self._llt_ik
        llt.compute(Jd.dot(Jd.T) + self._ik_damping)
        JdT = Jd.T
        w_n = self.nullspace_frequency_rad_s
        self._z_null += (w_n * dt) * (w_n * (ctx.targets.posture_q - self.q_d) - self._z_null)
        z = self._z_null
        dq_d = JdT.dot(llt.solve(u - Jd.dot(z)))
        dq_d += z
        self.ddq_ff += self._ddq_alpha * ((dq_d - self.dq_d) / dt - self.ddq_ff)
        self.dq_d = dq_d
        self.q_d = np.clip(self.q_d + dt * dq_d, ctx.arm.q_min, ctx.arm.q_max)
        return dq_d
