"""Inverse kinematics (`skills.control.kinematics.solve_ik`): the compiled iterations on the arm's
serial chain agree with pinocchio's to rounding, reach what is reachable and report what is not."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from skills.control.kinematics import solve_ik
from skills.control.rigid_body import SerialChain
from skills.control.robot import build_pinocchio, get_tool


@pytest.fixture(scope="module")
def arm():
    return build_pinocchio(get_tool("knife"))


def _pose(arm, q):
    data = arm.model.createData()
    pin.framesForwardKinematics(arm.model, data, q)
    oMf = data.oMf[arm.tcp_frame_id]
    return oMf.translation.copy(), oMf.rotation.copy()


def test_compiled_and_pinocchio_iterations_agree(arm):
    chain = SerialChain.from_model(arm.model, arm.tcp_frame_id).packed()
    rng = np.random.default_rng(7)
    mid = 0.5 * (arm.q_min + arm.q_max)
    reached = 0
    for trial in range(40):
        q_goal = mid + rng.uniform(-0.6, 0.6, 7) * (arm.q_max - arm.q_min) / 2.0
        p_d, R_d = _pose(arm, q_goal)
        if trial % 4 == 3:
            p_d = p_d + np.array([1.5, 0.0, 0.0])  # out of reach
        q0 = mid + rng.normal(0.0, 0.3, 7)
        ours = solve_ik(arm, p_d, R_d, q0, chain=chain)
        theirs = solve_ik(arm, p_d, R_d, q0)
        assert ours.success == theirs.success, trial
        if ours.success:  # (out of reach, the clamped iterations wander: rounding decides where they end)
            assert abs(ours.iterations - theirs.iterations) <= 1, trial
            np.testing.assert_allclose(ours.q, theirs.q, atol=1e-6)
            reached += 1
            p, R = _pose(arm, ours.q)
            assert np.linalg.norm(p - p_d) < 1e-4
            assert np.linalg.norm(pin.log3(R_d @ R.T)) < 1e-3
            assert np.all(ours.q >= arm.q_min + 0.02 - 1e-12) and np.all(ours.q <= arm.q_max - 0.02 + 1e-12)
        if trial % 4 == 3:
            assert not ours.success and ours.iterations == theirs.iterations == 300
            assert ours.position_error_m > 0.5 and theirs.position_error_m > 0.5
    assert reached >= 20
