"""Tick tests of the `reach` and `grate` skills on models fitted to synthetic demonstrations, with a
robot double that follows the references ideally (no physics)."""

from __future__ import annotations

import numpy as np
import pytest
from grating_doubles import FollowingRobot
from grating_synthetic import BOTTOM_X, TOP_X, demonstrations

from executive.loader import load_tree
from executive.testing import Harness
from skills.learning.io import save_model
from skills.learning.segmentation import DemoData, segment
from skills.learning.state_models import fit_state_models
from skills.model_store import model_store

FRAME = {"rotation": np.eye(3).tolist(), "translation": [0.5, 0.0, 0.1]}


@pytest.fixture(scope="module")
def models_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("grating_models")
    demos = demonstrations(1, 3, paused=False)
    data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}) for d in demos]
    fitted = fit_state_models(data, [d.q for d in demos], segment(data), 0.01)
    save_model(fitted[0].models["ds"], folder / "test_reach.npz")
    for part in ("stroke", "force", "lambda"):
        save_model(fitted[1].models[part], folder / f"test_grate_{part}.npz")
    return folder


@pytest.fixture
def store(models_dir):
    store = model_store()
    store.search_first([models_dir])
    yield store
    store.search_first([])


def _tree(tmp_path, node: str):
    path = tmp_path / "t.yaml"
    path.write_text(f"""name: t
blackboard:
  grater: {FRAME}
  grating: {{passes: 0, height_m: 1.0, force_mean_N: 0.0}}
root:
  {node}
""")
    return load_tree(path)


def _harness(tmp_path, store, node, robot):
    return Harness(_tree(tmp_path, node), robot=robot, models=store.load)


def test_reach_arrives_at_the_attractor_in_the_located_frame(tmp_path, store):
    robot = FollowingRobot(start=(0.3, 0.2, 0.45))
    h = _harness(tmp_path, store, "reach: {model: grating/test_reach, frame: grater}", robot)
    h.run(3000)
    h.assert_status("", "SUCCESS")
    attractor = store.load("grating/test_reach").attractor + np.array(FRAME["translation"])
    assert np.linalg.norm(robot.tool_position_m - attractor) < 0.005
    assert h.ticks < 1500  # within 15 s of run time


def test_grate_one_pass_presses_strokes_and_counts(tmp_path, store):
    top = np.array([TOP_X, 0.0, 0.12]) + FRAME["translation"]
    robot = FollowingRobot(surface_d=np.array(FRAME["translation"]), start=top)
    h = _harness(tmp_path, store, "grate: {model: grating/test_grate, frame: grater}", robot)
    forces, xs = [], []
    for _ in range(1000):
        status = h.tick()
        forces.append(robot.force[2])
        xs.append(robot.tool_position_m[0] - FRAME["translation"][0])
        if status.name != "RUNNING":
            break
    h.assert_status("", "SUCCESS")
    record = h.blackboard.get("grating")
    assert record["passes"] == 1 and abs(record["height_m"] - 0.1) < 1e-6
    assert 5.0 < max(forces) < 30.0  # the learned force, inside the band
    assert min(xs) < TOP_X + 0.01 and max(xs) > BOTTOM_X - 0.015  # the whole pass
    refs = robot.controller.references
    assert any(r.desired_force_N is not None for r in refs)


def test_grate_fails_when_the_pass_stalls(tmp_path, store):
    top = np.array([TOP_X, 0.0, 0.12]) + FRAME["translation"]
    robot = FollowingRobot(surface_d=np.array(FRAME["translation"]), start=top)
    robot.stuck_along = np.array([1.0, 0.0, 0.0])
    h = _harness(tmp_path, store, "grate: {model: grating/test_grate, frame: grater}", robot)
    h.run(1000)
    h.assert_status("", "FAILURE")
    h.assert_event("skill_failed")
    assert "stalled" in h.events("skill_failed")[0]["reason"]


def test_grate_fails_without_contact(tmp_path, store):
    robot = FollowingRobot(surface_d=np.array(FRAME["translation"]), start=(0.44, 0.0, 0.3))
    h = _harness(tmp_path, store, "grate: {model: grating/test_grate, frame: grater, contact_timeout_s: 0.5}",
                 robot)
    robot.advance = _no_contact(robot)
    h.run(500)
    h.assert_status("", "FAILURE")
    assert "no contact" in h.events("skill_failed")[0]["reason"]


def _no_contact(robot):
    follow = robot.advance

    def advance(duration_s):
        follow(duration_s)
        robot.force = np.zeros(3)  # the surface is not where it was located

    return advance


def test_a_missing_frame_is_a_failure_with_its_reason(tmp_path, store):
    path = tmp_path / "t.yaml"
    path.write_text("name: t\nblackboard: {grater: 3}\n"
                    "root:\n  reach: {model: grating/test_reach, frame: grater}\n")
    h = Harness(load_tree(path), robot=FollowingRobot(), models=store.load)
    h.tick()
    h.assert_status("", "FAILURE")
    assert "located frame" in h.events("skill_failed")[0]["reason"]


def test_a_reach_state_with_force_of_interest_is_refused_at_load(tmp_path, store):
    from executive.errors import ValidationError

    with pytest.raises(ValidationError, match="reaching state"):
        _tree(tmp_path, "reach: {model: grating/test_reach, frame: grater, "
                        "variables: [position, force, position]}")


def test_grate_variables_must_match_the_model(tmp_path, store):
    top = np.array([TOP_X, 0.0, 0.12]) + FRAME["translation"]
    robot = FollowingRobot(surface_d=np.array(FRAME["translation"]), start=top)
    node = "grate: {model: grating/test_grate, frame: grater, variables: [force, position, position]}"
    h = _harness(tmp_path, store, node, robot)
    h.tick()
    h.assert_status("", "FAILURE")
    assert "do not match" in h.events("skill_failed")[0]["reason"]
