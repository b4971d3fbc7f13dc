"""Example: a monitor aborts its child when the contact force crosses a threshold."""

from pathlib import Path

import fake_skills
import numpy as np

from executive.testing import Harness

TREE = Path(__file__).with_name("monitor_force.yaml")


def test_force_above_limit_aborts_and_halts_the_cut():
    fake_skills.FakeCut.log.clear()
    h = Harness(TREE)
    h.robot.set_force([0.0, 0.0, -20.0])
    h.tick(3)
    h.assert_status("guarded_cut/fake_cut", "RUNNING")
    holds_before = h.robot.controller.holds

    h.robot.set_force([0.0, 30.0, -65.0])  # |F| = 71.6 N > 60 N
    h.tick()
    h.assert_status("guarded_cut", "FAILURE")
    h.assert_status("guarded_cut/fake_cut", "INVALID")  # halted, not finished
    h.assert_status("sequence", "FAILURE")
    h.assert_tick_count("after", 0)  # nothing else started
    event = h.assert_event("monitor", verdict="abort")
    assert event["reason"] == "force (norm) 71.6 N > 60 N"
    assert fake_skills.FakeCut.log == ["initialise", "terminate:INVALID"]
    assert h.robot.controller.holds == holds_before + 2  # the halted skill's hold, then the monitor's


def test_leaving_the_workspace_aborts():
    h = Harness(TREE)
    h.tick()
    h.robot.tool_position_m = np.array([0.9, 0.0, 0.3])
    h.tick()
    h.assert_status("guarded_cut", "FAILURE")
    assert "outside" in h.assert_event("monitor", verdict="abort")["reason"]


def test_object_file_lowers_the_limit():
    h = Harness(TREE, object_name="fragile")
    h.robot.set_force([0.0, 0.0, 30.0])
    h.tick()
    h.assert_status("guarded_cut", "FAILURE")  # fragile.yaml sets force_limit_N: 25
