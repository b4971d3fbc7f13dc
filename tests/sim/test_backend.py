"""The MuJoCo robot backend: clock, state, wrench sensing, ground truth and open_session errors."""

import dataclasses

import numpy as np
import pytest

from sim.session import open_session, scene_names
from skills.control.backend import RobotBackend, RobotState
from skills.control.reference import ImpedanceReference


def test_session_backend_clock_and_timeseries():
    session = open_session("table")
    robot = session.robot
    assert isinstance(robot, RobotBackend) and robot.dt_s == pytest.approx(0.001)
    assert robot.now_s() == 0.0
    robot.advance(0.25)
    assert robot.now_s() == pytest.approx(0.25)
    ts = robot.timeseries()
    assert set(ts) >= {"t", "q", "dq", "tau", "x", "x_d", "K", "F_contact"}
    assert len(ts["t"]) == 250 and ts["q"].shape == (250, 7) and ts["K"].shape == (250, 3, 3)
    np.testing.assert_allclose(np.diff(ts["t"]), 0.001, atol=1e-12)
    assert session.camera is None  # the table preset has no camera
    session.close()


def test_state_offers_only_robot_signals():
    session = open_session("cutting_board")
    state = session.robot.state()
    assert isinstance(state, RobotState)
    names = {f.name for f in dataclasses.fields(state)}
    assert names == {"t_s", "q", "dq", "tau_commanded_Nm", "tool_position_m", "tool_orientation_wxyz",
                     "tool_twist", "wrench_external"}
    np.testing.assert_allclose(state.tool_position_m, session.data.site_xpos[session.model.site("tcp").id],
                               atol=1e-12)
    assert session.camera is not None and session.camera.intrinsics.width_px == 640
    session.close()


def test_wrist_sensor_estimates_an_applied_force_at_the_tcp():
    session = open_session("table", seed=3)
    robot, model = session.robot, session.model
    body = model.body("tool").id
    force = np.array([4.0, -6.0, 10.0])

    def push(m, d):
        tcp = d.site_xpos[m.site("tcp").id]
        d.xfrc_applied[body, :3] = force
        d.xfrc_applied[body, 3:] = np.cross(tcp - d.xipos[body], force)

    robot.advance(0.2)
    quiet = np.mean([robot.wrench_estimate() for _ in range(50)], axis=0)
    np.testing.assert_allclose(quiet, 0.0, atol=0.1)  # the tool's weight is compensated
    robot.step_hooks.append(push)
    robot.advance(1.5)
    est = np.mean([robot.wrench_estimate() for _ in range(50)], axis=0)
    np.testing.assert_allclose(est[:3], force, atol=0.15)
    np.testing.assert_allclose(est[3:], 0.0, atol=0.02)  # a pure force at the TCP: no torque there
    single = robot.state().wrench_external
    assert 0.0 < np.linalg.norm(single[:3] - force) < 1.0  # noisy, but close
    session.close()


def test_contact_ground_truth_when_pressing_the_knife_on_the_board():
    session = open_session("cutting_board")
    robot, ctrl = session.robot, session.robot.controller
    st = robot.state()
    board_top = session.scene.info["board.top_center_m"]
    # aim 1 cm into the board at 500 N/m: about 5 N of contact force once touching
    target = np.array([board_top[0], board_top[1], board_top[2] - 0.01])
    ctrl.set_reference(ImpedanceReference(position_m=target, orientation_wxyz=st.tool_orientation_wxyz,
                                          stiffness_translational_N_m=np.eye(3) * 500.0))
    robot.advance(4.0)
    ts = robot.timeseries()
    f_true = ts["F_contact"][-1]
    assert f_true[2] == pytest.approx(5.0, abs=0.6)  # the board pushes the knife up
    est = np.mean([robot.wrench_estimate() for _ in range(50)], axis=0)
    assert est[2] == pytest.approx(f_true[2], abs=0.3)
    truth = session.ground_truth()
    assert truth["contact_force_max_N"] >= f_true[2] and truth["contact_time_s"] > 0.5
    session.close()


def test_viewer_without_a_display_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="needs a display"):
        open_session("table", viewer=True)


def test_unknown_scene_and_bad_controller_are_clear_errors():
    assert "cutting_board" in scene_names()
    with pytest.raises(ValueError, match="known scenes: .*cutting_board"):
        open_session("kitchen")
    with pytest.raises(ValueError, match="unknown controller mode"):
        open_session("table", controller={"mode": "wobbly"})


@pytest.mark.slow
def test_the_wrench_read_alone_is_the_sample_of_the_instant_state_gives():
    by_state, by_wrench = open_session("cutting_board", seed=5), open_session("cutting_board", seed=5)
    for instant in range(40):
        expected = by_state.robot.state().wrench_external
        wrench = by_wrench.robot.external_wrench()
        assert not wrench.flags.writeable and by_wrench.robot.external_wrench() is wrench
        np.testing.assert_array_equal(wrench, expected)  # the same noise sequence, bit for bit
        if instant % 3 == 0:  # the state read after the wrench holds the same sample
            state = by_wrench.robot.state()
            np.testing.assert_array_equal(state.wrench_external, wrench)
            np.testing.assert_array_equal(state.q, by_state.robot.state().q)
        for session in (by_state, by_wrench):
            session.robot.advance(0.002)
    assert not np.array_equal(by_wrench.robot.external_wrench(), wrench)  # a new instant, a new sample
    by_state.close()
    by_wrench.close()
