"""The `release` skill: open the gripper so what it holds drops, holding the arm still meanwhile.

On its first tick it asks the robot to open its gripper (`RobotBackend.open_gripper`) and holds the
current pose; SUCCESS once `settle_s` has passed (the fingers are open and the object has left
them). FAILURE with a reason when the robot has no gripper.
"""

from __future__ import annotations

from skills.base import Param, Skill, Status, register_skill


@register_skill
class Release(Skill):
    name = "release"
    doc = "Open the gripper (the held object drops); SUCCESS once it is open."
    params = (Param("settle_s", "float", default=0.3, unit="s", min=0.0, max=5.0,
                    doc="time the fingers take to open"),)

    def initialise(self) -> None:
        self._start_s: float | None = None
        self._failed = False
        robot = self.ctx.robot
        if robot is None:
            self.reason, self._failed = "no robot in this run", True
            return
        try:
            robot.open_gripper()
        except NotImplementedError as exc:
            self.reason, self._failed = str(exc), True
            return
        robot.controller.hold()
        self._start_s = self.ctx.clock.now_s()

    def update(self) -> Status:
        if self._failed:
            return Status.FAILURE
        if self.ctx.clock.now_s() - self._start_s >= float(self.p.get("settle_s", 0.3)) - 1e-9:
            return Status.SUCCESS
        return Status.RUNNING
