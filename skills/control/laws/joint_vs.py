"""Joint-space variable stiffness (paper 000 Eq. 22-24).

The desired joints q_d follow the smoothed reference by closed-loop inverse kinematics (Eq. 24,
`skills.control.laws.joint_reference`); the mode's Cartesian stiffness K becomes the joint stiffness
K_j of Eq. 22 (`skills.control.stiffness_mapping`), with damping critical for the joint inertia M:

    tau = K_j (q_d - q) + D_j (dq_d - dq) + M ddq_d + C dq + g + J^T F_ff      (Eq. 23)

The inertial feed-forward M ddq_d (part of the compensating torque of Eq. 23) leaves the static
stiffness unchanged. K_j and D_j vary slowly with q and are refreshed on alternate steps (500 Hz
each). Eq. 22's normalisation (1 / peak_ratio: how much stiffer the reference's profile gets at its peak
than now) steps when a skill hands over to the next with another peak; it is low-passed with the
time constant `handover_time_s` (`NormalisationHandover`), so the joint stiffness, and with it the
torque, changes smoothly between references instead of in one control period. For a serial chain
the whole step (rigid-body terms, the alternate-step refresh, Eq. 24 and Eq. 23) is one compiled
call (`skills.control.law_steps.joint_vs_step`) on buffers allocated once; `compute_composed` is
the same step one building block at a time (other arms). Settings:
`controller: {joint: {stiffness_min_Nm_rad: 5.0, stiffness_max_Nm_rad: 1500.0, ik_gain_1_s: 200.0,
nullspace_frequency_rad_s: 5.0, handover_time_s: 0.05}}`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skills.control.damping import CriticalDamping
from skills.control.kernels import applied_stiffness, joint_torque
from skills.control.law_steps import (
    HANDOVER_SET,
    HANDOVER_VALUE,
    REFRESH_DAMPING,
    REFRESH_STIFFNESS,
    handover_step,
    joint_vs_params,
    joint_vs_step,
)
from skills.control.laws.base import ControlLaw, LawContext
from skills.control.laws.joint_reference import JointReference
from skills.control.limits import MAX_FREQUENCY_RAD_S as _MAX_FREQUENCY_RAD_S
from skills.control.limits import MAX_GAIN_1_S as _MAX_GAIN_1_S
from skills.control.limits import ROBOT_LIMITS as _LIMITS
from skills.control.settings import Settings, number
from skills.control.stiffness_mapping import JointStiffnessMap


class NormalisationHandover:
    """First-order low-pass of Eq. 22's normalisation, stepped once per refresh of K_j.

    The normalisation is the factor 1 / peak_ratio: how much stiffer the reference's profile gets at
    its peak than now (K_max of Eq. 22 = the current joint level times it). Within one reference it
    follows the profile; between references (e.g. a cut's learned profile, normalised to its peak,
    then a lift at a constant stiffness, its own peak) it steps. Filtered, the step becomes an
    exponential of time constant `time_constant_s`; a constant factor (e.g. 1, at a profile's peak
    or a constant stiffness) passes unchanged, so the filter adds no lag to the stiffness level.
    Its state is a 2-vector (`law_steps.handover_step`), which the compiled law step updates too."""

    def __init__(self, time_constant_s: float, step_s: float) -> None:
        self.gain = min(1.0, step_s / time_constant_s)
        self.state = np.zeros(2)
        """(value, whether set): `law_steps.HANDOVER_VALUE`, `law_steps.HANDOVER_SET`."""

    @property
    def value(self) -> float | None:
        """The filtered factor, None before the first one since the last reset."""
        return float(self.state[HANDOVER_VALUE]) if self.state[HANDOVER_SET] else None

    def reset(self) -> None:
        self.state[HANDOVER_SET] = 0.0

    def __call__(self, factor: float) -> float:
        return handover_step(self.state, self.gain, factor)


class JointVariableStiffness(ControlLaw):
    """Joint variable stiffness tracking the IK joints of the reference (see module doc)."""

    name = "joint"

    @dataclass(frozen=True)
    class Config(Settings):
        stiffness_min_Nm_rad: float = number(5.0, gt=0.0, le=_LIMITS.joint_stiffness_max_Nm_rad,
                                             doc="K_min of Eq. 22")
        stiffness_max_Nm_rad: float = number(1500.0, gt=0.0, le=_LIMITS.joint_stiffness_max_Nm_rad,
                                             doc="the robot's K_max of Eq. 22")
        ik_gain_1_s: float = number(200.0, gt=0.0, le=_MAX_GAIN_1_S, doc="closed-loop IK gain of Eq. 24")
        nullspace_frequency_rad_s: float = number(5.0, gt=0.0, le=_MAX_FREQUENCY_RAD_S,
                                                  doc="bandwidth of the posture pull")
        handover_time_s: float = number(0.05, gt=0.0, le=1.0,
                                        doc="time constant of Eq. 22's normalisation between references")

        def check(self) -> list[tuple[str, str, str]]:
            low, high = self.stiffness_min_Nm_rad, self.stiffness_max_Nm_rad
            if high <= low:
                return [("stiffness_max_Nm_rad",
                         f"{{name}} must exceed stiffness_min_Nm_rad ({low}), got {high}",
                         "e.g. stiffness_max_Nm_rad: 1500.0 (the default)")]
            return []

    def __init__(self, context: LawContext, config: Config) -> None:
        super().__init__(context, config)
        n = context.arm.model.nv
        self.joints = JointReference(context, config.ik_gain_1_s, config.nullspace_frequency_rad_s)
        self.stiffness_map = JointStiffnessMap(n, config.stiffness_min_Nm_rad, config.stiffness_max_Nm_rad)
        self._damping_n = CriticalDamping(n, floor_rad_s=1.0)
        self._n = n
        # K_j is refreshed on alternate control steps: the hand-over filter steps every 2 dt
        self.handover = NormalisationHandover(config.handover_time_s, 2.0 * context.dt_s)
        self._matrices = np.zeros((3, n, n))
        """K_j, D_j and the eigenvectors of K_jr (scratch), refreshed in place."""
        self._K_j, self._D_j = self._matrices[0], self._matrices[1]
        self._eigenvalues = np.zeros(n)
        """Of K_jr (scratch)."""
        self._params = joint_vs_params(self.stiffness_map.k_min, self.stiffness_map.k_max,
                                       self._damping_n.floor_sq, self.handover.gain)
        self._chain = context.dynamics.chain_packed
        """The arm's chain constants for the compiled step, None where pinocchio computes the terms."""
        self._fresh = True
        """No K_j and D_j since the last reset: the next step computes both."""
        self._phase = 0
        self._version = 0
        """Counts the refreshes of K_j (`applied_stiffness_N_m` recomputes when it changes)."""
        self._applied: tuple[int, np.ndarray] | None = None

    def reset(self, q: np.ndarray) -> None:
        self.joints.reset(q)
        self._fresh = True
        self._phase = 0
        self.handover.reset()

    def _refresh(self) -> int:
        """Which of K_j and D_j this step recomputes: both after a reset, then alternately (the two
        7x7 eigenproblems change slowly with q; at 500 Hz each they cost half as much per step)."""
        self._phase ^= 1
        if self._fresh:
            self._fresh = False
            refresh = REFRESH_STIFFNESS | REFRESH_DAMPING
        else:
            refresh = REFRESH_STIFFNESS if self._phase else REFRESH_DAMPING
        if refresh & REFRESH_STIFFNESS:
            self._version += 1
        return refresh

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        if self._chain is None:
            return self.compute_composed(q, dq)
        ctx = self.context
        dyn, sm, targets = ctx.dynamics, ctx.reference, ctx.targets
        peak_ratio = targets.stiffness_peak_ratio
        tau = np.empty(self._n)  # a new array: the caller may keep it
        # the whole step, Eq. 22-24, in one compiled call (`skills.control.law_steps`)
        joint_vs_step(self._chain, dyn.terms, q, dq, sm.K, math.nan if peak_ratio is None else peak_ratio,
                      targets.damping_ratio, sm.desired, targets.posture_q, sm.F, sm.F_active,
                      self._refresh(), self.joints.state, self.joints.params, self._matrices,
                      self._eigenvalues, self.handover.state, self._params, tau)
        return tau

    def compute_composed(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """`compute` as one call per building block (pinocchio's terms where the arm is not a serial
        chain of revolute joints); the compiled step equals it bit for bit."""
        ctx = self.context
        dyn, sm = ctx.dynamics, ctx.reference
        dyn.update_terms(q, dq)
        refresh = self._refresh()
        if refresh & REFRESH_STIFFNESS:
            self._K_j[:] = self.stiffness_map(dyn.J, sm.K, ctx.targets.stiffness_peak_ratio, self.handover)
        if refresh & REFRESH_DAMPING:
            self._damping_n(self._K_j, dyn.M, ctx.targets.damping_ratio, out=self._D_j)
        joints = self.joints
        joints.advance()
        # Eq. 23, plus the inertial feed-forward and the feed-forward wrench (compiled)
        tau = np.empty(self._n)
        joint_torque(self._K_j, self._D_j, dyn.M, dyn.nle, dyn.J, joints.q_d, joints.dq_d, joints.ddq_ff,
                     q, dq, sm.F, sm.F_active, tau)
        return tau

    def applied_stiffness_N_m(self) -> np.ndarray:
        """(J_v K_j^-1 J_v^T)^-1: the stiffness of Eq. 22's K_j seen at the tool (rotations free), which
        differs from the mode's K where Eq. 22 bounds it to the joint range. Computed when K_j changes."""
        if self._fresh:
            return super().applied_stiffness_N_m()
        K_j = self._K_j
        if self._applied is None or self._applied[0] != self._version:
            J = self.context.dynamics.J
            K_t = np.empty((3, 3))
            if not applied_stiffness(K_j, J, K_t):  # compiled; numpy for the singular case
                K_t = np.linalg.pinv(J[:3] @ np.linalg.solve(K_j, J[:3].T))
            self._applied = (self._version, K_t)
        return self._applied[1]
