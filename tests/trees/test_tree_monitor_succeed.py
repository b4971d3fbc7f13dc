"""Example: a monitor succeeds when a blackboard condition holds, halting the running child."""

from pathlib import Path

import fake_skills  # noqa: F401

from executive.testing import Harness

TREE = Path(__file__).with_name("monitor_succeed.yaml")


def test_succeeds_when_depth_reached():
    h = Harness(TREE)
    h.set("cut", {"depth_m": 0.01, "through": False})
    h.tick(2)
    h.assert_status("cut_until_through", "RUNNING")
    assert h.tick(inputs={"cut": {"depth_m": 0.031, "through": False}}).name == "SUCCESS"
    h.assert_status("cut_until_through/fake_cut", "INVALID")
    h.assert_event("monitor", verdict="succeed", reason="cut.depth_m = 0.031 >= 0.03")
    assert h.robot.controller.holds == 1


def test_missing_input_keeps_running():
    h = Harness(TREE)
    h.tick(3)
    h.assert_status("cut_until_through", "RUNNING")
    h.assert_tick_count("fake_cut", 3)
