"""Cartesian impedance with null-space posture (paper 001 Eq. 8-13, 19-31).

    F   = K e + D (v_d - v) + F_ff + Lambda (a_d - J_dot dq)
    tau = J^T F + N^T tau_n + C dq + g,   N^T = I - J^T Lambda J M^-1,
    tau_n = M (K_o dQ/dq - 2 w_n dq),     Q = -1/2 sum ((q_i - q_post,i) / (q_max,i - q_min,i))^2

with e = (p_d - p, log(R_d R^T)) and Lambda = (J M^-1 J^T)^-1 the actual task-space inertia. The
stiffness K acts on the pose error directly (no Lambda-scaling of gains), so a static force F
deflects the tool by K^-1 F in every configuration. The inertia is shaped by feed-forward only
(Lambda a_d), and D is designed critical for the actual Lambda (see `skills.control.damping`);
a reference with an explicit translational damping (`damping_translational_N_s_m`, e.g. the paper's
D = diag(100, 100, 150) N s/m) replaces the translational block of that design (and the cross
terms), the rotational block staying designed. Zero stiffness along an axis (collaboration) leaves
that axis to the damping alone.
Lambda (with M^-1 J^T) and D vary slowly with q and are refreshed on alternate steps (500 Hz each);
everything else, including M, C dq, g, J and the pose, is computed every step. For a serial chain
the whole step, rigid-body terms included, is one compiled call (`skills.control.law_steps`);
otherwise the arithmetic after the pinocchio terms is (`skills.control.kernels.cartesian_step`).
The null-space posture gain K_o is w_n^2 (q_max - q_min)^2 per joint, i.e. a posture spring of
natural frequency w_n. Settings: `controller: {cartesian: {nullspace_frequency_rad_s: 5.0}}`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.control.damping import CriticalDamping
from skills.control.dynamics import SINGULAR_GUARD
from skills.control.kernels import cartesian_step
from skills.control.law_steps import (
    EXPLICIT_DAMPING,
    REFRESH_DAMPING,
    REFRESH_INERTIA,
    TaskSpaceRefresh,
    cartesian_law_step,
    cartesian_params,
)
from skills.control.laws.base import ControlLaw, LawContext
from skills.control.limits import MAX_FREQUENCY_RAD_S as _MAX_FREQUENCY_RAD_S
from skills.control.settings import Settings, number


class TaskSpaceLaw(ControlLaw):
    """The step the Cartesian and hybrid laws share: the rigid-body terms, the alternate-step refresh
    of Lambda and of D (critical for the reference's K), and the torque of
    `kernels.cartesian_step`, compiled whole for a serial chain (`compute`) or one building block at
    a time (`compute_composed`). A subclass gives its posture gain (`_setup`) and the stiffness and
    wrench the torque uses (`_torque_terms`)."""

    def _setup(self, posture_gain: np.ndarray, null_damping: float) -> None:
        context = self.context
        self._damping6 = CriticalDamping(6, floor_rad_s=1.0)
        self._posture_gain = posture_gain
        self._null_damping = null_damping
        self._D = np.zeros((6, 6))
        """The damping, refreshed in place."""
        self._refresh = TaskSpaceRefresh()
        self.n = context.arm.model.nv
        self._params = cartesian_params(SINGULAR_GUARD, self._damping6.floor_sq, null_damping, posture_gain)
        self._no_damping = np.zeros((3, 3))
        """Stands for the explicit translational damping where the reference gives none."""
        self._chain = context.dynamics.chain_packed
        """The arm's chain constants for the compiled step, None where pinocchio computes the terms."""

    def reset(self, q: np.ndarray) -> None:
        self._refresh.reset()

    def _torque_terms(self, K: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
        """(stiffness, feed-forward wrench, whether it is active) of the torque, for the reference's K."""
        sm = self.context.reference
        return K, sm.F, sm.F_active

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        if self._chain is None:
            return self.compute_composed(q, dq)
        ctx = self.context
        dyn, sm, targets = ctx.dynamics, ctx.reference, ctx.targets
        K = sm.K
        refresh = self._refresh(K, targets.damping_translational is not None)
        D_t = targets.damping_translational if refresh & EXPLICIT_DAMPING else self._no_damping
        K_w, F, F_active = self._torque_terms(K)
        tau = np.empty(self.n)  # a new array: the caller may keep it
        # the whole step in one compiled call (`skills.control.law_steps`)
        cartesian_law_step(self._chain, dyn.terms, q, dq, refresh, K, K_w, targets.damping_ratio, D_t,
                           self._D, sm.desired, sm.a_ff, F, F_active, targets.posture_q, self._params, tau)
        return tau

    def compute_composed(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """`compute` as one call per building block (pinocchio's terms where the arm is not a serial
        chain of revolute joints); the compiled step equals it bit for bit."""
        ctx = self.context
        dyn, sm = ctx.dynamics, ctx.reference
        dyn.update_terms(q, dq)
        K = sm.K
        refresh = self._refresh(K, ctx.targets.damping_translational is not None)
        refresh_composed(refresh, dyn, self._damping6, K, ctx.targets, self._D)
        K_w, F, F_active = self._torque_terms(K)
        tau = np.empty(self.n)
        # null-space posture (Eq. 12-13) folded into the task wrench:
        # N^T tau_n = tau_n - J^T Lambda J M^-1 tau_n
        cartesian_step(dyn.M, dyn.nle, dyn.J, dyn.drift, dyn.homogeneous, q, dq, sm.desired,
                       sm.a_ff, K_w, F, F_active, self._D, dyn.MinvJt, dyn.Lambda, ctx.targets.posture_q,
                       self._posture_gain, self._null_damping, tau)
        return tau


class CartesianImpedance(TaskSpaceLaw):
    """Cartesian impedance with null-space posture (see module doc)."""

    name = "cartesian"

    @dataclass(frozen=True)
    class Config(Settings):
        nullspace_frequency_rad_s: float = number(5.0, gt=0.0, le=_MAX_FREQUENCY_RAD_S,
                                                  doc="natural frequency w_n of the posture")

    def __init__(self, context: LawContext, config: Config) -> None:
        super().__init__(context, config)
        arm = context.arm
        q_range = arm.q_max - arm.q_min
        inv_range_sq = 1.0 / (q_range * q_range)
        w_n = config.nullspace_frequency_rad_s
        self.K_o = (w_n * w_n) * q_range * q_range
        self._setup(self.K_o * inv_range_sq, 2.0 * w_n)  # K_o dQ/dq = gain (q_post - q)


def refresh_composed(refresh: int, dyn, damping: CriticalDamping, K: np.ndarray, targets,
                     D: np.ndarray) -> None:
    """`cartesian_law_step`'s alternate-step refresh one building block at a time (the composed
    steps): Lambda with M^-1 J^T, and D critical for K and Lambda in place, its translational block
    the reference's explicit damping (e.g. paper 001's D, see the module doc) where `refresh` says."""
    if refresh & REFRESH_INERTIA:
        dyn.update_task_inertia()
    if refresh & REFRESH_DAMPING:
        damping(K, dyn.Lambda, targets.damping_ratio, out=D)
        if refresh & EXPLICIT_DAMPING:
            D[:3, :3] = targets.damping_translational
            D[:3, 3:] = 0.0
            D[3:, :3] = 0.0
