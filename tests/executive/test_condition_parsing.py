"""Conditions and decision trees as data: parsing, evaluation and their error messages."""

from __future__ import annotations

import numpy as np
import pytest

from executive.blackboard import Blackboard, Ref
from executive.conditions import ConditionError, parse_condition
from executive.decision import decide, parse_decision
from executive.errors import Location, Problems
from executive.testing import ScriptedRobot
from skills.base import SkillContext

HERE = Location("test.yaml", 3, 5)


def _ctx(**values) -> SkillContext:
    robot = ScriptedRobot()
    return SkillContext(clock=robot, blackboard=Blackboard(values), robot=robot)


def _parse(data):
    problems = Problems()
    condition = parse_condition(data, HERE, problems)
    return condition, [str(p) for p in problems.items]


@pytest.mark.parametrize(
    ("data", "values", "holds"),
    [
        ({"compare": {"key": "w", "op": ">", "value": 0.04}}, {"w": 0.05}, True),
        ({"compare": {"key": "w", "op": "<=", "value": "limit"}}, {"w": 0.05, "limit": 0.05}, True),
        ({"compare": {"key": "w", "op": ">", "value": 0.04}}, {"w": "wide"}, False),
        ({"equals": {"key": "t.class", "value": "carrot"}}, {"t": {"class": "carrot"}}, True),
        ({"in": {"key": "t.class", "values": ["potato", "carrot"]}}, {"t": {"class": "leek"}}, False),
        ({"exists": "t.cut_point"}, {"t": {"cut_point": [0, 0, 0]}}, True),
        ({"exists": "t.cut_point"}, {"t": {}}, False),
        ({"not": {"exists": "t"}}, {}, True),
        ({"all": [{"exists": "a"}, {"exists": "b"}]}, {"a": 1}, False),
        ({"any": [{"exists": "a"}, {"exists": "b"}]}, {"a": 1}, True),
    ],
)
def test_blackboard_conditions(data, values, holds):
    condition, problems = _parse(data)
    assert problems == []
    assert condition.holds(_ctx(**values)) is holds


def test_force_and_workspace_read_the_robot_state():
    ctx = _ctx(box={"min": [0.0, -1.0, 0.0], "max": [1.0, 1.0, 1.0]})
    above, _ = _parse({"force_above": {"threshold_N": 10, "axis": "z"}})
    box, _ = _parse({"left_workspace": "box"})
    ctx.robot.set_force([30.0, 0.0, 5.0])
    assert not above.holds(ctx)  # z is 5 N, the norm would be 30.4 N
    ctx.robot.set_force([0.0, 0.0, 12.0])
    assert above.holds(ctx) and above.reason(ctx) == "force (z) 12.0 N > 10 N"
    assert not box.holds(ctx)
    ctx.robot.tool_position_m = np.array([0.5, 0.0, 1.2])
    assert box.holds(ctx)
    assert box.reads() == [("box", HERE)]


def test_workspace_box_on_the_blackboard_is_rechecked_when_it_changes():
    ctx = _ctx(box={"min": [0.0, -1.0, 0.0], "max": [1.0, 1.0, 1.0]})
    box_value = ctx.blackboard.get("box")
    box, _ = _parse({"left_workspace": "box"})
    ctx.robot.tool_position_m = np.array([0.5, 0.0, 0.8])
    assert not box.holds(ctx)
    box_value["max"] = [1.0, 1.0, 0.5]  # the same mapping, changed in place
    assert box.holds(ctx)
    box_value["max"] = [1.0, 1.0, -0.5]  # now below min on z: the check runs again
    with pytest.raises(ConditionError, match="must be below max"):
        box.holds(ctx)
    ctx.blackboard.set("box", {"min": [0.0, -1.0, 0.0], "max": [1.0, 1.0, 1.0]})  # a new mapping
    assert not box.holds(ctx)
    ctx.robot.tool_position_m = np.array([np.nan, 0.0, 0.2])
    assert not box.holds(ctx)  # a position that is not a number is outside no box (as before)


def test_conditions_needing_a_robot_say_so():
    condition, _ = _parse({"force_below": 3})
    with pytest.raises(ConditionError, match="reads the robot state but the run has no robot"):
        condition.holds(SkillContext(clock=None, blackboard=Blackboard()))


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            {"force_abvoe": 60},
            "test.yaml:3:5: error: unknown condition 'force_abvoe' (hint: did you mean 'force_above'?)",
        ),
        (
            {"force_above": -1},
            "test.yaml:3:5: error: parameter 'threshold_N' of condition 'force_above' = -1 N is below the "
            "minimum 0.1 N",
        ),
        (
            {"force_above": 1.0e6},  # a limit contact can never reach switches the monitor off
            "is above the maximum 150 N",
        ),
        ({"torque_above": 0}, "is below the minimum 0.01 N m"),
        ({"left_workspace": {"min": [float("nan"), 0, 0], "max": [1, 1, 1]}}, "must be a list of 3 numbers"),
        ({"force_above": 2**64 * 10}, "is above the maximum 150 N"),
        (
            {"force_above": {"threshold_N": -1, "axis": "z"}},  # the mapping form is bounded alike
            "is below the minimum 0.1 N",
        ),
        (
            {"compare": {"key": "x", "op": "=>", "value": 1}},
            "test.yaml:3:5: error: parameter 'op' of condition 'compare' = '=>' is not allowed",
        ),
        ({"left_workspace": {"box": "b", "min": [0, 0, 0]}}, "either a blackboard key or min and max"),
        ({"in": {"key": "x", "values": [[1]]}}, "must be a list of plain values"),
        ({"all": []}, "'all' needs a non-empty list of conditions"),
        ({"compare": {"key": "x", "value": 1}}, "test.yaml:3:5: error: condition 'compare' is missing 'op'"),
        ({"left_workspace": {"min": [1, 0, 0], "max": [0, 1, 1]}}, "must be below max"),
        ({"exists": "not a key"}, "must be a blackboard key"),
        (["force_above", 60], "a condition must be a one-key mapping"),
    ],
)
def test_condition_errors(data, message):
    condition, problems = _parse(data)
    assert condition is None
    assert any(p.startswith(message) or message in p for p in problems), problems


def test_decision_tree_numeric_categorical_and_defaults():
    problems = Problems()
    tree = parse_decision(
        {
            "on": "t.class",
            "cases": {
                "carrot": {
                    "on": "t.width_m",
                    "threshold": "params.w",
                    "below": "slice",
                    "above": ["saw", "chop"],
                }
            },
            "default": ["saw"],
        },
        HERE,
        problems,
    )
    assert not problems
    board = Blackboard({"params": {"w": 0.04}, "t": {"class": "carrot", "width_m": 0.05}})
    assert decide(tree, board) == (
        ["saw", "chop"],
        ["t.class = 'carrot': case 'carrot'", "t.width_m = 0.05 >= 0.04: above"],
    )
    board.set("t", {"class": "carrot"})
    ranked, reasons = decide(tree, board)
    assert ranked == [] and "not a number" in reasons[-1] and "no default" in reasons[-1]
    board.set("t", {"class": "tomato"})
    assert decide(tree, board)[0] == ["saw"]
    assert isinstance(tree.cases["carrot"].threshold, Ref)


def test_a_negative_threshold_from_the_blackboard_is_an_error_not_an_abort():
    condition, problems = _parse({"force_above": "params.force_limit_N"})
    assert problems == []
    ctx = _ctx(params={"force_limit_N": -80.0})
    with pytest.raises(ConditionError, match="must be >= 0"):
        condition.holds(ctx)


def test_a_blackboard_threshold_is_checked_again_when_its_value_changes():
    """A monitor reads its threshold at every tick; a value checked once is not checked again, but a
    new value on the blackboard is."""
    condition, problems = _parse({"force_above": "params.force_limit_N"})
    assert problems == []
    ctx = _ctx(params={"force_limit_N": 80.0})
    assert condition.number("threshold_N", condition.threshold_N, ctx) == 80.0
    assert condition.number("threshold_N", condition.threshold_N, ctx) == 80.0
    ctx.blackboard.set("params", {"force_limit_N": -1.0})
    with pytest.raises(ConditionError, match="must be >= 0"):
        condition.holds(ctx)
    ctx.blackboard.set("params", {"force_limit_N": "high"})
    with pytest.raises(ConditionError, match="not a number"):
        condition.holds(ctx)


def _condition_state(condition) -> dict:
    """Everything a parsed condition holds; Refs by key and state objects (a detector) by their
    contents, as each parse makes its own."""
    def plain(value):
        if isinstance(value, Ref):
            return Ref, value.key
        return (type(value), _condition_state(value)) if hasattr(value, "__dict__") else value
    return {name: plain(value) for name, value in vars(condition).items()}


@pytest.mark.parametrize("text", [
    "{compare: {key: x, op: '>', value: 2.0}}",
    "{compare: {key: x, op: '<', value: limit}}",
    "{force_above: 60}",
    "{force_above: {threshold_N: params.limit_N, axis: z}}",
    "{exists: target.cut_point}",
    "{equals: {key: t.class, value: carrot}}",
    "{cut_through: {target: target}}",
    "{pass_stalled: frame}",
    "{left_workspace: box}",
])
def test_a_condition_written_again_is_parsed_as_if_it_were_the_first(text, tmp_path):
    """The same condition at several places (one parser reuses its parse): each is its own object,
    located at its own place, with its reads there, as a parse of it alone gives."""
    from executive.parameters import ParamParser
    from executive.source import load_yaml_text

    lines = [f"- {text}", "-   " + text, f"- - {text}", f"- {text}"]
    data = load_yaml_text("\n".join(lines) + "\n", "t.yaml", Problems())
    items = [data[0], data[1], data[2][0], data[3]]
    parser = ParamParser(problems := Problems())
    shared = [parse_condition(item, HERE, problems, parser) for item in items]
    alone = [parse_condition(item, HERE, Problems(), ParamParser(Problems())) for item in items]
    assert problems.items == []
    assert len(parser.condition_templates) == 1  # the later three were made from the first's parse
    assert len({id(c) for c in shared}) == len(shared)
    for one, other in zip(shared, alone, strict=True):
        assert _condition_state(one) == _condition_state(other)
    assert [c.loc.col for c in shared] == [3, 5, 5, 3]
    assert len({str(loc) for c in shared for _, loc in c.read_keys}) == len(shared) * len(shared[0].read_keys)


def test_conditions_that_differ_only_in_a_zero_sign_or_a_type_are_not_confused():
    from executive.parameters import ParamParser

    parser = ParamParser(Problems())
    made = [parse_condition({"compare": {"key": "x", "op": ">", "value": v}}, HERE, parser.problems, parser)
            for v in (0.0, -0.0, 0, 1, 1.0, True)]
    assert [c.describe() for c in made[:2]] == ["x > 0", "x > -0"]
    assert [type(c.value) for c in made[:5]] == [float] * 5
    assert parser.problems.items[0].message.startswith("parameter 'value' of condition 'compare' must be a")


def test_stateful_conditions_written_twice_keep_separate_state():
    from executive.parameters import ParamParser

    parser = ParamParser(Problems())
    first, second = (parse_condition({"cut_through": {"target": "t"}}, HERE, parser.problems, parser)
                     for _ in range(2))
    assert first is not second and first.keeps_state
    assert first.detector is not second.detector
