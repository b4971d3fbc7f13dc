"""The hybrid law (paper 003 Eq. 7): analytic cases on the controller alone (fast) and under a
static external force in the simulator (slow)."""

import numpy as np
import pytest

from skills.control.config import ControllerConfig
from skills.control.controller import ImpedanceController
from skills.control.reference import ImpedanceReference
from skills.control.registry import controller_mode
from skills.control.robot import build_pinocchio, get_tool
from skills.control.rotations import exp_rotation, wxyz_from_rotation

Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def _controller() -> ImpedanceController:
    config = ControllerConfig.from_mapping({"mode": "amp"})
    return ImpedanceController(build_pinocchio(get_tool("knife")), config)


def _task_wrench(ref_fields: dict, offset_m=(0.01, -0.02, 0.015)) -> tuple[np.ndarray, np.ndarray]:
    """The task force (3) the law commands at rest at Q0 for a reference offset from the pose, and
    the position error x_r - x (3): tau = J^T F + g at rest with the posture at Q0."""
    ctrl = _controller()
    dq = np.zeros(7)
    ctrl.reset(0.0, Q0, dq)
    x = ctrl.dyn.position.copy()
    quat = wxyz_from_rotation(ctrl.dyn.rotation)
    ref = ImpedanceReference(position_m=x + np.asarray(offset_m), orientation_wxyz=quat,
                             nullspace_posture_q=Q0, **ref_fields)
    t = 0.0
    ctrl.set_reference(ref)
    for _ in range(3000):  # the smoother, the lambda/force low-pass and the rate limiter settle
        t += 0.001
        tau = ctrl.compute(t, Q0, dq)
    J = ctrl.dyn.J
    F = np.linalg.lstsq(J.T, tau - ctrl.dyn.nle, rcond=None)[0]
    return F[:3], np.asarray(offset_m)


def test_lambda_one_is_impedance_and_gives_K_times_error():
    K = np.diag([800.0, 1500.0, 400.0])
    F, e = _task_wrench({"stiffness_translational_N_m": K, "selection_lambda": np.ones(3)})
    np.testing.assert_allclose(F, K @ e, rtol=1e-3, atol=1e-3)


def test_no_lambda_no_force_is_plain_impedance():
    K = np.diag([700.0, 900.0, 1100.0])
    F, e = _task_wrench({"stiffness_translational_N_m": K})
    np.testing.assert_allclose(F, K @ e, rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("offset", [(0.01, -0.02, 0.015), (0.0, 0.0, -0.04), (-0.02, 0.01, 0.05)])
def test_lambda_zero_axis_applies_exactly_the_force_whatever_the_error(offset):
    R = exp_rotation(np.array([0.3, -0.2, 0.5]))  # a selection frame not aligned with the base
    K = R @ np.diag([2000.0, 1200.0, 600.0]) @ R.T
    desired = R @ np.array([0.0, 0.0, 8.0])  # the environment should push 8 N along the frame's z
    F, e = _task_wrench({"stiffness_translational_N_m": K, "selection_lambda": np.array([1.0, 1.0, 0.0]),
                         "selection_frame_R": R, "desired_force_N": desired}, offset)
    F_frame, e_frame = R.T @ F, R.T @ e
    assert F_frame[2] == pytest.approx(-8.0, abs=2e-3)  # exactly -F_desired: the push, no stiffness
    np.testing.assert_allclose(F_frame[:2], [2000.0 * e_frame[0], 1200.0 * e_frame[1]], rtol=1e-3, atol=2e-3)


def test_intermediate_lambda_scales_the_stiffness_of_its_axis():
    K = np.diag([1000.0, 1000.0, 1000.0])
    F, e = _task_wrench({"stiffness_translational_N_m": K, "selection_lambda": np.array([0.25, 1.0, 0.5])})
    np.testing.assert_allclose(F, [250.0 * e[0], 1000.0 * e[1], 500.0 * e[2]], rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("bad", [np.array([1.2, 0.0, 0.0]), np.array([0.5, np.nan, 0.0]), np.ones(2)])
def test_a_lambda_outside_zero_one_is_refused(bad):
    ctrl = _controller()
    ctrl.reset(0.0, Q0, np.zeros(7))
    with pytest.raises(ValueError, match="selection_lambda"):
        ctrl.set_reference(ImpedanceReference(position_m=ctrl.dyn.position.copy(),
                                              orientation_wxyz=np.array([1.0, 0, 0, 0]),
                                              selection_lambda=bad))


def test_a_selection_frame_that_is_not_a_rotation_is_refused():
    ctrl = _controller()
    ctrl.reset(0.0, Q0, np.zeros(7))
    with pytest.raises(ValueError, match="selection_frame_R"):
        ctrl.set_reference(ImpedanceReference(position_m=ctrl.dyn.position.copy(),
                                              orientation_wxyz=np.array([1.0, 0, 0, 0]),
                                              selection_frame_R=np.diag([1.0, 1.0, -1.0])))


def test_the_grating_modes_say_whether_they_replay():
    assert not controller_mode("amp").replays_demonstration
    assert controller_mode("pos").replays_demonstration and controller_mode("imp").replays_demonstration
    assert controller_mode("amp").law == "hybrid"


@pytest.mark.slow
def test_static_external_force_deflects_by_K_inverse_F_with_lambda_one():
    from sim.session import open_session

    session = open_session("table", controller={"mode": "amp"})
    robot, ctrl = session.robot, session.robot.controller
    st = robot.state()
    K = np.diag([600.0, 900.0, 1200.0])
    ref = ImpedanceReference(position_m=st.tool_position_m.copy(),
                             orientation_wxyz=st.tool_orientation_wxyz.copy(),
                             stiffness_translational_N_m=K, stiffness_rotational_Nm_rad=np.diag([80.0] * 3),
                             selection_lambda=np.ones(3), selection_frame_R=np.eye(3))
    ctrl.set_reference(ref)
    robot.advance(0.5)
    x0 = robot.state().tool_position_m.copy()
    F_ext = np.array([6.0, -4.5, 9.0])
    d = session.data
    body, site = session.model.body("tool").id, session.model.site("tcp").id
    for _ in range(3000):  # the force at the TCP: force and its moment about the body's centre of mass
        d.xfrc_applied[body, :3] = F_ext
        d.xfrc_applied[body, 3:] = np.cross(d.site_xpos[site] - d.xipos[body], F_ext)
        robot.step()
    deflection = robot.state().tool_position_m - x0
    np.testing.assert_allclose(deflection, np.linalg.solve(K, F_ext), rtol=0.03, atol=2e-4)
    session.close()
