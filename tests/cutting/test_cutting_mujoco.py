"""The cutting model applied to the simulated knife (sim.tasks.cutting.mujoco_adapter) on the board."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from sim.objects import BuildContext
from sim.session import open_session
from sim.tasks.cutting.demonstrator import min_jerk, quat_wxyz
from sim.tasks.cutting.mujoco_adapter import _check_no_knife_collision, add_cutting, make_cutting_hook
from skills.control.reference import ImpedanceReference


def cut_cucumber(stiffness_z_N_m: float):
    """Bring the knife above a cucumber on the board, then lower the reference 2 cm below the board."""
    session = open_session("cutting_board", controller={"mode": "cartesian"})
    board_z = session.scene.info["board.top_center_m"][2]
    hook = make_cutting_hook(session.model, session.data, "cucumber",
                             position_m=[0.5, 0.0, board_z], yaw_rad=np.pi / 2)  # long axis across the edge
    session.robot.step_hooks.append(hook)
    robot = session.robot
    state = robot.state()
    quat = state.tool_orientation_wxyz
    start = state.tool_position_m.copy()
    top = board_z + hook.cutting.material.shape.height_m
    above = np.array([0.5, 0.0, top + 0.005])
    stiff = np.diag([1500.0, 1500.0, 1500.0])
    for k in range(70):  # 0.7 s minimum-jerk approach
        p = start + min_jerk(np.array((k + 1) / 70.0)) * (above - start)
        robot.controller.set_reference(ImpedanceReference(p, quat, stiffness_translational_N_m=stiff))
        robot.advance(0.01)
    K = np.diag([1500.0, 1500.0, stiffness_z_N_m])
    z = above[2]
    sensed, modelled = [], []
    while z > board_z - 0.02:  # descend at 4 cm/s
        z -= 0.0004
        target = np.array([0.5, 0.0, z])
        robot.controller.set_reference(ImpedanceReference(target, quat, stiffness_translational_N_m=K))
        robot.advance(0.01)
        if hook.last is not None and hook.last.push_N > 2.0:
            sensed.append(robot.state().wrench_external[2])
            modelled.append(hook.last.force_N[2])
    robot.advance(0.3)
    tcp = robot.state().tool_position_m.copy()
    result = hook.ground_truth(), tcp, board_z, np.array(sensed), np.array(modelled)
    session.close()
    return result


def test_stiff_impedance_cuts_through_and_lands_on_the_board():
    truth, tcp, board_z, sensed, modelled = cut_cucumber(2000.0)
    assert truth["cut_through"] and truth["cut_fraction"] == pytest.approx(1.0)
    assert truth["cut_through_time_s"] is not None
    assert tcp[2] == pytest.approx(board_z, abs=0.002)  # stopped by the board, not by the cucumber
    assert 3.0 < truth["cutting_force_max_N"] < 30.0
    # the wrist sensor measures the cutting force (noise 0.1 N, plus the arm's dynamics)
    assert len(sensed) > 20
    assert np.median(np.abs(sensed - modelled)) < 1.0


def test_soft_impedance_leaves_the_knife_embedded():
    truth, tcp, board_z, _, _ = cut_cucumber(100.0)
    assert not truth["cut_through"]
    assert 0.1 < truth["cut_fraction"] < 0.95
    assert tcp[2] > board_z + 0.005


def test_add_cutting_registers_hook_and_ground_truth():
    session = open_session("cutting_board")
    ctx = BuildContext(spec=None)
    add_cutting(ctx, "eggplant", position_m=[0.5, 0.0, 0.02], yaw_rad=0.3)
    assert ctx.info["cutting.material"] == "eggplant"
    hook = ctx.step_hook_factories[0](session.model, session.data)
    truth = ctx.ground_truth_factories[0](session.model, session.data)
    assert ctx.info["cutting.hook"] is hook
    hook(session.model, session.data)  # knife far above: nothing applied
    assert not session.data.xfrc_applied.any()
    assert truth(session.model, session.data)["cut_through"] is False
    assert not hook.force_world_N.any()
    session.close()


def test_an_object_that_collides_with_the_knife_is_refused():
    session = open_session("cutting_board")
    with pytest.raises(ValueError, match="collides with the knife geom 'knife_.*contype=2, conaffinity=2"):
        _check_no_knife_collision(session.model, "board")
    session.close()


def test_knife_cuts_through_a_vegetable_of_the_vegetable_scene_across_its_axis():
    """End to end with the scene's own vegetable (mesh, pose and cutting hook from its object type)."""
    session = open_session("cutting_vegetable", object_name="eggplant", seed=1,
                           controller={"mode": "cartesian"})
    truth = session.scene.info["vegetable.truth"]
    robot = session.robot
    yaw = truth.yaw_rad
    edge = np.array([-np.sin(yaw), np.cos(yaw), 0.0])  # blade edge across the long axis
    R_tool = np.column_stack([edge, np.cross([0.0, 0.0, -1.0], edge), [0.0, 0.0, -1.0]])
    quat = quat_wxyz(R_tool)
    above = truth.position_m + [0.0, 0.0, truth.shape.section(0.0).z_top_m + 0.005]
    start, q0 = robot.state().tool_position_m.copy(), robot.state().tool_orientation_wxyz
    sign = 1.0 if q0 @ quat >= 0.0 else -1.0
    for k in range(100):
        a = float(min_jerk(np.array((k + 1) / 100.0)))
        q = (1.0 - a) * q0 + a * sign * quat
        robot.controller.set_reference(ImpedanceReference(start + a * (above - start), q / np.linalg.norm(q),
                                                          stiffness_translational_N_m=1500.0 * np.eye(3)))
        robot.advance(0.01)
    K = R_tool @ np.diag([1500.0, 1500.0, 2000.0]) @ R_tool.T
    z = above[2]
    while z > truth.position_m[2] - 0.02:
        z -= 0.0004
        target = np.array([above[0], above[1], z])
        robot.controller.set_reference(ImpedanceReference(target, quat, stiffness_translational_N_m=K))
        robot.advance(0.01)
    robot.advance(0.3)
    gt = session.ground_truth()
    assert gt["cut_through"] and gt["material"] == "eggplant"
    assert gt["cutting_force_max_N"] > 10.0  # the skin
    assert robot.state().tool_position_m[2] == pytest.approx(truth.position_m[2], abs=0.002)
    session.close()


def test_wrench_moved_to_the_centre_of_mass_acts_like_the_wrench_at_the_edge():
    """xfrc_applied acts at the tool's centre of mass: the hook's torque shift must be exact."""
    import mujoco

    session = open_session("cutting_board")
    m, d = session.model, session.data
    tcp = d.site_xpos[m.site("tcp").id].copy()
    # a carrot 4 cm along the edge from its middle (the edge runs along base x), the resting edge
    # 1 cm deep in it, yawed so that the edge crosses it obliquely
    hook = make_cutting_hook(m, d, "carrot", position_m=tcp + [0.04, 0.0, -0.022], yaw_rad=np.pi / 2 + 0.4)
    hook.cutting.cuts.clear()
    d.qvel[:7] = [0.0, 0.05, 0.0, -0.05, 0.0, 0.1, 0.3]  # moving and turning: push, slice, friction
    hook(m, d)
    step = hook.last
    assert step.in_contact and step.push_N > 0.0 and abs(step.torque_Nm).max() > 0.05
    R = hook.object_rotation
    force, torque_tcp = R @ step.force_N, R @ step.torque_Nm
    body = m.body("tool").id
    at_edge, at_com = np.zeros(m.nv), np.zeros(m.nv)
    mujoco.mj_applyFT(m, d, force, torque_tcp, d.site_xpos[m.site("tcp").id], body, at_edge)
    xfrc = d.xfrc_applied[body]
    mujoco.mj_applyFT(m, d, xfrc[:3].copy(), xfrc[3:].copy(), d.xipos[body], body, at_com)
    np.testing.assert_allclose(at_com, at_edge, atol=1e-9)
    session.close()
