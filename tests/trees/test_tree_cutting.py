"""Tick-by-tick tests of trees/cutting.yaml with stand-in skills: every decision branch and every
monitor condition (force, torque, workspace, cut through) of every strategy."""

from pathlib import Path

import numpy as np
import pytest

from executive.testing import Harness

TREE = Path(__file__).resolve().parents[2] / "trees" / "cutting.yaml"
BOARD_Z_M = 0.02
SKILLS = {"slice": "sequence/slice", "saw": "sequence/saw", "chop": "sequence/chop"}


def target(cls: str) -> dict:
    return {"class": cls, "centre_m": [0.5, 0.0, BOARD_Z_M], "cut_point": [0.5, 0.0, 0.06],
            "cut_quat_wxyz": [0.0, 1.0, 0.0, 0.0], "cutting_direction": [1.0, 0.0, 0.0]}


def harness(cls: str, **skills: str) -> Harness:
    scripts = {"detect": "S", "above_cut": "S", "lift": "S"}
    scripts.update({SKILLS[k]: v for k, v in skills.items()})
    for k in SKILLS:
        scripts.setdefault(SKILLS[k], "R")
    h = Harness(TREE, scripts=scripts)
    h.set("target", target(cls))
    h.robot.tool_position_m = np.array([0.5, 0.0, 0.06])
    return h


@pytest.mark.parametrize(("cls", "ranking"), [
    ("potato", ["slice", "saw", "chop"]),
    ("cucumber", ["slice", "saw", "chop"]),
    ("carrot", ["saw", "chop", "slice"]),
    ("eggplant", ["saw", "chop", "slice"]),
    ("onion", ["saw", "chop"]),  # default branch: a class without a case
])
def test_decision_ranks_and_falls_back_in_order(cls, ranking):
    h = harness(cls, **{s: "F" for s in ranking[:-1]}, **{ranking[-1]: "S"})
    status = h.run(max_ticks=50)
    assert status.name == "SUCCESS"
    assert [a["strategy"] for a in h.attempts()] == ranking
    assert [a["status"] for a in h.attempts()] == ["FAILURE"] * (len(ranking) - 1) + ["SUCCESS"]
    h.assert_status("lift", "SUCCESS")
    for name in set(SKILLS) - set(ranking):
        h.assert_tick_count(SKILLS[name], 0)


def test_first_strategy_success_runs_nothing_else():
    h = harness("carrot", saw="RRS")
    assert h.run(max_ticks=20).name == "SUCCESS"
    assert [a["strategy"] for a in h.attempts()] == ["saw"]
    h.assert_tick_count("sequence/chop", 0)


def test_all_strategies_failing_fails_the_tree():
    h = harness("potato", slice="F", saw="F", chop="F")
    assert h.run(max_ticks=20).name == "FAILURE"
    assert len(h.attempts()) == 3
    h.assert_tick_count("lift", 0)
    h.assert_event("strategies_exhausted")


def test_detect_failure_stops_before_any_strategy():
    scripts = {"detect": "F", "above_cut": "S", "lift": "S", **{v: "R" for v in SKILLS.values()}}
    h = Harness(TREE, scripts=scripts)
    assert h.run(max_ticks=5).name == "FAILURE"
    assert h.attempts() == []


def _running(strategy: str) -> Harness:
    cls = {"slice": "potato", "saw": "carrot", "chop": "carrot"}[strategy]
    skills = {"saw": "F"} if strategy == "chop" else {}
    h = harness(cls, **skills)
    h.tick(3)
    h.assert_status(SKILLS[strategy], "RUNNING")
    assert h.active_strategy == strategy
    return h


@pytest.mark.parametrize("strategy", list(SKILLS))
def test_force_limit_aborts_the_strategy(strategy):
    h = _running(strategy)
    h.robot.set_force([0.0, 0.0, 85.0])  # above params.force_limit_N = 80
    h.tick()
    h.assert_status(SKILLS[strategy], "INVALID")
    event = h.assert_event("monitor", verdict="abort")
    assert "force (norm) 85.0 N > 80 N" in event["reason"]
    assert h.attempts()[0]["strategy"] == strategy or strategy == "chop"


@pytest.mark.parametrize("strategy", list(SKILLS))
def test_torque_limit_aborts_the_strategy(strategy):
    h = _running(strategy)
    h.robot.wrench_external = np.array([0.0, 0.0, 5.0, 0.0, 12.0, 0.0])
    h.tick()
    h.assert_status(SKILLS[strategy], "INVALID")
    assert "torque 12.00 N m > 10 N m" in h.assert_event("monitor", verdict="abort")["reason"]


@pytest.mark.parametrize("strategy", list(SKILLS))
def test_leaving_the_workspace_aborts_the_strategy(strategy):
    h = _running(strategy)
    h.robot.tool_position_m = np.array([0.9, 0.0, 0.1])
    h.tick()
    h.assert_status(SKILLS[strategy], "INVALID")
    assert "outside" in h.assert_event("monitor", verdict="abort")["reason"]


@pytest.mark.parametrize("strategy", list(SKILLS))
def test_cut_through_ends_the_strategy_successfully(strategy):
    h = _running(strategy)
    h.robot.tool_position_m = np.array([0.5, 0.0, BOARD_Z_M + 0.001])
    h.robot.set_force([0.0, 0.0, 12.0])  # the board pushes the blade up
    h.tick(8)  # the signature must last the dwell time (0.15 s = 15 ticks)
    h.assert_status(SKILLS[strategy], "RUNNING")
    h.tick(7)
    h.assert_status(SKILLS[strategy], "RUNNING")
    h.tick()  # the 16th tick on the board: 0.15 s since the first
    h.assert_status(SKILLS[strategy], "INVALID")  # halted by the monitor's verdict
    assert h.assert_event("monitor", verdict="succeed")["reason"].startswith("cut through: blade 1.0 mm")
    assert h.attempts()[-1] == {**h.attempts()[-1], "strategy": strategy, "status": "SUCCESS"}
    assert h.status().name == "SUCCESS"  # the scripted lift succeeds in the same tick
    h.assert_status("lift", "SUCCESS")


def test_blade_held_up_in_the_material_is_not_through():
    h = _running("slice")
    h.robot.tool_position_m = np.array([0.5, 0.0, BOARD_Z_M + 0.02])  # 2 cm above the board
    h.robot.set_force([0.0, 0.0, 15.0])
    h.tick(30)
    h.assert_status(SKILLS["slice"], "RUNNING")
    assert not h.events("monitor")


def test_board_height_without_force_is_not_through():
    h = _running("saw")
    h.robot.tool_position_m = np.array([0.5, 0.0, BOARD_Z_M])
    h.robot.set_force([0.0, 0.0, 1.0])
    h.tick(30)
    h.assert_status(SKILLS["saw"], "RUNNING")
