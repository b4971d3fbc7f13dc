"""The `release` and `locate` skills on test doubles (fast) and in the grating scene (slow)."""

import numpy as np
import pytest
from blackboard_double import DictBlackboard

from skills.base import SkillContext, Status
from skills.motion.release import Release
from skills.sensing.locate import Locate


class ClockDouble:
    """Test double of the run clock."""

    def __init__(self):
        self.t = 0.0

    def now_s(self):
        return self.t


class ControllerDouble:
    def __init__(self):
        self.holds = 0

    def hold(self):
        self.holds += 1


class GripperRobotDouble:
    """Test double of a robot: counts `open_gripper` calls, or has no gripper."""

    def __init__(self, has_gripper=True):
        self.has_gripper, self.opened = has_gripper, 0
        self.controller = ControllerDouble()

    def open_gripper(self):
        if not self.has_gripper:
            raise NotImplementedError("this robot's tool has no gripper to open")
        self.opened += 1


def _release(robot, settle_s=0.3):
    clock = ClockDouble()
    ctx = SkillContext(clock=clock, blackboard=DictBlackboard(), robot=robot)
    return Release(ctx, {"settle_s": settle_s}), clock


def test_release_opens_the_gripper_once_holds_and_succeeds_after_settling():
    robot = GripperRobotDouble()
    skill, clock = _release(robot, settle_s=0.3)
    skill.initialise()
    assert robot.opened == 1 and robot.controller.holds == 1
    statuses = []
    for _ in range(5):
        statuses.append(skill.update())
        clock.t += 0.1
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.RUNNING, Status.SUCCESS, Status.SUCCESS]
    assert robot.opened == 1


def test_release_fails_with_a_reason_without_a_gripper():
    skill, _ = _release(GripperRobotDouble(has_gripper=False))
    skill.initialise()
    assert skill.update() == Status.FAILURE and "no gripper" in skill.reason


def test_locate_fails_with_a_reason_without_a_camera():
    bb = DictBlackboard()
    skill = Locate(SkillContext(clock=ClockDouble(), blackboard=bb, scene="grating_table"),
                   {"marker": "grater", "out": "grater", "calibration": ""})
    skill.initialise()
    assert skill.update() == Status.FAILURE and "no camera" in skill.reason
    assert bb.get("grater") is None


def test_locate_refuses_an_unknown_marker_before_the_run():
    problems = Locate.check({"marker": "teapot", "out": "x"}, {}, "grating_table")
    assert [p.param for p in problems] == ["marker"] and "grater" in problems[0].hint


@pytest.mark.slow
def test_locate_writes_the_grater_frame_seen_by_the_camera():
    from sim.session import open_session

    session = open_session("grating_table", seed=2, object_name="carrot")
    bb = DictBlackboard()
    ctx = SkillContext(clock=session.robot, blackboard=bb, robot=session.robot, camera=session.camera,
                       scene="grating_table")
    skill = Locate(ctx, {"marker": "grater", "out": "grater", "calibration": ""})
    skill.initialise()
    assert skill.update() == Status.SUCCESS
    frame = bb.get("grater")
    truth = session.scene.info["grating.layout"].grater_origin_m
    assert np.linalg.norm(np.asarray(frame["translation"]) - truth) < 0.004
    R = np.asarray(frame["rotation"])
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
    session.close()
