"""trees/layup.yaml tick by tick: reachability, the layup under the force monitor, the coverage check."""

from __future__ import annotations

from pathlib import Path

from executive.testing import Harness

TREE = Path(__file__).resolve().parents[2] / "trees" / "layup.yaml"


def test_a_covered_plate_succeeds():
    h = Harness(TREE, object_name="small_plate", scripts={"reachable": "S", "watch/layup": "RRS"})
    h.tick(2)
    h.assert_status("watch/layup", "RUNNING")
    h.set("layup", {"coverage_estimate": 0.995})
    h.tick()
    h.tick()
    h.assert_status("covered", "SUCCESS")
    h.assert_status("/sequence", "SUCCESS")


def test_too_much_force_aborts_the_layup():
    h = Harness(TREE, object_name="inclined_plate", scripts={"reachable": "S", "watch/layup": "R"})
    h.tick(3)
    h.robot.set_force([0.0, 0.0, 70.0])
    h.tick()
    h.assert_status("watch", "FAILURE")
    h.assert_event("monitor", verdict="abort", condition="force_above params.force_limit_N")


def test_an_unreachable_plate_stops_before_anything_moves():
    h = Harness(TREE, object_name="big_plate", scripts={"reachable": "F", "watch/layup": "S"})
    h.tick()
    h.assert_status("/sequence", "FAILURE")
    assert h.tick_count("watch/layup") == 0
