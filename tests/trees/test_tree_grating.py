"""Tick-by-tick tests of the generated grating tree (trees/grating.yaml, written by `hybridtree
segment`): every state and transition, a break, a stall, and a person's edit of the pass count.

The learned skills run for real on a robot double that follows their references (no physics);
locate and release are scripted (they need a camera and a gripper), and the frames they would write
are set as inputs."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from grating_doubles import FollowingRobot

from executive.loader import load_tree
from executive.testing import Harness
from skills.model_store import model_store

TREE = Path(__file__).resolve().parents[2] / "trees" / "grating.yaml"
GRATER = {"rotation": np.eye(3).tolist(), "translation": [0.55, -0.1, 0.1]}
BOWL = {"rotation": np.eye(3).tolist(), "translation": [0.45, 0.3, 0.08]}
SCRIPTS = {"locate_grater": "S", "locate_bowl": "S", "release": "S"}


def _harness(tree=TREE, robot=None, scripts=SCRIPTS):
    doc = load_tree(tree) if not hasattr(tree, "root") else tree
    robot = robot or FollowingRobot(surface_d=np.array(GRATER["translation"]), start=(0.4, 0.0, 0.4),
                                    held_m=0.06)
    h = Harness(doc, robot=robot, scripts=scripts, models=model_store().load)
    h.set("grater", GRATER)
    h.set("bowl", BOWL)
    return h, robot


def _states(h) -> list[str]:
    return h.node("grating").visited


def test_the_tree_has_the_segmented_states_with_their_frames_and_variables():
    doc = load_tree(TREE)
    fsm = next(n for n in doc.nodes() if n.type == "fsm")
    states = fsm.values["states"]
    do = {name: s.node for name, s in states.items() if s.node is not None}
    assert list(do) == ["reach_grater", "grate", "reach_bowl", "release"]
    frames = [do[k].values["frame"] for k in ("reach_grater", "grate", "reach_bowl")]
    assert frames == ["grater", "grater", "bowl"]
    assert do["grate"].values["variables"] == ["position", "position", "force"]
    assert do["reach_grater"].values["variables"] == ["position"] * 3
    assert do["reach_bowl"].values["variables"] == ["position"] * 3


def test_walks_every_state_and_transition_to_done():
    h, robot = _harness()
    status = h.run(8000)
    assert status.name == "SUCCESS", h.render()
    visited = _states(h)
    assert visited == ["reach_grater"] + ["grate"] * 5 + ["reach_bowl", "release", "done"]
    h.assert_event("fsm_transition", to="grate", why="reach_grater returned success")
    h.assert_event("fsm_transition", to="reach_bowl", why="grate returned success")
    h.assert_event("fsm_transition", to="done", why="release returned success")
    assert h.blackboard.get("grating")["passes"] == 5
    bowl_attractor = model_store().load("grating/reach_bowl").attractor + BOWL["translation"]
    assert np.linalg.norm(robot.tool_position_m - bowl_attractor) < 0.01


def test_the_height_end_condition_ends_grating_early():
    h, robot = _harness()
    robot.held_m = 0.03  # the vegetable is nearly used up: the tool ends a pass 3 cm above the blades
    h.run(8000)
    assert _states(h)[:3] == ["reach_grater", "grate", "reach_bowl"]
    assert h.blackboard.get("grating")["passes"] == 1


def test_a_break_aborts_the_fsm():
    h, robot = _harness()
    for _ in range(3000):
        h.tick()
        if h.node("grating").state == "grate" and np.linalg.norm(robot.force) > 15.0:
            break  # pressing on the blades
    assert h.node("grating").state == "grate"
    robot.broken = True  # the end snaps off: the force is gone, the tool stays at the surface
    h.tick(19)
    h.assert_status("", "RUNNING")  # not yet: a bounce would bring the force back within 0.2 s
    h.tick(3)
    h.assert_status("", "FAILURE")
    h.assert_event("monitor", verdict="abort", condition="vegetable_broken(grater)")


def test_a_stalled_pass_goes_to_the_failure_state():
    h, robot = _harness()
    for _ in range(3000):
        h.tick()
        if h.node("grating").state == "grate":
            break
    robot.stuck_along = np.array([1.0, 0.0, 0.0])  # caught on the blades along the pass
    status = h.run(3000)
    assert status.name == "FAILURE"
    assert _states(h)[-1] == "failed"
    assert "stalled" in h.events("skill_failed")[-1]["reason"]


def test_editing_the_pass_count_changes_the_run(tmp_path):
    """A person changes `passes: 5` to 3 in the generated YAML: the run grates three times."""
    text = TREE.read_text()
    assert re.search(r"^  passes: 5$", text, re.M)
    edited = tmp_path / "grating.yaml"
    edited.write_text(re.sub(r"^  passes: 5$", "  passes: 3", text, flags=re.M))
    (tmp_path / "objects").symlink_to(TREE.parent / "objects")
    h, _ = _harness(edited)
    h.run(8000)
    h.assert_status("", "SUCCESS")
    assert _states(h).count("grate") == 3
    assert h.blackboard.get("grating")["passes"] == 3


@pytest.mark.parametrize("edit", ["force_max_N: 25.0", "stiffness_N_m: 1500.0"])
def test_the_documented_edits_are_in_the_file(edit):
    assert edit in TREE.read_text()


def test_a_pass_without_bite_ends_grating():
    """The force end condition: a pass whose mean normal force stays below force_min_N."""
    h, robot = _harness(scripts={**SCRIPTS, "grate": "S"})
    for _ in range(3000):
        h.tick()
        if h.node("grating").state == "grate":
            break
    h.set("grating", {"passes": 1, "height_m": 0.1, "force_mean_N": 0.5})
    h.tick(2)
    assert _states(h)[-1] == "reach_bowl"
    h.assert_event("fsm_transition", to="reach_bowl", why="grate returned success")
