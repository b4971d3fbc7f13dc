"""Example: a subtree used twice; each use is an instance with its own arguments and node paths."""

from pathlib import Path

import fake_skills  # noqa: F401

from executive.testing import Harness

TREE = Path(__file__).with_name("subtree.yaml")


def test_each_use_gets_its_own_arguments():
    h = Harness(TREE)
    h.robot.set_force([0.0, 0.0, 30.0])  # above the first use's 20 N, below the default 60 N
    h.tick()
    h.assert_status("gentle", "FAILURE")
    h.assert_status("sequence", "FAILURE")
    assert h.assert_event("monitor", verdict="abort")["reason"] == "force (norm) 30.0 N > 20 N"


def test_the_second_use_runs_after_the_first():
    h = Harness(TREE, scripts={"gentle/fake_cut": "S"})
    h.tick()
    h.assert_status("gentle", "SUCCESS")
    h.assert_status("firm/fake_cut", "RUNNING")
    h.robot.set_force([0.0, 0.0, 30.0])  # below the second use's default 60 N
    h.tick(2)  # the cut's second and third ticks
    h.assert_status("firm", "SUCCESS")
