"""The pinocchio and MuJoCo models of the Panda + knife agree to numerical precision."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from sim.robot_model import mujoco_urdf, robot_spec
from skills.control.robot import ARM_JOINTS, TORQUE_LIMITS_NM, arm_urdf, build_pinocchio, get_tool, tool_names

READY_Q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def models():
    tool = get_tool("knife")
    robot = build_pinocchio(tool)
    model = robot_spec(tool).compile()
    return robot, model, mujoco.MjData(model), robot.model.createData()


def _random_states(robot, n=20, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.uniform(robot.q_min, robot.q_max), rng.normal(0.0, 1.0, 7)


def test_urdf_has_no_visuals_and_absolute_meshes():
    for text in (arm_urdf(), mujoco_urdf()):
        assert "<visual" not in text and "package://" not in text and ".dae" not in text
        assert "panda_hand" not in text
    assert "<mujoco" not in arm_urdf()  # the controller's model has no simulator settings


def test_robot_model_carries_the_limits_and_joint_names(models):
    robot = models[0]
    np.testing.assert_array_equal(robot.torque_limits_Nm, TORQUE_LIMITS_NM)
    assert robot.torque_rate_limit_Nm_s == 1000.0
    assert robot.joint_names == ARM_JOINTS


def test_mujoco_model_structure(models):
    robot, model, _, _ = models
    assert model.opt.timestep == pytest.approx(0.001)
    assert [model.joint(i).name for i in range(model.njnt)] == list(ARM_JOINTS)
    assert model.nu == 7
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 1], TORQUE_LIMITS_NM)
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 0], -TORQUE_LIMITS_NM)
    np.testing.assert_allclose(model.jnt_range[:, 0], robot.q_min)
    np.testing.assert_allclose(model.jnt_range[:, 1], robot.q_max)
    tool = get_tool("knife")
    assert model.body("tool").mass[0] == pytest.approx(tool.mass_kg)
    assert "knife" in tool_names()


def test_mass_matrix_gravity_and_coriolis_agree(models):
    robot, model, data, pdata = models
    M = np.zeros((7, 7))
    for q, dq in _random_states(robot):
        data.qpos[:] = q
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M)
        Mp = pin.crba(robot.model, pdata, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M, Mp, atol=1e-12)
        g = pin.computeGeneralizedGravity(robot.model, pdata, q)
        np.testing.assert_allclose(data.qfrc_bias, g, atol=1e-11)
        data.qvel[:] = dq
        mujoco.mj_forward(model, data)
        nle = pin.nonLinearEffects(robot.model, pdata, q, dq)
        np.testing.assert_allclose(data.qfrc_bias, nle, atol=1e-11)


def test_forward_kinematics_and_jacobian_agree(models):
    robot, model, data, pdata = models
    site = model.site("tcp").id
    jacp, jacr = np.zeros((3, 7)), np.zeros((3, 7))
    for q, _ in _random_states(robot, seed=1):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        pin.framesForwardKinematics(robot.model, pdata, q)
        tcp = pdata.oMf[robot.tcp_frame_id]
        np.testing.assert_allclose(data.site_xpos[site], tcp.translation, atol=1e-13)
        np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), tcp.rotation, atol=1e-13)
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        J = pin.computeFrameJacobian(robot.model, pdata, q, robot.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jacp, J[:3], atol=1e-13)
        np.testing.assert_allclose(jacr, J[3:], atol=1e-13)


def test_ready_pose_points_knife_down_along_base_axes(models):
    robot, _, _, pdata = models
    pin.framesForwardKinematics(robot.model, pdata, READY_Q)
    tcp = pdata.oMf[robot.tcp_frame_id]
    np.testing.assert_allclose(tcp.rotation, np.diag([1.0, -1.0, -1.0]), atol=2e-3)
    assert 0.3 < tcp.translation[0] < 0.35 and 0.4 < tcp.translation[2] < 0.5
