"""Whole control steps of the joint variable stiffness, Cartesian impedance and joint position laws
in one compiled call each.

A law's step is the chain's rigid-body terms (`skills.control.rigid_body`), the slowly varying
matrices it refreshes on alternate steps, and its torque (`skills.control.kernels`). Called one by
one from Python, those kernels cost more in dispatch (about 0.1 us per argument, a microsecond per
call) and glue (attribute reads, new arrays, the alternate-step bookkeeping) than in arithmetic; here
each law's step is one call on buffers the law allocates once. The arithmetic is the same kernels
called in the same order, so the torques equal the step-by-step composition bit for bit
(tests/control/test_law_steps.py), which the laws keep for arms that are not such a chain.

`refresh` says which of the alternate-step matrices to recompute this step (bits below); the law
decides (it knows its phase and whether the stiffness changed).
"""

from __future__ import annotations

import math

import numpy as np

from skills.control.damping import damping_into
from skills.control.dynamics import terms_views
from skills.control.kernels import (
    cartesian_step,
    jit,
    joint_reference_step,
    joint_torque,
    position_torque,
    stiffness_assemble,
    stiffness_eigen,
    task_inertia,
)
from skills.control.rigid_body import chain_kinematics_packed, chain_terms_packed
from skills.control.stiffness_mapping import operating_max

REFRESH_STIFFNESS = 1
"""joint_vs: recompute K_j (Eq. 22)."""
REFRESH_INERTIA = 1
"""cartesian: recompute M^-1 J^T and Lambda."""
REFRESH_DAMPING = 2
"""Recompute the critical damping (joint_vs: for K_j and M; cartesian: for K and Lambda)."""
EXPLICIT_DAMPING = 4
"""cartesian: the translational block of D is the reference's explicit damping `D_t`."""

# `JointReference.params` slots (then q_min (n), q_max (n)); `joint_reference_params` fills them
IK_GAIN, IK_DAMPING, NULL_FREQUENCY, DT, DDQ_ALPHA = range(5)
JOINT_REFERENCE_PARAMS = 5
# joint_vs `params` slots; `joint_vs_params` fills them
K_MIN, K_MAX, FLOOR_SQ, HANDOVER_GAIN = range(4)
# `NormalisationHandover` state slots
HANDOVER_VALUE, HANDOVER_SET = 0, 1
# cartesian `params` slots (then the posture gain (n)); `cartesian_params` fills them
GUARD, CART_FLOOR_SQ, NULL_DAMPING = range(3)
CARTESIAN_PARAMS = 3


def joint_reference_params(ik_gain: float, ik_damping: float, null_frequency: float, dt: float,
                           ddq_alpha: float, q_min: np.ndarray, q_max: np.ndarray) -> np.ndarray:
    """Eq. 24's constants (`JointReference`) as `advance_joints`'s `params` array."""
    scalars = np.empty(JOINT_REFERENCE_PARAMS)
    scalars[IK_GAIN], scalars[IK_DAMPING], scalars[NULL_FREQUENCY] = ik_gain, ik_damping, null_frequency
    scalars[DT], scalars[DDQ_ALPHA] = dt, ddq_alpha
    return np.concatenate([scalars, np.asarray(q_min, dtype=float), np.asarray(q_max, dtype=float)])


def joint_vs_params(k_min: float, k_max: float, floor_sq: float, handover_gain: float) -> np.ndarray:
    """The joint_vs law's own constants as `joint_vs_step`'s `params` array."""
    params = np.empty(4)
    params[K_MIN], params[K_MAX] = k_min, k_max
    params[FLOOR_SQ], params[HANDOVER_GAIN] = floor_sq, handover_gain
    return params


def cartesian_params(guard: float, floor_sq: float, null_damping: float,
                     posture_gain: np.ndarray) -> np.ndarray:
    """The Cartesian law's constants as `cartesian_law_step`'s `params` array."""
    scalars = np.empty(CARTESIAN_PARAMS)
    scalars[GUARD], scalars[CART_FLOOR_SQ], scalars[NULL_DAMPING] = guard, floor_sq, null_damping
    return np.concatenate([scalars, np.asarray(posture_gain, dtype=float)])


class TaskSpaceRefresh:
    """Which of Lambda (with M^-1 J^T) and the damping designed on it a task-space law (cartesian,
    hybrid) recomputes this step: they change slowly with q, so each is refreshed on alternate steps
    (500 Hz), which halves the cost of the two per step; both after a reset, and the damping whenever
    the stiffness it is designed for changes (a new array: the smoother gives a changed K anew)."""

    def __init__(self) -> None:
        self.fresh = True
        """Nothing computed since the last reset: the next step computes both."""
        self.phase = 0
        self._K: np.ndarray | None = None

    def reset(self) -> None:
        self.fresh = True
        self.phase = 0

    def __call__(self, K: np.ndarray, explicit_damping: bool) -> int:
        """The REFRESH_* and EXPLICIT_DAMPING bits of this step for stiffness K; `explicit_damping`:
        the reference gives the translational damping."""
        self.phase ^= 1
        first, self.fresh = self.fresh, False
        refresh = REFRESH_INERTIA if first or self.phase == 1 else 0
        if first or self.phase == 0 or K is not self._K:
            refresh |= REFRESH_DAMPING
            if explicit_damping:
                refresh |= EXPLICIT_DAMPING
            self._K = K
        return refresh


@jit
def handover_step(state, gain, factor):
    """One step of Eq. 22's normalisation low-pass (`NormalisationHandover`): the first value after a
    reset passes unchanged, then value += gain (factor - value). Returns the value."""
    if state[HANDOVER_SET] == 0.0:
        state[HANDOVER_VALUE] = factor
        state[HANDOVER_SET] = 1.0
    else:
        state[HANDOVER_VALUE] += gain * (factor - state[HANDOVER_VALUE])
    return state[HANDOVER_VALUE]


@jit
def joint_stiffness(J, K_g, peak_ratio, handover, params, w, V, K_j):
    """K_j of Eq. 22 into `K_j` (`JointStiffnessMap` with the law's hand-over filter); `peak_ratio`
    NaN: none given (the filter is reset, K_max is the robot's)."""
    stiffness_eigen(J, K_g, w, V)
    level = w[w.shape[0] - 1]
    k_min, k_max = params[K_MIN], params[K_MAX]
    if math.isnan(peak_ratio):
        handover[HANDOVER_SET] = 0.0
        top = k_max
    else:
        filtered = 1.0 / handover_step(handover, params[HANDOVER_GAIN], 1.0 / peak_ratio)
        top = operating_max(level, filtered, k_min, k_max)
    stiffness_assemble(w, V, k_min, top, K_j)


@jit
def advance_joints(chain, joints, params, desired, posture):
    """One period of Eq. 24 (`JointReference.advance`) on `joints` (rows q_d, dq_d, ddq_ff and the
    posture velocity): the TCP pose and Jacobian at q_d, then `kernels.joint_reference_step`."""
    n = joints.shape[1]
    q_d = joints[0]
    H_d, J_d = np.empty((4, 4)), np.empty((6, n))
    chain_kinematics_packed(chain, q_d, H_d, J_d)
    q_min = params[JOINT_REFERENCE_PARAMS:JOINT_REFERENCE_PARAMS + n]
    q_max = params[JOINT_REFERENCE_PARAMS + n:JOINT_REFERENCE_PARAMS + 2 * n]
    joint_reference_step(H_d, J_d, desired, params[IK_GAIN], params[IK_DAMPING], posture,
                         params[NULL_FREQUENCY], params[DT], params[DDQ_ALPHA], q_min, q_max,
                         joints[3], q_d, joints[1], joints[2])


@jit
def joint_vs_step(chain, terms, q, dq, K_g, peak_ratio, zeta, desired, posture, F, F_active, refresh, joints,
                  joint_params, matrices, w, handover, params, tau):
    """One step of `skills.control.laws.joint_vs` into `tau`: the rigid-body terms at (q, dq) into
    `terms` (`ArmDynamics.terms`); K_j (`matrices[0]`) and D_j (`matrices[1]`, `matrices[2]` the
    eigenvector scratch) where `refresh` says; Eq. 24 (`advance_joints`); Eq. 23."""
    M, nle, H, J, drift, _, _ = terms_views(terms, q.shape[0])
    chain_terms_packed(chain, q, dq, M, nle, H, J, drift)
    K_j, D_j = matrices[0], matrices[1]
    if refresh & REFRESH_STIFFNESS:
        joint_stiffness(J, K_g, peak_ratio, handover, params, w, matrices[2], K_j)
    if refresh & REFRESH_DAMPING:
        damping_into(K_j, M, zeta, params[FLOOR_SQ], D_j)
    advance_joints(chain, joints, joint_params, desired, posture)
    joint_torque(K_j, D_j, M, nle, J, joints[0], joints[1], joints[2], q, dq, F, F_active, tau)


@jit
def position_law_step(chain, terms, q, dq, desired, posture, joints, joint_params, frequency, tau):
    """One step of `skills.control.laws.position` into `tau`: the rigid-body terms at (q, dq) into
    `terms`; Eq. 24 (`advance_joints`); `kernels.position_torque` at `frequency` (rad/s)."""
    M, nle, H, J, drift, _, _ = terms_views(terms, q.shape[0])
    chain_terms_packed(chain, q, dq, M, nle, H, J, drift)
    advance_joints(chain, joints, joint_params, desired, posture)
    position_torque(M, nle, joints[0], joints[1], joints[2], q, dq, frequency, tau)


@jit
def cartesian_law_step(chain, terms, q, dq, refresh, K, K_w, zeta, D_t, D, desired, a_ff, F, F_active,
                       posture, params, tau):
    """One step of `skills.control.laws.cartesian` (and of `hybrid`) into `tau`: the rigid-body terms
    at (q, dq) into `terms` (`ArmDynamics.terms`); M^-1 J^T and Lambda, and D (critical for K and
    Lambda, its translational block `D_t` where `refresh` has EXPLICIT_DAMPING), where `refresh`
    says; `kernels.cartesian_step` with the stiffness `K_w` (K itself, or hybrid's weighted K)
    (`params`: the scalars, then the posture gain per joint)."""
    n = q.shape[0]
    M, nle, H, J, drift, MinvJt, Lambda = terms_views(terms, n)
    chain_terms_packed(chain, q, dq, M, nle, H, J, drift)
    if refresh & REFRESH_INERTIA:
        task_inertia(M, J, params[GUARD], MinvJt, Lambda)
    if refresh & REFRESH_DAMPING:
        damping_into(K, Lambda, zeta, params[CART_FLOOR_SQ], D)
        if refresh & EXPLICIT_DAMPING:
            for i in range(3):
                for j in range(3):
                    D[i, j] = D_t[i, j]
                    D[i, 3 + j] = 0.0
                    D[3 + i, j] = 0.0
    cartesian_step(M, nle, J, drift, H, q, dq, desired, a_ff, K_w, F, F_active, D, MinvJt, Lambda, posture,
                   params[CARTESIAN_PARAMS:CARTESIAN_PARAMS + n], params[NULL_DAMPING], tau)
