"""The hybrid lambda-weighted law (paper 003 Eq. 7): tau = J^T R (lambda K (x - x_r) + F).

In the selection frame R (the reference's `selection_frame_R`, columns = its axes in the base frame)
each axis d weighs the stiffness by lambda_d in [0, 1] (`selection_lambda`): lambda_d = 1 is
impedance (a static external force deflects the tool by K^-1 F), lambda_d = 0 is pure force
control (the law applies exactly F along that axis, whatever the position). F is the force the law
pushes with: the opposite of the reference's `desired_force_N` (which, as the wrist sensor reports
it, is the force the environment should exert on the tool), saturated at the robot's feed-forward
bound. The weighted stiffness is applied symmetrically, K_lambda = S K S with S = R diag(sqrt
lambda) R^T, which is R diag(lambda) R^T K when K is diagonal in R (Eq. 7 literally) and stays
symmetric positive semi-definite when it is not. Everything else is the `cartesian` law's: damping
designed critical for the actual task-space inertia Lambda on the unweighted stiffness K (so a
force-controlled axis keeps the damping of its impedance: no effect at rest, stable in contact),
gravity and Coriolis compensation, null-space posture, feed-forward wrench and inertia shaping by
feed-forward; the host enforces the torque and torque-rate limits. lambda and F are low-passed
(`transition_time_s`) so a new state's weights do not step the torques. For a serial chain the
step (rigid-body terms, the alternate-step refresh of Lambda and D, the torque) is the Cartesian
law's one compiled call (`skills.control.law_steps.cartesian_law_step`) with the weighted
stiffness; `compute_composed` is the same step one building block at a time (other arms).
Settings: `controller: {hybrid: {nullspace_frequency_rad_s: 5.0, transition_time_s: 0.05}}`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from skills.control.laws.base import LawContext
from skills.control.laws.cartesian import TaskSpaceLaw
from skills.control.limits import MAX_FREQUENCY_RAD_S as _MAX_FREQUENCY_RAD_S
from skills.control.limits import ROBOT_LIMITS
from skills.control.settings import Settings, number


class HybridImpedance(TaskSpaceLaw):
    """Paper 003 Eq. 7 (see module doc)."""

    name = "hybrid"
    channels: ClassVar[dict[str, tuple[int, ...]]] = {"lambda": (3,), "F_hybrid": (3,)}

    @dataclass(frozen=True)
    class Config(Settings):
        nullspace_frequency_rad_s: float = number(5.0, gt=0.0, le=_MAX_FREQUENCY_RAD_S,
                                                  doc="natural frequency w_n of the posture")
        transition_time_s: float = number(0.05, gt=0.0, le=2.0,
                                          doc="time constant of the lambda and force low-pass")

    def __init__(self, context: LawContext, config: Config) -> None:
        super().__init__(context, config)
        w_n = config.nullspace_frequency_rad_s
        self._setup((w_n * w_n) * np.ones(context.arm.model.nv), 2.0 * w_n)  # K_o dQ/dq = w_n^2 (q_post - q)
        self._alpha = min(1.0, context.dt_s / config.transition_time_s)
        self._lambda = np.ones(3)
        self._force = np.zeros(3)
        self._K_applied = np.zeros((3, 3))
        self._K_w = np.zeros((6, 6))
        """The weighted stiffness K_lambda (translational block S K S, cross blocks weighted once)."""
        self._F = np.zeros(6)
        self._K_key: tuple = ()
        self._settled: tuple | None = None

    def reset(self, q: np.ndarray) -> None:
        super().reset(q)
        self._K_key = ()
        self._settled = None
        self._lambda[:] = 1.0
        self._force[:] = 0.0

    def _targets(self) -> tuple[np.ndarray, np.ndarray]:
        """The low-passed lambda (3) and pushing force (3, base frame)."""
        t = self.context.targets
        sources = (t.selection_lambda, t.desired_force_N)
        if self._settled is not None and self._settled[0] is sources[0] and self._settled[1] is sources[1]:
            return self._lambda, self._force  # settled on this reference's values: nothing to filter
        lam = t.selection_lambda if t.selection_lambda is not None else np.ones(3)
        force = np.zeros(3) if t.desired_force_N is None else -t.desired_force_N
        norm = float(np.linalg.norm(force))
        if norm > ROBOT_LIMITS.feedforward_force_max_N:
            force = force * (ROBOT_LIMITS.feedforward_force_max_N / norm)
        a = self._alpha
        settled = True
        for current, target in ((self._lambda, lam), (self._force, force)):
            gap = target - current
            if np.abs(gap).max() < 1e-6:  # settled: snap
                current[:] = target
            else:
                current += a * gap
                settled = False
        self._settled = sources if settled else None
        return self._lambda, self._force

    def _torque_terms(self, K6: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
        """(K_lambda, F, True): the weighted stiffness (recomputed when K, R or lambda changed) and the
        wrench the law pushes with (the smoothed feed-forward plus the low-passed pushing force); the
        damping stays designed on the unweighted K."""
        lam, force = self._targets()
        R = self.context.targets.selection_frame_R
        lam_list = lam.tolist()
        k_K, k_R, k_lam = self._K_key or (None, None, None)
        if K6 is not k_K or R is not k_R or lam_list != k_lam:  # the weighted stiffness changed
            self._K_key = (K6, R, lam_list)
            s = np.sqrt(lam)
            S = (R * s) @ R.T if R is not None else np.diag(s)
            K_w = K6.copy()
            K_w[:3, :3] = S @ K6[:3, :3] @ S
            K_w[:3, 3:] = S @ K6[:3, 3:]
            K_w[3:, :3] = K6[3:, :3] @ S
            self._K_w = K_w
            self._K_applied = K_w[:3, :3].copy()
        sm, F = self.context.reference, self._F
        if sm.F_active:
            F[:] = sm.F
        else:
            F[:] = 0.0
        F[:3] += force
        return self._K_w, F, True

    def record(self, rows: dict[str, np.ndarray], i: int) -> None:
        rows["lambda"][i] = self._lambda
        rows["F_hybrid"][i] = self._force

    def applied_stiffness_N_m(self) -> np.ndarray:
        return self._K_applied
