"""The layup task's condition: every corner of the plate is reachable with the roller normal to it."""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.conditions.base import Condition, ConditionError, register_condition
from skills.control.rotations import wxyz_from_rotation
from skills.layup.layup import plate_from_record
from skills.params import Param


@register_condition
class PlateReachable(Condition):
    kind = "plate_reachable"
    doc = (
        "Every vertex of the plate and its centre, hover_m above the surface, has an inverse-kinematics "
        "solution within the joint limits with the roller normal to the plate (blackboard record `plate`)."
    )
    syntax = "plate_reachable or {plate_reachable: {plate: plate, hover_m: 0.01}}"
    params = (
        Param("plate", "read", default="plate", doc="blackboard key of the plate record (vertices_m)"),
        Param("hover_m", "float", default=0.01, unit="m", min=0.0, max=0.2, doc="height above the surface"),
    )
    shorthand = "plate"
    bare = True

    def __init__(self, plate: str = "plate", hover_m: float = 0.01) -> None:
        self.plate, self.hover_m = plate, hover_m
        self._unreachable: list[str] = []

    def holds(self, ctx: Any) -> bool:
        controller = None if ctx.robot is None else ctx.robot.controller
        if controller is None or not hasattr(controller, "solve_ik"):
            raise ConditionError("plate_reachable needs a robot whose controller solves inverse kinematics")
        plate = plate_from_record(ctx.blackboard.get(self.plate), f"plate_reachable: {self.plate}")
        q_wxyz = wxyz_from_rotation(plate.tool_rotation)
        corners = plate.to_base(np.c_[plate.outline_uv_m, np.zeros(4)])
        points = [*corners, plate.origin_m]
        names = ["P1", "P2", "P3", "P4", "centre"]
        self._unreachable = []
        for name, point in zip(names, points, strict=True):
            result = controller.solve_ik(point + self.hover_m * plate.rotation[:, 2], q_wxyz)
            if not result.success:
                self._unreachable.append(
                    f"{name} {np.round(point, 3).tolist()} ({result.position_error_m * 1e3:.1f} mm off)"
                )
        return not self._unreachable

    def reason(self, ctx: Any) -> str:
        return "every corner of the plate is reachable with the roller normal to it"

    def describe(self) -> str:
        return f"plate_reachable({self.plate})"
