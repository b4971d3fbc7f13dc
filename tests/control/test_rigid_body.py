"""The compiled serial-chain terms equal pinocchio's crba, rnea, frame pose, Jacobian and drift."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from skills.control.rigid_body import SerialChain

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _pinocchio_terms(model, frame, q, dq):
    data = model.createData()
    zero = np.zeros(model.nv)
    M = pin.crba(model, data, q)
    nle = pin.rnea(model, data, q, dq, zero)
    pin.computeJointJacobians(model, data, q)
    pin.forwardKinematics(model, data, q, dq, zero)
    H = pin.updateFramePlacement(model, data, frame).homogeneous
    J = pin.getFrameJacobian(model, data, frame, _LWA)
    drift = pin.getFrameClassicalAcceleration(model, data, frame, _LWA).vector
    return M, nle, H, J, drift


def _chain_terms(chain, q, dq):
    n = q.shape[0]
    out = np.empty((n, n)), np.empty(n), np.empty((4, 4)), np.empty((6, n)), np.empty(6)
    chain.terms(q, dq, *out)
    return out


@pytest.mark.parametrize("tool", ["knife", "roller", "scalpel", "gripper"])
def test_panda_terms_equal_pinocchio(tool):
    from skills.control.robot import build_pinocchio, get_tool

    arm = build_pinocchio(get_tool(tool))
    chain = SerialChain.from_model(arm.model, arm.tcp_frame_id)
    assert chain is not None
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(arm.q_min, arm.q_max)
        dq = rng.normal(0.0, 1.5, arm.model.nv)
        theirs_all = _pinocchio_terms(arm.model, arm.tcp_frame_id, q, dq)
        for ours, theirs in zip(_chain_terms(chain, q, dq), theirs_all, strict=True):
            np.testing.assert_allclose(ours, theirs, rtol=0.0, atol=1e-11)


def _random_chain(axes, rng, armature: bool):
    """A serial chain with random placements, inertias and the given revolute joint types."""
    model = pin.Model()
    parent = 0
    for i, axis in enumerate(axes):
        placement = pin.SE3(pin.exp3(rng.normal(0.0, 1.0, 3)), rng.normal(0.0, 0.3, 3))
        if axis == "unaligned":
            joint = pin.JointModelRevoluteUnaligned(*(v for v in _unit(rng)))
        else:
            joint = getattr(pin, f"JointModelR{axis}")()
        parent = model.addJoint(parent, joint, placement, f"j{i}")
        inertia = pin.Inertia.Random()
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    if armature:
        model.armature = rng.uniform(0.0, 0.5, model.nv)
    tcp = pin.SE3(pin.exp3(rng.normal(0.0, 1.0, 3)), rng.normal(0.0, 0.2, 3))
    frame = model.addFrame(pin.Frame("tcp", parent, 0, tcp, pin.FrameType.OP_FRAME))
    return model, frame


def _unit(rng):
    v = rng.normal(0.0, 1.0, 3)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("armature", [False, True])
def test_random_chains_equal_pinocchio(armature):
    rng = np.random.default_rng(3)
    for axes in (["X", "Y", "Z"], ["Z", "unaligned", "X", "unaligned", "Y"], ["unaligned"]):
        model, frame = _random_chain(axes, rng, armature)
        chain = SerialChain.from_model(model, frame)
        assert chain is not None
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, model.nq)
            dq = rng.normal(0.0, 2.0, model.nv)
            ours = _chain_terms(chain, q, dq)
            for a, b in zip(ours, _pinocchio_terms(model, frame, q, dq), strict=True):
                np.testing.assert_allclose(a, np.reshape(b, a.shape), rtol=1e-10, atol=1e-10)


def test_models_that_are_not_revolute_chains_keep_pinocchio():
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "a")
    j = model.addJoint(j, pin.JointModelPX(), pin.SE3.Identity(), "slide")  # prismatic
    frame = model.addFrame(pin.Frame("tcp", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    assert SerialChain.from_model(model, frame) is None

    branched = pin.Model()
    a = branched.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "a")
    branched.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "b")  # a second branch
    frame = branched.addFrame(pin.Frame("tcp", a, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    assert SerialChain.from_model(branched, frame) is None

    mid = pin.Model()
    a = mid.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "a")
    mid.addJoint(a, pin.JointModelRZ(), pin.SE3.Identity(), "b")
    frame = mid.addFrame(pin.Frame("tcp", a, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    assert SerialChain.from_model(mid, frame) is None  # the TCP is not on the last joint


def test_kinematics_equal_the_full_terms():
    from skills.control.robot import build_pinocchio, get_tool

    arm = build_pinocchio(get_tool("knife"))
    chain = SerialChain.from_model(arm.model, arm.tcp_frame_id)
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(arm.q_min, arm.q_max)
        _, _, H, J, _ = _chain_terms(chain, q, rng.normal(0.0, 1.0, 7))
        H_k, J_k = np.empty((4, 4)), np.empty((6, 7))
        chain.kinematics(q, H_k, J_k)
        np.testing.assert_array_equal(H_k, H)
        np.testing.assert_array_equal(J_k, J)
