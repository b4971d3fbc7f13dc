"""Semantics a behaviour-tree user relies on: blackboard values owned by the run, timeouts that let a
child finish at the limit, a monitor's hold on a first-tick abort, halted strategy attempts recorded."""

from __future__ import annotations

import fake_skills  # noqa: F401  (fake_cut)
import pytest

from executive.blackboard import Blackboard
from executive.errors import ValidationError
from executive.loader import load_tree
from executive.testing import Harness


def _doc(tmp_path, text: str, name: str = "tree.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return load_tree(str(path))


def test_a_dotted_write_changes_neither_the_loaded_tree_nor_a_second_run(tmp_path):
    doc = _doc(tmp_path, """
name: t
blackboard: {cfg: {n: 0}}
root:
  sequence:
    - condition: {equals: {key: cfg.n, value: 0}}
    - set: {key: cfg.n, value: 5}
""")
    for _ in range(2):
        h = Harness(doc)
        h.tick()
        h.assert_status("", "SUCCESS")
        assert h.blackboard.get("cfg.n") == 5


def test_a_set_value_is_written_afresh_every_time(tmp_path):
    doc = _doc(tmp_path, """
name: t
root:
  repeat:
    times: 2
    child:
      sequence:
        - set: {key: cfg, value: {n: 0}}
        - condition: {equals: {key: cfg.n, value: 0}}
        - set: {key: cfg.n, value: 5}
""")
    h = Harness(doc)
    h.tick(2)  # one success of the child per tick
    h.assert_status("", "SUCCESS")


def test_a_dotted_write_makes_the_record_and_refuses_a_non_mapping():
    board = Blackboard()
    board.set("cfg.gain.k", 1)
    assert board.get("cfg") == {"gain": {"k": 1}} and board.exists("cfg")
    board.set("cfg", {"gain": {"k": 2}})
    assert board.get("cfg.gain.k") == 2
    board.set("v", 3)
    with pytest.raises(ValueError, match=r"cannot set v\.w: v holds 3 \(int\), not a mapping"):
        board.set("v.w", 1)


@pytest.mark.parametrize("seconds, child, expected", [
    (0.05, "{wait: 0.05}", "SUCCESS"),  # finishes at the limit
    (0.0, "succeed", "SUCCESS"),        # finishes at once
    (0.0, "{wait: 0.05}", "FAILURE"),
])
def test_a_timeout_fails_only_a_child_still_running_at_the_limit(tmp_path, seconds, child, expected):
    root = f"{{timeout: {{seconds: {seconds}, child: {child}}}}}"
    doc = _doc(tmp_path, f"name: t\ntick_hz: 100\nroot: {root}\n")
    h = Harness(doc)
    for _ in range(10):
        if h.tick().name != "RUNNING":
            break
    h.assert_status("", expected)


def test_repeat_zero_times_succeeds_at_once(tmp_path):
    doc = _doc(tmp_path, "name: t\nroot: {repeat: {times: 0, child: fail}}\n")
    h = Harness(doc)
    h.tick()
    h.assert_status("", "SUCCESS")


def test_a_monitor_aborting_on_its_first_tick_commands_a_hold(tmp_path):
    doc = _doc(tmp_path, """
name: t
root:
  monitor:
    abort_if: [{force_above: 10}]
    child: {fake_cut: {ticks: 100}}
""")
    h = Harness(doc)
    h.robot.set_force([0.0, 0.0, 20.0])
    h.tick()
    h.assert_status("", "FAILURE")
    assert h.robot.controller.holds >= 1


def test_a_strategy_halted_by_a_monitor_is_an_attempt_with_the_monitors_reason(tmp_path):
    doc = _doc(tmp_path, """
name: t
root:
  monitor:
    abort_if: [{force_above: 10}]
    child:
      strategy_selector:
        name: cut
        decide: [a, b]
        strategies: {a: running, b: succeed}
""")
    h = Harness(doc)
    h.tick()
    h.robot.set_force([0.0, 0.0, 20.0])
    h.tick()
    h.assert_status("", "FAILURE")
    [attempt] = h.built.attempts()
    assert (attempt["strategy"], attempt["status"]) == ("a", "HALTED")
    assert "force" in attempt["reason"] and "halted while running" in attempt["reason"]
    h.assert_event("strategy_result", strategy="a", status="HALTED")


def test_attempts_of_nested_selectors_are_listed_in_the_order_they_started(tmp_path):
    doc = _doc(tmp_path, """
name: t
tick_hz: 10
root:
  strategy_selector:
    name: outer
    decide: [first, second]
    strategies:
      first:
        sequence:
          - strategy_selector:
              name: inner
              decide: [x, y]
              strategies: {x: fail, y: succeed}
          - wait: 0.1
          - fail
      second: succeed
""")
    h = Harness(doc)
    h.tick(2)  # inner: x fails, y succeeds; the wait ends on the second tick, first fails, second runs
    h.assert_status("", "SUCCESS")
    assert [(a["strategy"], a["status"]) for a in h.built.attempts()] == [
        ("first", "FAILURE"), ("x", "FAILURE"), ("y", "SUCCESS"), ("second", "SUCCESS")]


@pytest.mark.parametrize("root", [
    "{sequence: [{condition: {cut_through: {dwell_s: 0.05}}}, succeed]}",
    "{guard: {if: {any: [{cut_through: {dwell_s: 0.05}}]}, child: succeed}}",
    "{fsm: {initial: a, states: {a: {do: succeed, transitions: [{on: success, if: cut_through, to: b}]}, "
    "b: {final: success}}}}",
])
def test_a_condition_with_a_dwell_where_it_can_never_hold_is_a_validation_error(tmp_path, root):
    with pytest.raises(ValidationError, match="holds only after several checks"):
        _doc(tmp_path, f"name: t\ninputs: [target]\nroot: {root}\n")


def test_a_dwell_condition_checked_every_tick_or_without_dwell_is_valid(tmp_path):
    header = "name: t\ninputs: [target]\nroot: "
    _doc(tmp_path, header + "{guard: {if: {cut_through: {dwell_s: 0}}, child: succeed}}\n")
    _doc(tmp_path, header + "{fsm: {initial: a, states: {a: {do: running, "
                   "transitions: [{if: cut_through, to: b}]}, b: {final: success}}}}\n")


def test_an_object_order_for_an_ambiguous_or_twice_ranked_selector_is_refused(tmp_path):
    selector = ("{{strategy_selector: {{name: cut, decide: [{a}, {b}], "
                "strategies: {{{a}: succeed, {b}: succeed}}}}}}")
    (tmp_path / "tree.yaml").write_text(
        "name: t\nroot:\n  sequence:\n    - " + selector.format(a="a", b="b") + "\n    - "
        + selector.format(a="c", b="d") + "\n")
    (tmp_path / "objects").mkdir()
    (tmp_path / "objects" / "two.yaml").write_text("strategy_order: {cut: [c]}\n")
    with pytest.raises(ValidationError, match="2 strategy_selectors are named 'cut'"):
        load_tree(str(tmp_path / "tree.yaml"), "two")
    (tmp_path / "tree.yaml").write_text("name: t\nroot: " + selector.format(a="a", b="b") + "\n")
    (tmp_path / "objects" / "twice.yaml").write_text("strategy_order: {cut: [a, a]}\n")
    with pytest.raises(ValidationError, match="'a' is ranked twice"):
        load_tree(str(tmp_path / "tree.yaml"), "twice")
