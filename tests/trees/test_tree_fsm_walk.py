"""Example: an FSM walks through its states on skill results and conditions."""

from pathlib import Path

import fake_skills  # noqa: F401

from executive.testing import Harness

TREE = Path(__file__).with_name("fsm_walk.yaml")


def test_walks_reach_press_pass_and_loops_until_enough_passes():
    h = Harness(TREE)
    h.set("grater", {"start": [0.5, 0.1, 0.2], "passes": 0})
    h.tick(3)  # reach runs 0.02 s: SUCCESS on its third tick -> press
    assert h.node("grate").state == "press"
    h.assert_event("fsm_transition", to="press", why="reach returned success")

    h.tick(2)
    h.assert_status("press", "RUNNING")
    h.robot.set_force([0, 0, 20])
    h.tick()  # the force condition halts press and enters pass
    h.assert_status("press", "INVALID")
    assert h.node("grate").state == "pass"
    h.robot.set_force([0, 0, 0])

    h.tick(2)  # pass succeeds, passes < 2 -> back to reach
    assert h.node("grate").state == "reach"
    h.set("grater", {"start": [0.5, 0.1, 0.2], "passes": 2})
    h.tick(3)
    h.robot.set_force([0, 0, 20])
    h.tick(3)  # press -> pass (1 tick), pass runs 2 ticks -> done
    h.assert_status("grate", "SUCCESS")
    assert h.node("grate").visited == ["reach", "press", "pass", "reach", "press", "pass", "done"]


def test_failure_goes_to_the_failure_state():
    h = Harness(TREE, scripts={"reach": "F"})
    h.set("grater", {"start": [0.5, 0.1, 0.2], "passes": 0})
    h.tick()
    h.assert_status("grate", "FAILURE")
    h.assert_event("fsm_transition", to="aborted", why="reach returned failure")
