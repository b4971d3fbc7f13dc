"""Example: testing a shipped tree (trees/reach.yaml) with its skill leaves replaced by scripts."""

from pathlib import Path

import pytest

from executive.testing import Harness

REACH = Path(__file__).resolve().parents[2] / "trees" / "reach.yaml"
pytestmark = pytest.mark.skipif(not REACH.exists(), reason="trees/reach.yaml not present")


def test_reach_visits_the_poses_in_order():
    h = Harness(REACH, scripts={"reach_over_board/*": "RS"})  # every approach: one tick RUNNING, then SUCCESS
    h.tick()
    h.assert_status("above_board", "RUNNING")
    h.assert_status("left_front", "INVALID")
    h.tick()
    h.assert_status("above_board", "SUCCESS")
    h.assert_status("left_front", "RUNNING")  # the sequence moved on in the same tick
    assert h.run().name == "SUCCESS"
    assert [h.node(name).ticks for name in ("above_board", "left_front", "home")] == [2, 2, 2]


def test_a_failed_approach_stops_the_sequence():
    h = Harness(REACH, scripts={"right_front": "F", "reach_over_board/*": "S"})
    assert h.run().name == "FAILURE"
    h.assert_status("right_front", "FAILURE")
    h.assert_tick_count("right_back", 0)
