"""Hardware-bound limits: no `controller:` mapping can raise the torque-rate limit or the torque limits,
or make a stiffness, damping or gain non-finite or unbounded; the controller saturates a reference's
stiffness and refuses a feed-forward wrench beyond the robot's bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skills.control.config import ControllerConfig, check_controller_mapping, section_class
from skills.control.controller import ImpedanceController, bounded_feedforward, bounded_stiffness
from skills.control.limits import ROBOT_LIMITS
from skills.control.registry import law_names, mode_names, source_names

NASTY_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from([0, -1, 1e-300, 1e9, 1e308, 2**64, 10**400, 1000.0, 1000.0000001, 0.1, 5.0]),
    st.booleans(),
    st.text(max_size=5),
    st.none(),
)


def _section_fields(key: str) -> list[str]:
    return list(section_class(key).settings_fields())


SECTIONS = ["smoothing", *law_names(), *source_names()]


@st.composite
def controller_mappings(draw) -> dict:
    mapping: dict = {"mode": draw(st.sampled_from(mode_names()))}
    host = [f for f in ControllerConfig.settings_fields()
            if f not in ("mode", "law", "smoothing", "sections")]
    for key in draw(st.lists(st.sampled_from(host), unique=True)):
        mapping[key] = draw(NASTY_NUMBERS)
    for section in draw(st.lists(st.sampled_from(SECTIONS), unique=True, max_size=4)):
        fields = _section_fields(section)
        if fields:
            chosen = draw(st.lists(st.sampled_from(fields), unique=True, min_size=1))
            mapping[section] = {key: draw(NASTY_NUMBERS) for key in chosen}
    return mapping


@pytest.fixture(scope="module")
def arm():
    from skills.control.robot import build_pinocchio, get_tool

    return build_pinocchio(get_tool("knife"))


def _numbers(settings_obj) -> list[float]:
    values = []
    for key in settings_obj.settings_fields():
        value = getattr(settings_obj, key)
        if isinstance(value, int | float) and not isinstance(value, bool):
            values.append(float(value))
    return values


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mapping=controller_mappings())
def test_no_controller_mapping_raises_a_hardware_limit(arm, mapping):
    problems = check_controller_mapping(mapping)
    if problems:
        with pytest.raises(ValueError):
            ControllerConfig.from_mapping(mapping)
        return
    config = ControllerConfig.from_mapping(mapping)
    controller = ImpedanceController(arm, config)
    assert controller.limiter.step_Nm <= ROBOT_LIMITS.torque_rate_limit_Nm_s * controller.dt_s
    np.testing.assert_array_equal(controller.limiter.limits_Nm, ROBOT_LIMITS.torque_limits_Nm)
    if config.damping_ratio is not None:
        assert ROBOT_LIMITS.damping_ratio_min <= config.damping_ratio <= ROBOT_LIMITS.damping_ratio_max
    for key in SECTIONS:
        section = config.smoothing if key == "smoothing" else config.section(key)
        assert all(math.isfinite(v) for v in _numbers(section)), (key, section)
        for name, value in zip(section.settings_fields(), _numbers(section), strict=False):
            if "stiffness" in name and name.endswith("_N_m"):
                assert value <= ROBOT_LIMITS.stiffness_max_N_m
            if "stiffness" in name and name.endswith("_Nm_rad") and key != "joint":
                assert value <= ROBOT_LIMITS.stiffness_rot_max_Nm_rad
            if key == "joint" and "stiffness" in name:
                assert value <= ROBOT_LIMITS.joint_stiffness_max_Nm_rad


@pytest.mark.parametrize("mapping", [
    {"mode": "aic", "torque_rate_limit_Nm_s": 1.0e9},
    {"mode": "aic", "torque_rate_limit_Nm_s": 1000.0001},
    {"mode": "hic", "hic": {"stiffness_N_m": math.inf}},
    {"mode": "hic", "hic": {"stiffness_N_m": 1.0e7}},
    {"mode": "hic", "damping_ratio": 1e-6},
    {"mode": "hic", "damping_ratio": math.nan},
    {"mode": "aic", "joint": {"stiffness_max_Nm_rad": 10**400}},
    {"mode": "aic", "smoothing": {"bandwidth_rad_s": 2**64}},
])
def test_the_issue_cases_are_refused(mapping):
    assert check_controller_mapping(mapping)


def test_the_robot_bounds_are_the_pandas():
    assert ROBOT_LIMITS.torque_rate_limit_Nm_s == 1000.0
    assert ROBOT_LIMITS.torque_limits_Nm == (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    assert check_controller_mapping({"mode": "aic", "torque_rate_limit_Nm_s": 1000.0}) == []
    assert check_controller_mapping({"mode": "aic", "torque_rate_limit_Nm_s": 250.0}) == []


def test_a_reference_stiffness_is_saturated_at_the_robots_bound():
    K = np.diag([2000.0, 3000.0, 4000.0, 50.0, 60.0, 70.0])
    assert bounded_stiffness(K) is K  # within bounds: untouched
    K_high = np.diag([2000.0, 3e4, 1e7, 50.0, 60.0, 1e5])
    bounded = bounded_stiffness(K_high)
    np.testing.assert_allclose(np.diag(bounded), [2000.0, 1e4, 1e4, 50.0, 60.0, 500.0])
    for bad in (np.full((6, 6), np.nan), np.diag([-100.0, 1, 1, 1, 1, 1]), np.triu(np.ones((6, 6)))):
        with pytest.raises(ValueError, match="stiffness"):
            bounded_stiffness(bad)


def test_a_feedforward_wrench_beyond_the_robots_bound_is_saturated():
    within = np.array([0.0, 0.0, 100.0, 0.0, 0.0, 5.0])
    assert bounded_feedforward(within) is within
    np.testing.assert_allclose(bounded_feedforward(np.array([0.0, 300.0, 400.0, 0.0, 0.0, 40.0])),
                               [0.0, 90.0, 120.0, 0.0, 0.0, 20.0])


def test_a_bound_value_sent_again_is_bounded_alike():
    """Skills resend the same stiffness and wrench every tick; the second time gives the same answer:
    the new array itself within bounds, an equal bounded copy of its own beyond them."""
    for bound, within, beyond in (
        (bounded_stiffness, np.diag([2000.0, 3000.0, 4000.0, 50.0, 60.0, 70.0]),
         np.diag([2000.0, 3e4, 1e7, 50.0, 60.0, 1e5])),
        (bounded_feedforward, np.array([0.0, 0.0, 100.0, 0.0, 0.0, 5.0]),
         np.array([0.0, 300.0, 400.0, 0.0, 0.0, 40.0])),
    ):
        for _ in range(2):
            again = within.copy()
            assert bound(again) is again
        first = bound(beyond.copy())
        expected = first.copy()
        first[:] = 0.0  # a caller writing into its bounded array changes nothing for the next one
        second = bound(beyond.copy())
        assert second is not first and second.tobytes() == expected.tobytes()
        with pytest.raises(ValueError):
            bound(np.full_like(beyond, np.nan))
        with pytest.raises(ValueError):  # an error is never remembered
            bound(np.full_like(beyond, np.nan))


@pytest.mark.parametrize("bad", [
    {"position_m": np.array([0.4, np.nan, 0.3])},
    {"orientation_wxyz": np.zeros(4)},
    {"linear_velocity_m_s": np.array([0.0, np.inf, 0.0])},
    {"feedforward_wrench": np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0])},
    {"stiffness_translational_N_m": -np.eye(3)},
])
def test_a_rejected_reference_changes_nothing(arm, bad):
    from skills.control.reference import ImpedanceReference

    controller = ImpedanceController(arm, ControllerConfig.from_mapping({"mode": "cartesian"}))
    q = 0.5 * (arm.q_min + arm.q_max)
    controller.reset(0.0, q, np.zeros(7))
    good = {"position_m": controller.dyn.position + 0.01, "orientation_wxyz": np.array([0.0, 1.0, 0.0, 0.0]),
            "linear_velocity_m_s": np.array([0.02, 0.0, 0.0])}
    controller.set_reference(ImpedanceReference(**good))
    sm = controller.smoother
    before = (sm._target.copy(), sm.K_ref.copy(), sm.F_ref.copy(), controller._last_ref_v.copy(),
              controller._last_ref_t, controller.reference)
    with pytest.raises(ValueError):
        controller.set_reference(ImpedanceReference(**{**good, **bad}))
    after = (sm._target, sm.K_ref, sm.F_ref, controller._last_ref_v, controller._last_ref_t,
             controller.reference)
    for was, now in zip(before, after, strict=True):
        if isinstance(was, np.ndarray):
            np.testing.assert_array_equal(now, was)
        else:
            assert now is was or now == was
