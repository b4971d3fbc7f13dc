"""The compiled whole-step kernels (`skills.control.law_steps`) give the joint_vs, cartesian, position
and hybrid (mode amp) laws' torques, and every quantity the laws keep, bit for bit equal to the
step-by-step composition of the same kernels (`compute_composed`), step after step through reference
changes: stiffness levels, peak ratio given and not (the normalisation hand-over), explicit damping,
posture, feed-forward wrench, selection weights, frame and desired force, and a reset."""

from __future__ import annotations

import numpy as np
import pytest

from skills.control.config import ControllerConfig
from skills.control.controller import ImpedanceController
from skills.control.reference import ImpedanceReference
from skills.control.rigid_body import SerialChain, chain_kinematics_packed, chain_terms_packed
from skills.control.robot import build_pinocchio, get_tool
from skills.control.rotations import wxyz_from_rotation

Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def _pair(mode: str) -> tuple[ImpedanceController, ImpedanceController]:
    """Two controllers of `mode` on the knife arm: the first steps its law's compiled `compute`, the
    second its `compute_composed`."""
    config = ControllerConfig.from_mapping({"mode": mode})
    compiled, composed = (ImpedanceController(build_pinocchio(get_tool("knife")), config) for _ in range(2))
    assert compiled.dyn.chain_packed is not None  # the knife arm is a serial chain: the compiled step runs
    composed._law_compute = composed.law.compute_composed
    return compiled, composed


def _reference(rng, x0, quat, step: int) -> ImpedanceReference:
    phase = step // 300
    return ImpedanceReference(
        position_m=x0 + rng.normal(0.0, 0.01, 3), orientation_wxyz=quat,
        linear_velocity_m_s=rng.normal(0.0, 0.02, 3),
        stiffness_translational_N_m=np.diag(rng.uniform(100.0, 3000.0, 3)),
        stiffness_peak_N_m=3500.0 if phase in (1, 3) else None,
        damping_translational_N_s_m=np.diag([100.0, 100.0, 150.0]) if phase == 2 else None,
        nullspace_posture_q=Q0 + rng.normal(0.0, 0.1, 7) if phase >= 2 else None,
        feedforward_wrench=np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]) if phase == 3 else np.zeros(6),
        damping_ratio=0.8 if phase == 1 else 1.0,
        selection_lambda=np.array([1.0, 1.0, 0.0]) if phase in (1, 2) else None,
        selection_frame_R=_rotation_about_z(0.3) if phase == 2 else None,
        desired_force_N=np.array([0.0, 0.0, 5.0 + step % 7]) if phase >= 1 else None)


def _rotation_about_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _kept(ctrl: ImpedanceController) -> list[np.ndarray]:
    law, dyn = ctrl.law, ctrl.dyn
    arrays = [dyn.M, dyn.nle, dyn.homogeneous, dyn.J, dyn.drift, dyn.MinvJt, dyn.Lambda,
              law.applied_stiffness_N_m()]
    if ctrl.mode == "joint_vs":
        arrays += [law._K_j, law._D_j, law.joints.state, law.handover.state]
    elif ctrl.mode == "position":
        arrays += [law.joints.state]
    elif ctrl.mode == "amp":
        arrays += [law._D, law._K_w, law._F, law._lambda, law._force]
    else:
        arrays += [law._D]
    return arrays


@pytest.mark.parametrize("mode", ["joint_vs", "cartesian", "position", "amp"])
def test_the_compiled_step_equals_the_composed_step_after_step(mode):
    compiled, composed = _pair(mode)
    rng_ref, rng_q = np.random.default_rng(3), np.random.default_rng(4)
    q, dq = Q0.copy(), np.zeros(7)
    for ctrl in (compiled, composed):
        ctrl.reset(0.0, q, dq)
    x0, quat = compiled.dyn.position.copy(), wxyz_from_rotation(compiled.dyn.rotation)
    for step in range(1, 1301):
        if step == 1000:  # the law restarts mid-run
            for ctrl in (compiled, composed):
                ctrl.reset(0.001 * step, q, dq)
        if step % 10 == 1:
            reference = _reference(rng_ref, x0, quat, step)
            for ctrl in (compiled, composed):
                ctrl.set_reference(reference)
        dq = 0.95 * dq + rng_q.normal(0.0, 0.02, 7)  # the joints move on their own (no physics here)
        q = q + 0.001 * dq
        a, b = compiled.compute(0.001 * step, q, dq), composed.compute(0.001 * step, q, dq)
        assert a.tobytes() == b.tobytes(), step
        for i, (ours, theirs) in enumerate(zip(_kept(compiled), _kept(composed), strict=True)):
            assert ours.tobytes() == theirs.tobytes(), (step, i)
    assert np.isfinite(a).all() and np.abs(a).max() > 0.0


def test_the_packed_chain_gives_the_chain_terms_bit_for_bit():
    arm = build_pinocchio(get_tool("knife"))
    chain = SerialChain.from_model(arm.model, arm.tcp_frame_id)
    packed = chain.packed()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, dq = Q0 + rng.normal(0.0, 0.5, 7), rng.normal(0.0, 1.0, 7)
        ours = np.empty((7, 7)), np.empty(7), np.empty((4, 4)), np.empty((6, 7)), np.empty(6)
        theirs = tuple(np.empty_like(x) for x in ours)
        chain_terms_packed(packed, q, dq, *ours)
        chain.terms(q, dq, *theirs)
        for a, b in zip(ours, theirs, strict=True):
            assert a.tobytes() == b.tobytes()
        H, J = np.empty((4, 4)), np.empty((6, 7))
        chain_kinematics_packed(packed, q, H, J)
        assert H.tobytes() == theirs[2].tobytes() and J.tobytes() == theirs[3].tobytes()


@pytest.mark.parametrize("mode", ["joint_vs", "cartesian", "position", "amp"])
def test_without_a_chain_the_law_steps_on_pinocchio_s_terms(mode):
    """An arm that is not a serial chain keeps pinocchio's terms and the composed step: the torques
    then equal the compiled step's to rounding (pinocchio sums in another order)."""
    compiled, fallback = _pair(mode)
    fallback._law_compute = fallback.law.compute
    dyn = fallback.dyn
    dyn.chain = dyn.chain_packed = dyn._chain_terms = None  # as `SerialChain.from_model` gives for such arms
    if hasattr(fallback.law, "_chain"):
        fallback.law._chain = None
    rng = np.random.default_rng(6)
    q, dq = Q0.copy(), np.zeros(7)
    for ctrl in (compiled, fallback):
        ctrl.reset(0.0, q, dq)
    x0, quat = compiled.dyn.position.copy(), wxyz_from_rotation(compiled.dyn.rotation)
    for step in range(1, 201):
        if step % 10 == 1:
            reference = _reference(rng, x0, quat, 300)
            for ctrl in (compiled, fallback):
                ctrl.set_reference(reference)
        dq = 0.95 * dq + rng.normal(0.0, 0.02, 7)
        q = q + 0.001 * dq
        a, b = compiled.compute(0.001 * step, q, dq), fallback.compute(0.001 * step, q, dq)
        np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-7)
