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

from skills.control.damping import CriticalDamping
from skills.control.dynamics import SINGULAR_GUARD
from skills.control.kernels import cartesian_step
from skills.control.law_steps import EXPLICIT_DAMPING, TaskSpaceRefresh, cartesian_law_step, cartesian_params
from skills.control.laws.base import ControlLaw, LawContext
from skills.control.laws.cartesian import refresh_composed
from skills.control.limits import MAX_FREQUENCY_RAD_S as _MAX_FREQUENCY_RAD_S
from skills.control.limits import ROBOT_LIMITS
from skills.control.settings import Settings, number


class HybridImpedance(ControlLaw):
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
        arm = context.arm
        self._damping6 = CriticalDamping(6, floor_rad_s=1.0)
        w_n = config.nullspace_frequency_rad_s
        self._posture_gain = (w_n * w_n) * np.ones(arm.model.nv)  # K_o dQ/dq = w_n^2 (q_post - q)
        self._null_damping = 2.0 * w_n
        self._alpha = min(1.0, context.dt_s / config.transition_time_s)
        self._lambda = np.ones(3)
        self._force = np.zeros(3)
        self._K_applied = np.zeros((3, 3))
        self._K_w = np.zeros((6, 6))
        """The weighted stiffness K_lambda (translational block S K S, cross blocks weighted once)."""
        self._F = np.zeros(6)
        self._D = np.zeros((6, 6))
        """The damping (designed on the unweighted K), refreshed in place."""
        self._K_key: tuple = ()
        self._settled: tuple | None = None
        self._refresh = TaskSpaceRefresh()
        self._n = arm.model.nv
        self._params = cartesian_params(SINGULAR_GUARD, self._damping6.floor_sq, self._null_damping,
                                        self._posture_gain)
        self._no_damping = np.zeros((3, 3))
        """Stands for the explicit translational damping where the reference gives none."""
        self._chain = context.dynamics.chain_packed
        """The arm's chain constants for the compiled step, None where pinocchio computes the terms."""

    def reset(self, q: np.ndarray) -> None:
        self._refresh.reset()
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

    def _weighted(self, K6: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K_lambda, F): the weighted stiffness (recomputed when K, R or lambda changed) and the
        wrench the law pushes with (the smoothed feed-forward plus the low-passed pushing force)."""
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
        return self._K_w, F

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        if self._chain is None:
            return self.compute_composed(q, dq)
        ctx = self.context
        dyn, sm, targets = ctx.dynamics, ctx.reference, ctx.targets
        K6 = sm.K
        refresh = self._refresh(K6, targets.damping_translational is not None)
        D_t = targets.damping_translational if refresh & EXPLICIT_DAMPING else self._no_damping
        K_w, F = self._weighted(K6)
        tau = np.empty(self._n)  # a new array: the caller may keep it
        # the Cartesian law's whole step (`skills.control.law_steps`): the damping designed on K, the
        # torque with the weighted stiffness and the pushing force as feed-forward
        cartesian_law_step(self._chain, dyn.terms, q, dq, refresh, K6, K_w, targets.damping_ratio, D_t,
                           self._D, sm.desired, sm.a_ff, F, True, targets.posture_q, self._params, tau)
        return tau

    def compute_composed(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """`compute` as one call per building block (pinocchio's terms where the arm is not a serial
        chain of revolute joints); the compiled step equals it bit for bit."""
        ctx = self.context
        dyn, sm = ctx.dynamics, ctx.reference
        dyn.update_terms(q, dq)
        K6 = sm.K
        refresh = self._refresh(K6, ctx.targets.damping_translational is not None)
        refresh_composed(refresh, dyn, self._damping6, K6, ctx.targets, self._D)
        K_w, F = self._weighted(K6)
        tau = np.empty(q.shape[0])
        cartesian_step(dyn.M, dyn.nle, dyn.J, dyn.drift, dyn.homogeneous, q, dq, sm.desired, sm.a_ff,
                       K_w, F, True, self._D, dyn.MinvJt, dyn.Lambda, ctx.targets.posture_q,
                       self._posture_gain, self._null_damping, tau)
        return tau

    def record(self, rows: dict[str, np.ndarray], i: int) -> None:
        rows["lambda"][i] = self._lambda
        rows["F_hybrid"][i] = self._force

    def applied_stiffness_N_m(self) -> np.ndarray:
        return self._K_applied
