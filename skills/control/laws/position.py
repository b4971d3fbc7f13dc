"""Joint position control (baseline): stiff computed torque tracking the IK joints of the reference.

    tau = M (w^2 (q_d - q) + 2 w (dq_d - dq) + ddq_d) + C dq + g

with q_d from closed-loop inverse kinematics of the smoothed reference (paper 000 Eq. 24,
`skills.control.laws.joint_reference`). The reference stiffness is not used. For a serial chain the
whole step is one compiled call (`skills.control.law_steps.position_law_step`). Settings:
`controller: {position: {frequency_rad_s: 30.0, ik_gain_1_s: 200.0, nullspace_frequency_rad_s: 5.0}}`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.control.kernels import position_torque
from skills.control.law_steps import position_law_step
from skills.control.laws.base import ControlLaw, LawContext
from skills.control.laws.joint_reference import JointReference
from skills.control.limits import MAX_FREQUENCY_RAD_S as _MAX_FREQUENCY_RAD_S
from skills.control.limits import MAX_GAIN_1_S as _MAX_GAIN_1_S
from skills.control.settings import Settings, number


class JointPosition(ControlLaw):
    """Computed-torque joint position control (see module doc)."""

    name = "position"
    applies_stiffness = False

    @dataclass(frozen=True)
    class Config(Settings):
        frequency_rad_s: float = number(30.0, gt=0.0, le=_MAX_FREQUENCY_RAD_S,
                                        doc="closed-loop natural frequency w")
        ik_gain_1_s: float = number(200.0, gt=0.0, le=_MAX_GAIN_1_S, doc="closed-loop IK gain of Eq. 24")
        nullspace_frequency_rad_s: float = number(5.0, gt=0.0, le=_MAX_FREQUENCY_RAD_S,
                                                  doc="bandwidth of the posture pull")

    def __init__(self, context: LawContext, config: Config) -> None:
        super().__init__(context, config)
        self.joints = JointReference(context, config.ik_gain_1_s, config.nullspace_frequency_rad_s)
        self._w = float(config.frequency_rad_s)

    def applied_stiffness_N_m(self) -> np.ndarray:
        """Position control has no stiffness to speak of: NaN."""
        return np.full((3, 3), np.nan)

    def reset(self, q: np.ndarray) -> None:
        self.joints.reset(q)

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        chain = self.context.dynamics.chain_packed
        if chain is None:
            return self.compute_composed(q, dq)
        ctx = self.context
        joints = self.joints
        tau = np.empty(self.context.arm.model.nv)  # a new array: the caller may keep it
        # the whole step in one compiled call (`skills.control.law_steps`)
        position_law_step(chain, ctx.dynamics.terms, q, dq, ctx.reference.desired, ctx.targets.posture_q,
                          joints.state, joints.params, self._w, tau)
        return tau

    def compute_composed(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """`compute` as one call per building block (pinocchio's terms where the arm is not a serial
        chain of revolute joints); the compiled step equals it bit for bit."""
        dyn = self.context.dynamics
        dyn.update_terms(q, dq)
        joints = self.joints
        joints.advance()
        tau = np.empty(self.context.arm.model.nv)
        position_torque(dyn.M, dyn.nle, joints.q_d, joints.dq_d, joints.ddq_ff, q, dq, self._w, tau)
        return tau
