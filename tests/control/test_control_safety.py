"""Always-on safety: torque and torque-rate limits in every mode and law (the tests' toy law too),
smoothing of reference steps, hold, settings errors."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sim.session import open_session
from skills.control.config import ControllerConfig, stiffness_laws
from skills.control.reference import ImpedanceReference
from skills.control.registry import controller_mode, law_names, mode_names
from skills.control.robot import TORQUE_LIMITS_NM
from skills.control.safety import TorqueLimiter

RATE_LIMIT_NM_S = 1000.0
DT_S = 0.001


def _spd(rng, scale_low, scale_high):
    A = rng.normal(size=(3, 3))
    Q, _ = np.linalg.qr(A)
    return Q @ np.diag(rng.uniform(scale_low, scale_high, 3)) @ Q.T


def _random_quat(rng, base, max_angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, max_angle)
    dq = np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]
    w0, x0, y0, z0 = base
    w1, x1, y1, z1 = dq
    return np.array([w1 * w0 - x1 * x0 - y1 * y0 - z1 * z0, w1 * x0 + x1 * w0 + y1 * z0 - z1 * y0,
                     w1 * y0 - x1 * z0 + y1 * w0 + z1 * x0, w1 * z0 + x1 * y0 - y1 * x0 + z1 * w0])


# every built-in mode with the default law, the modes that leave the law open with every other law
# that applies a stiffness, and the tests' toy law (as its own mode, and as the law of hic)
MODES_AND_LAWS = [(mode, "cartesian") for mode in mode_names()] + [
    (mode, law) for mode in mode_names() if controller_mode(mode).law is None
    for law in stiffness_laws() if law != "cartesian"] + [("toy", "cartesian"), ("hic", "toy")]


def test_the_safety_cases_run_every_registered_law(toy_law):
    run = {ControllerConfig(mode=mode, law=law).mode_law for mode, law in MODES_AND_LAWS}
    assert run == set(law_names())


@pytest.mark.slow
@pytest.mark.parametrize("mode, law", MODES_AND_LAWS)
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1))
def test_torque_and_rate_limits_hold_under_random_references_and_wrenches(toy_law, mode, law, seed):
    rng = np.random.default_rng(seed)
    session = open_session("table", controller={"mode": mode, "law": law}, seed=seed % 1000)
    robot, ctrl, model = session.robot, session.robot.controller, session.model
    st0 = robot.state()
    body = model.body("tool").id
    wrench = np.zeros(6)

    def disturb(m, d):
        d.xfrc_applied[body] = wrench

    robot.step_hooks.append(disturb)
    for _ in range(8):  # 8 segments of 25 ms with a new random reference and wrench each
        ctrl.set_reference(ImpedanceReference(
            position_m=st0.tool_position_m + rng.uniform(-0.4, 0.4, 3),
            orientation_wxyz=_random_quat(rng, st0.tool_orientation_wxyz, 2.0),
            linear_velocity_m_s=rng.uniform(-2.0, 2.0, 3),
            angular_velocity_rad_s=rng.uniform(-3.0, 3.0, 3),
            stiffness_translational_N_m=_spd(rng, 10.0, 8000.0),
            stiffness_rotational_Nm_rad=_spd(rng, 1.0, 300.0),
            damping_ratio=float(rng.uniform(0.2, 2.0)),
            feedforward_wrench=rng.uniform(-100.0, 100.0, 6),
            nullspace_posture_q=rng.uniform(-2.0, 2.0, 7) if rng.random() < 0.5 else None,
            stiffness_peak_N_m=rng.uniform(10.0, 8000.0) if rng.random() < 0.5 else None,
            desired_force_N=rng.uniform(-40.0, 40.0, 3) if rng.random() < 0.7 else None,
            force_min_N=-rng.uniform(0.0, 50.0, 3) if rng.random() < 0.5 else None,
            force_max_N=rng.uniform(0.0, 50.0, 3) if rng.random() < 0.5 else None,
        ))
        wrench[:] = np.r_[rng.uniform(-80, 80, 3), rng.uniform(-8, 8, 3)]
        robot.advance(0.025)
    tau = robot.timeseries()["tau"]
    assert np.all(np.isfinite(tau))
    assert np.all(np.abs(tau) <= TORQUE_LIMITS_NM + 1e-9)
    rate = np.abs(np.diff(tau, axis=0)) / DT_S
    assert rate.max() <= RATE_LIMIT_NM_S * (1 + 1e-9)
    if "tank_energy_J" in robot.timeseries() and ctrl.law.config.tank_enabled:  # qp: T >= epsilon
        assert robot.timeseries()["tank_energy_J"].min() >= ctrl.law.tank.params.epsilon_J - 1e-12
    session.close()


def test_limiter_replaces_non_finite_torques_and_respects_both_limits():
    limiter = TorqueLimiter(TORQUE_LIMITS_NM, RATE_LIMIT_NM_S, DT_S)
    limiter.reset(np.zeros(7))
    out = limiter(np.full(7, np.nan))
    assert np.all(out == 0.0) and limiter.nonfinite_count == 1
    out = limiter(np.array([np.inf, -np.inf, 0.5, np.nan, 0.0, 0.0, 0.0]))
    np.testing.assert_array_equal(out, [0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0])  # the last safe command
    assert limiter.nonfinite_count == 2
    for _ in range(200):
        out = limiter(np.full(7, 1e6))
    np.testing.assert_allclose(out, TORQUE_LIMITS_NM)
    out2 = limiter(-np.full(7, 1e6))
    np.testing.assert_allclose(out - out2, np.ones(7))  # one step of 1 N m


def test_limiting_in_place_equals_the_limiter_step_after_step():
    """`limit_in_place` (the control loop's path: the law's new array limited where it is) gives the
    same commands and counts as `__call__`, and hands anything but a float64 vector to it."""
    copying, in_place = (TorqueLimiter(TORQUE_LIMITS_NM, RATE_LIMIT_NM_S, DT_S) for _ in range(2))
    rng = np.random.default_rng(8)
    for limiter in (copying, in_place):
        limiter.reset(np.zeros(7))
    for step in range(500):
        tau = rng.normal(0.0, 30.0, 7) * (1.0 if step % 50 else 100.0)
        if step % 37 == 0:
            tau[rng.integers(7)] = rng.choice([np.nan, np.inf, -np.inf])
        expected = copying(tau)
        handed = tau.copy()
        got = in_place.limit_in_place(handed)
        assert got is handed and in_place.previous is handed
        assert got.tobytes() == expected.tobytes(), step
    assert in_place.nonfinite_count == copying.nonfinite_count > 0
    as_list = [1e6] * 7
    assert in_place.limit_in_place(as_list) is not as_list and as_list == [1e6] * 7
    integers = np.full(7, 10**6)
    assert in_place.limit_in_place(integers).dtype == np.float64 and integers[0] == 10**6


@pytest.mark.slow
def test_reference_step_produces_no_torque_step():
    """With the rate limiter opened wide, smoothing alone keeps torque steps small after a 10 cm step."""
    session = open_session("table", controller={"mode": "cartesian"})
    robot, ctrl = session.robot, session.robot.controller
    ctrl.limiter.step_Nm = 1e6  # no setting can open it: the test reaches into the limiter
    st0 = robot.state()
    robot.advance(0.2)
    ctrl.set_reference(ImpedanceReference(position_m=st0.tool_position_m + np.array([0.1, 0.0, 0.0]),
                                          orientation_wxyz=st0.tool_orientation_wxyz,
                                          stiffness_translational_N_m=np.eye(3) * 3000.0))
    robot.advance(0.05)
    tau = robot.timeseries()["tau"]
    jump = np.abs(np.diff(tau, axis=0)).max()
    # below the 1 N m per step the rate limit allows; unsmoothed, the 300 N step would be ~100 N m
    assert jump < 1.0
    session.close()


@pytest.mark.slow
def test_hold_stops_the_tool_where_it_is_and_drops_the_feedforward_wrench():
    session = open_session("table")
    robot, ctrl = session.robot, session.robot.controller
    st0 = robot.state()
    ctrl.set_reference(ImpedanceReference(position_m=st0.tool_position_m + np.array([0.0, 0.2, 0.0]),
                                          orientation_wxyz=st0.tool_orientation_wxyz,
                                          linear_velocity_m_s=np.array([0.0, 0.3, 0.0]),
                                          feedforward_wrench=np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0])))
    robot.advance(0.3)
    moving = robot.state()
    assert np.linalg.norm(moving.tool_twist[:3]) > 0.05
    ctrl.hold()
    robot.advance(1.5)
    held = robot.state()
    assert np.linalg.norm(held.tool_twist[:3]) < 1e-3
    assert np.linalg.norm(held.tool_position_m - moving.tool_position_m) < 0.05
    np.testing.assert_allclose(ctrl.smoother.F, 0.0, atol=1e-6)
    session.close()


def test_controller_config_errors_name_the_problem():
    with pytest.raises(ValueError, match="unknown controller mode 'stiff'"):
        ControllerConfig(mode="stiff")
    with pytest.raises(ValueError, match="unknown controller setting 'stifness_N_m'"):
        ControllerConfig.from_mapping({"mode": "hic", "stifness_N_m": 3})
    with pytest.raises(ValueError, match=r"settings of hic go in its own mapping: hic: \{stiffness_N_m"):
        ControllerConfig.from_mapping({"hic_stiffness_N_m": -1.0})
    with pytest.raises(ValueError, match="controller.hic.stiffness_N_m must be a number > 0 and <= 10000, "
                                         "got -1.0"):
        ControllerConfig.from_mapping({"hic": {"stiffness_N_m": -1.0}})
    with pytest.raises(ValueError, match="controller.law must be one of cartesian, hybrid, joint, "
                                         "got 'joints'"):
        ControllerConfig(mode="aic", law="joints")
    with pytest.raises(ValueError, match="controller.law must be one of cartesian, hybrid, joint, "
                                         "got 'position'"):
        ControllerConfig(mode="aic", law="position")  # position control applies no stiffness
    with pytest.raises(ValueError, match="controller.damping_ratio must be a number >= 0.1 and <= 5 or null, "
                                         "got 'high'"):
        ControllerConfig(damping_ratio="high")
    with pytest.raises(ValueError, match="controller.damping_ratio must be a number >= 0.1 and <= 5 or null, "
                                         "got 0"):
        ControllerConfig(damping_ratio=0)
    with pytest.raises(ValueError, match="controller.joint.stiffness_max_Nm_rad must exceed"):
        ControllerConfig.from_mapping({"joint": {"stiffness_min_Nm_rad": 10.0, "stiffness_max_Nm_rad": 10.0}})
    with pytest.raises(ValueError, match="controller.smoothing must be a mapping of settings, got 3"):
        ControllerConfig.from_mapping({"smoothing": 3})


def test_settings_are_nested_per_law_and_per_source():
    config = ControllerConfig.from_mapping({"mode": "hic", "law": "joint", "hic": {"stiffness_N_m": 2500.0},
                                            "joint": {"stiffness_max_Nm_rad": 1200.0},
                                            "smoothing": {"bandwidth_rad_s": 15.0}})
    assert config.mode_source == "hic" and config.mode_law == "joint"
    assert config.section("hic").stiffness_N_m == 2500.0
    assert config.section("hic").stiffness_rot_Nm_rad == 100.0  # its own default
    assert config.section("lic").stiffness_N_m == 300.0  # not given: the defaults
    assert config.section("joint").stiffness_max_Nm_rad == 1200.0
    assert config.smoothing.bandwidth_rad_s == 15.0


def test_settings_may_lower_the_robots_torque_rate_limit_never_raise_it():
    from skills.control.controller import ImpedanceController
    from skills.control.robot import build_pinocchio, get_tool

    arm = build_pinocchio(get_tool("knife"))
    assert ImpedanceController(arm).limiter.step_Nm == arm.torque_rate_limit_Nm_s * 0.001
    low = ImpedanceController(arm, ControllerConfig(torque_rate_limit_Nm_s=500.0))
    assert low.limiter.step_Nm == 500.0 * 0.001
    with pytest.raises(ValueError, match="torque_rate_limit_Nm_s must be a number > 0 and <= 1000"):
        ControllerConfig(torque_rate_limit_Nm_s=1e9)
    unchecked = ControllerConfig()
    object.__setattr__(unchecked, "torque_rate_limit_Nm_s", 1e9)  # a config that skipped its checks
    assert ImpedanceController(arm, unchecked).limiter.step_Nm == arm.torque_rate_limit_Nm_s * 0.001


@pytest.mark.slow
@pytest.mark.parametrize("mode, law, expected", [
    ("aic", "joint", "joint"), ("hic", "joint", "joint"), ("aic", "cartesian", "cartesian"),
    ("joint_vs", "cartesian", "joint"), ("cartesian", "joint", "cartesian"),
    ("position", "joint", "position")])
def test_the_law_follows_controller_law_only_for_the_stiffness_modes(mode, law, expected):
    session = open_session("table", controller={"mode": mode, "law": law})
    assert session.robot.controller.law.name == expected
    session.close()


@pytest.mark.slow
def test_the_joint_law_starts_without_a_jump():
    """Starting at a posture far from mid-range, the null-space pull starts from zero velocity (with a
    velocity step it reached 124 rad/s^2 and 2.5 N m per step; now about 5 rad/s^2 and 0.1 N m)."""
    session = open_session("table", controller={"mode": "joint_vs"})
    robot = session.robot
    robot.controller.limiter.step_Nm = 1e6  # the law alone: no setting can open the rate limit
    robot.advance(0.3)
    ts = robot.timeseries()
    acc = np.abs(np.diff(ts["dq"], axis=0)).max() / DT_S
    jump = np.abs(np.diff(ts["tau"], axis=0)).max()
    assert acc < 10.0 and jump < 0.5, (acc, jump)
    session.close()
