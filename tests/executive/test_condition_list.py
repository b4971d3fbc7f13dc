"""A list of conditions checked in order: the first that holds, with one robot read per run of limits."""

from __future__ import annotations

import numpy as np
import pytest

from executive.blackboard import Blackboard
from executive.condition_list import ConditionList
from executive.conditions import ConditionError, parse_condition
from executive.errors import Location, Problems
from executive.testing import ScriptedRobot
from skills.base import SkillContext
from skills.conditions.robot import ForceAbove

HERE = Location("test.yaml", 3, 5)


class CountingRobot(ScriptedRobot):
    """Test double: a scripted robot that counts its state reads."""

    def __init__(self) -> None:
        super().__init__()
        self.reads = 0

    def state(self):
        self.reads += 1
        return super().state()


def _parse(data):
    problems = Problems()
    condition = parse_condition(data, HERE, problems)
    assert condition is not None, [str(p) for p in problems.items]
    return condition


def _ctx(robot=None, **values) -> SkillContext:
    robot = robot if robot is not None else ScriptedRobot()
    return SkillContext(clock=robot, blackboard=Blackboard(values), robot=robot)


def _first_by_holds(conditions, ctx):
    """What a monitor did before: each condition's `holds` in turn."""
    return next((c for c in conditions if c.holds(ctx)), None)


KINDS = [
    lambda rng: {"force_above": float(rng.choice([0.5, 5.0, 10.0, 20.0, 40.0]))},
    lambda rng: {"force_above": {"threshold_N": float(rng.uniform(0.1, 30.0)),
                                 "axis": str(rng.choice(list("xyz")))}},
    lambda rng: {"force_below": float(rng.uniform(0.0, 30.0))},
    lambda rng: {"force_below": {"threshold_N": float(rng.uniform(0.0, 30.0)), "axis": "z"}},
    lambda rng: {"torque_above": float(rng.uniform(0.01, 5.0))},
    lambda rng: {"force_above": "limit"},
    lambda rng: {"compare": {"key": "w", "op": ">", "value": float(rng.uniform(0.0, 1.0))}},
    lambda rng: {"left_workspace": {"min": [0.2, -0.3, 0.0], "max": [0.8, 0.3, 0.5]}},
]


def test_the_first_holding_condition_is_the_one_each_holds_in_turn_gives():
    rng = np.random.default_rng(0)
    fired = set()
    for _ in range(400):
        conditions = [_parse(KINDS[i](rng)) for i in rng.integers(0, len(KINDS), rng.integers(1, 12))]
        checked = ConditionList(conditions)
        robot = ScriptedRobot()
        ctx = _ctx(robot, limit=float(rng.uniform(1.0, 30.0)), w=float(rng.uniform(0.0, 1.0)))
        for _ in range(5):
            robot.wrench_external = rng.normal(0.0, 12.0, 6)
            robot.tool_position_m = rng.uniform([0.1, -0.4, -0.1], [0.9, 0.4, 0.6])
            expected = _first_by_holds(conditions, ctx)
            assert checked.first_holding(ctx) is expected
            fired.add(None if expected is None else expected.kind)
    assert {None, "force_above", "force_below", "torque_above", "compare", "left_workspace"} <= fired


def test_a_run_of_force_limits_reads_the_robot_once_per_check():
    robot = CountingRobot()
    conditions = [_parse({"force_above": 110.0 - 0.1 * i}) for i in range(100)]  # 110 N down to 100.1 N
    checked = ConditionList(conditions)
    ctx = _ctx(robot)
    robot.set_force([0.0, 0.0, 50.0])
    assert checked.first_holding(ctx) is None
    assert robot.reads == 1
    robot.set_force([0.0, 0.0, 100.25])
    assert checked.first_holding(ctx) is conditions[98]  # 100.2 N, the first in order below 100.25 N
    robot.set_force([0.0, 0.0, 120.0])
    assert checked.first_holding(ctx) is conditions[0]
    assert robot.reads == 3


def test_the_first_in_order_holds_not_the_lowest_limit():
    conditions = [_parse({"force_above": 60.0}), _parse({"force_above": 20.0}), _parse({"force_below": 90.0})]
    checked = ConditionList(conditions)
    robot = ScriptedRobot()
    robot.set_force([0.0, 0.0, 70.0])
    assert checked.first_holding(_ctx(robot)) is conditions[0]
    robot.set_force([0.0, 0.0, 30.0])
    assert checked.first_holding(_ctx(robot)) is conditions[1]
    robot.set_force([0.0, 0.0, 10.0])
    assert checked.first_holding(_ctx(robot)) is conditions[2]


def test_without_a_robot_the_first_robot_condition_says_so():
    conditions = [_parse({"compare": {"key": "w", "op": ">", "value": 1.0}}), _parse({"torque_above": 5.0}),
                  _parse({"force_above": 5.0})]
    ctx = SkillContext(clock=ScriptedRobot(), blackboard=Blackboard({"w": 0.0}), robot=None)
    with pytest.raises(ConditionError, match="condition 'torque_above' reads the robot state"):
        ConditionList(conditions).first_holding(ctx)


def test_limits_read_at_run_time_and_changed_checks_are_not_fixed_limits():
    assert _parse({"force_above": 60.0}).threshold() is not None
    assert _parse({"force_above": "params.limit"}).threshold() is None
    assert _parse({"torque_above": "params.limit"}).threshold() is None
    assert _parse({"exists": "target"}).threshold() is None

    class ForceAboveTwice(ForceAbove):  # test double: a kind that changes the check
        def holds(self, ctx):
            return self.force_N(ctx) > 2 * self.threshold_N

    class ForceAboveFiltered(ForceAbove):  # test double: a kind that reads the force otherwise
        def force_N(self, ctx):
            return 0.5 * super().force_N(ctx)

    assert ForceAboveTwice(60.0).threshold() is None
    assert ForceAboveFiltered(60.0).threshold() is None
