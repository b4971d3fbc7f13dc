"""The approach skill on the simulated Panda (real physics), and the shipped reach tree end to end."""

import json
from pathlib import Path

import numpy as np
import pytest
from blackboard_double import DictBlackboard

from sim.session import open_session
from skills.base import SkillContext, Status, get_skill
from skills.motion.approach import Approach
from skills.motion.minimum_jerk import minimum_jerk

REPO = Path(__file__).resolve().parents[2]
DOWN = [0.0, 1.0, 0.0, 0.0]  # tool z pointing down, tool x along base x


def _params(**values):
    p = {prm.name: prm.default for prm in Approach.params}
    p.update(values)
    return p


def _run(session, skill, max_s=15.0, tick_s=0.01):
    skill.initialise()
    status = Status.RUNNING
    while status == Status.RUNNING and session.robot.now_s() < max_s:
        status = skill.update()
        if status == Status.RUNNING:
            session.robot.advance(tick_s)
    skill.terminate(status)
    return status


def test_minimum_jerk_profile():
    assert minimum_jerk(0.0) == (0.0, 0.0, 0.0)
    assert minimum_jerk(1.0)[0] == pytest.approx(1.0) and minimum_jerk(1.0)[1] == pytest.approx(0.0)
    assert minimum_jerk(0.5) == (pytest.approx(0.5), pytest.approx(1.875), pytest.approx(0.0))
    assert get_skill("approach") is Approach


def test_approach_reaches_target_with_offset_and_orientation():
    session = open_session("cutting_board")
    ctx = SkillContext(clock=session.robot, blackboard=DictBlackboard(), robot=session.robot)
    target = np.array([0.55, 0.08, 0.10])
    quat = [0.0, 0.9238795, 0.3826834, 0.0]  # 45 deg yaw of the knife
    skill = Approach(ctx, _params(to={"position_m": target}, offset=[0.0, 0.0, 0.05], orientation=quat))
    assert _run(session, skill) == Status.SUCCESS, skill.reason
    state = session.robot.state()
    np.testing.assert_allclose(state.tool_position_m, target + [0.0, 0.0, 0.05], atol=3e-3)
    assert abs(abs(np.dot(state.tool_orientation_wxyz, quat)) - 1.0) < 1e-3
    ts = session.robot.timeseries()
    assert np.sqrt(np.mean(np.sum((ts["x"] - ts["x_d"]) ** 2, axis=1))) < 2e-3  # tracked closely
    session.close()


def test_offset_along_a_direction_is_given_in_that_horizontal_frame():
    session = open_session("cutting_board")
    ctx = SkillContext(clock=session.robot, blackboard=DictBlackboard(), robot=session.robot)
    target = np.array([0.5, 0.0, 0.15])
    along = [0.0, -1.0, 0.3]  # its horizontal part, -y, is the frame's x (its z component is dropped)
    skill = Approach(ctx, _params(to=list(target), offset=[0.05, 0.02, 0.03], offset_along=along,
                                  orientation=DOWN))
    assert _run(session, skill) == Status.SUCCESS, skill.reason
    # frame: x = (0, -1, 0), z up, y = z x x = (1, 0, 0): 5 cm along -y, 2 cm along +x, 3 cm up
    np.testing.assert_allclose(session.robot.state().tool_position_m, target + [0.02, -0.05, 0.03], atol=3e-3)
    vertical = Approach(ctx, _params(to=list(target), offset_along=[0.0, 0.0, 1.0]))
    assert _run(session, vertical) == Status.FAILURE and "no horizontal component" in vertical.reason
    session.close()


def test_unreachable_target_fails_with_a_reason_before_moving():
    session = open_session("cutting_board")
    ctx = SkillContext(clock=session.robot, blackboard=DictBlackboard(), robot=session.robot)
    skill = Approach(ctx, _params(to=[1.5, 0.0, 0.3], orientation=DOWN))
    assert _run(session, skill) == Status.FAILURE
    assert "outside the reachable workspace" in skill.reason
    assert session.robot.now_s() == 0.0


def test_blocked_target_times_out_with_the_remaining_error():
    session = open_session("cutting_board")
    ctx = SkillContext(clock=session.robot, blackboard=DictBlackboard(), robot=session.robot)
    top = session.scene.info["board.top_center_m"]
    # 3 cm into the board: reachable for the arm, but the board stops the knife
    skill = Approach(ctx, _params(to=list(top - [0.0, 0.0, 0.03]), orientation=DOWN, timeout_s=5.0))
    assert _run(session, skill) == Status.FAILURE
    assert "did not settle" in skill.reason and "position error" in skill.reason
    assert session.ground_truth()["contact_force_max_N"] > 5.0
    session.close()


def test_bad_target_value_is_a_failure_with_a_reason():
    session = open_session("table")
    ctx = SkillContext(clock=session.robot, blackboard=DictBlackboard(), robot=session.robot)
    skill = Approach(ctx, _params(to={"centre": [0, 0, 0]}))
    assert _run(session, skill) == Status.FAILURE
    assert "position_m" in skill.reason
    session.close()


@pytest.mark.slow
def test_reach_tree_runs_end_to_end(tmp_path):
    from executive.cli import main

    out = tmp_path / "reach"
    assert main(["run", str(REPO / "trees" / "reach.yaml"), "--out", str(out), "--quiet"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "SUCCESS"
    assert report["metrics"]["tracking_rms_m"] < 2e-3
    ts = np.load(out / "timeseries.npz")
    np.testing.assert_allclose(ts["x"][-1], [0.5, 0.0, 0.3], atol=3e-3)


BLACKBOARD_TREE = """
name: approach_from_blackboard
scene: cutting_board
controller: {mode: cartesian}
max_time_s: 15
blackboard: {target: {cut_point: [0.52, 0.05, 0.03]}}
root:
  sequence:
    children:
      - approach: {to: target.cut_point, offset: [0.0, 0.0, 0.06], orientation: [0.0, 1.0, 0.0, 0.0]}
"""


@pytest.mark.slow
def test_approach_reads_its_target_from_the_blackboard_in_a_tree(tmp_path):
    from executive.cli import main

    tree = tmp_path / "approach_bb.yaml"
    tree.write_text(BLACKBOARD_TREE)
    out = tmp_path / "run"
    assert main(["run", str(tree), "--out", str(out), "--quiet"]) == 0
    ts = np.load(out / "timeseries.npz")
    np.testing.assert_allclose(ts["x"][-1], [0.52, 0.05, 0.09], atol=3e-3)
