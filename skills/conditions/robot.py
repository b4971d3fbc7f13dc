"""Conditions on the robot's measured state: external force and torque at the tool, the workspace box.

They read `ctx.robot.state()` (a `skills.control.backend.RobotState`): `wrench_external` (the estimated
external wrench at the tool, base frame; through `ctx.robot.external_wrench()`, the same sample without
the rest of the state) and `tool_position_m`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from skills.conditions.base import (
    Condition,
    ConditionError,
    Threshold,
    register_condition,
    robot_state,
    robot_wrench,
)
from skills.control.limits import ROBOT_LIMITS
from skills.params import Param, ParamProblem, Ref, is_number

_AXES = {"x": 0, "y": 1, "z": 2}
MIN_THRESHOLD_N = 0.1
"""The smallest force_above threshold: a limit must be positive (0 would abort on sensor noise)."""
MIN_THRESHOLD_NM = 0.01
"""The smallest torque_above threshold."""


def workspace_box_problem(box: Any) -> str | None:
    """What is wrong with a workspace box {min: [x, y, z], max: [x, y, z]} (m), or None: both corners
    finite 3-vectors and min < max on every axis."""
    if not isinstance(box, Mapping) or "min" not in box or "max" not in box:
        return f"a workspace box is a mapping {{min: [x, y, z], max: [x, y, z]}} in m, got {_short(box)}"
    corners = []
    for name in ("min", "max"):
        corner = box[name]
        if isinstance(corner, np.ndarray):
            corner = corner.tolist()
        if not isinstance(corner, list | tuple) or len(corner) != 3 or not all(is_number(v) for v in corner):
            return f"workspace box {name} must be 3 finite numbers in m, got {_short(corner)}"
        corners.append([float(v) for v in corner])
    if any(lo >= hi for lo, hi in zip(*corners, strict=True)):
        return f"workspace box min {corners[0]} must be below max {corners[1]} on every axis"
    return None


def _corners(box: Mapping) -> tuple:
    """A box's corners as plain values, to tell whether a mapping seen before still holds them."""
    return tuple(tuple(np.asarray(box[name]).tolist()) for name in ("min", "max"))


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _ForceThreshold(Condition):
    """Base of force_above / force_below: the estimated external force at the tool vs a threshold."""

    params = (
        Param("threshold_N", "float", unit="N", min=0.0, max=ROBOT_LIMITS.force_limit_max_N, ref=True,
              doc="force threshold (at most the robot's force ceiling)"),
        Param(
            "axis",
            "str",
            default="norm",
            choices=("norm", "x", "y", "z"),
            doc="the norm of the force, or one base-frame axis",
        ),
    )
    shorthand = "threshold_N"
    compare: Callable[[float, float], bool] = operator.gt
    symbol = ">"

    def __init__(self, threshold_N: float | Ref, axis: str = "norm") -> None:
        self.threshold_N = threshold_N
        self.axis = axis

    def force_N(self, ctx: Any) -> float:
        wrench = robot_wrench(ctx, self.kind)
        # on Python floats: a monitor evaluates this every tick, and numpy's norm costs 2x more here
        values = wrench.tolist() if isinstance(wrench, np.ndarray) else [float(v) for v in wrench]
        fx, fy, fz = values[:3]
        return math.sqrt(fx * fx + fy * fy + fz * fz) if self.axis == "norm" else values[_AXES[self.axis]]

    def _threshold(self, ctx: Any) -> float:
        return self.number("threshold_N", self.threshold_N, ctx)

    def holds(self, ctx: Any) -> bool:
        return self.compare(self.force_N(ctx), self._threshold(ctx))

    def threshold(self) -> Threshold | None:
        """A fixed limit on the force (not one read from the blackboard), if the check is this class's
        (a kind that changes `holds` or `force_N` checks something else)."""
        kind = type(self)
        if (isinstance(self.threshold_N, Ref) or kind.holds is not _ForceThreshold.holds
                or kind.force_N is not _ForceThreshold.force_N
                or self.compare not in (operator.gt, operator.lt)):
            return None
        return Threshold(("force", self.axis), self.force_N, self.compare is operator.gt, self.threshold_N)

    def reason(self, ctx: Any) -> str:
        return f"force ({self.axis}) {self.force_N(ctx):.1f} N {self.symbol} {self._threshold(ctx):g} N"

    def describe(self) -> str:
        threshold = self.threshold_N.key if isinstance(self.threshold_N, Ref) else f"{self.threshold_N:g} N"
        return f"{self.kind} {threshold}" + ("" if self.axis == "norm" else f" ({self.axis})")


@register_condition
class ForceAbove(_ForceThreshold):
    kind = "force_above"
    doc = (
        "Estimated external force at the tool (robot.state().wrench_external) above a threshold in N; "
        "the norm by default, or one base-frame axis."
    )
    syntax = "{force_above: 60} or {force_above: {threshold_N: 20, axis: z}}"
    compare = operator.gt
    symbol = ">"
    params = (
        Param("threshold_N", "float", unit="N", min=MIN_THRESHOLD_N, max=ROBOT_LIMITS.force_limit_max_N,
              ref=True, doc="force limit (positive, at most the robot's force ceiling)"),
        _ForceThreshold.params[1],
    )


@register_condition
class ForceBelow(_ForceThreshold):
    kind = "force_below"
    doc = "Estimated external force at the tool below a threshold in N (norm, or one axis)."
    syntax = "{force_below: 1.0}"
    compare = operator.lt
    symbol = "<"


@register_condition
class TorqueAbove(Condition):
    kind = "torque_above"
    doc = (
        "Estimated external torque at the tool (norm of robot.state().wrench_external[3:]) above a "
        "threshold in N m (a number or a blackboard key)."
    )
    syntax = "{torque_above: 8} or {torque_above: params.torque_limit_Nm}"
    params = (Param("threshold_Nm", "float", unit="N m", min=MIN_THRESHOLD_NM,
                    max=ROBOT_LIMITS.torque_limit_max_Nm, ref=True,
                    doc="torque threshold (positive, at most the robot's torque ceiling)"),)
    shorthand = "threshold_Nm"

    def __init__(self, threshold_Nm: float | Ref) -> None:
        self.threshold_Nm = threshold_Nm

    def _threshold(self, ctx: Any) -> float:
        return self.number("threshold_Nm", self.threshold_Nm, ctx)

    def torque_Nm(self, ctx: Any) -> float:
        wrench = robot_wrench(ctx, self.kind)
        values = wrench.tolist() if isinstance(wrench, np.ndarray) else [float(v) for v in wrench]
        tx, ty, tz = values[3:6]
        return math.sqrt(tx * tx + ty * ty + tz * tz)

    def holds(self, ctx: Any) -> bool:
        return self.torque_Nm(ctx) > self._threshold(ctx)

    def threshold(self) -> Threshold | None:
        """A fixed limit on the torque (not one read from the blackboard), if the check is this class's."""
        kind = type(self)
        if isinstance(self.threshold_Nm, Ref) or kind.holds is not TorqueAbove.holds \
                or kind.torque_Nm is not TorqueAbove.torque_Nm:
            return None
        return Threshold(("torque",), self.torque_Nm, True, self.threshold_Nm)

    def reason(self, ctx: Any) -> str:
        return f"torque {self.torque_Nm(ctx):.2f} N m > {self._threshold(ctx):g} N m"

    def describe(self) -> str:
        if isinstance(self.threshold_Nm, Ref):
            return f"torque_above {self.threshold_Nm.key}"
        return f"torque_above {self.threshold_Nm:g} N m"


@register_condition
class LeftWorkspace(Condition):
    kind = "left_workspace"
    doc = (
        "The tool position is outside an axis-aligned box in the base frame: inline {min, max} in m, "
        "or the name of a blackboard key holding such a mapping."
    )
    syntax = "{left_workspace: {min: [0.3, -0.3, 0.0], max: [0.7, 0.3, 0.5]}} or {left_workspace: board}"
    params = (
        Param("box", "read", default=None, doc="blackboard key holding {min, max}",
              check=workspace_box_problem),
        Param("min", "vec3", default=None, unit="m", doc="lower corner of the box"),
        Param("max", "vec3", default=None, unit="m", doc="upper corner of the box"),
    )
    shorthand = "box"

    def __init__(
        self,
        box: str | None = None,
        min: list[float] | None = None,  # noqa: A002
        max: list[float] | None = None,
    ) -> None:  # noqa: A002
        self.box: tuple[np.ndarray, np.ndarray] | Ref = (
            Ref(box) if box is not None else (np.array(min, dtype=float), np.array(max, dtype=float))
        )
        self._checked: tuple[Any, Any, tuple[np.ndarray, np.ndarray]] | None = None
        """The blackboard box last checked, its corners then and its bounds (skips re-checking it)."""

    @classmethod
    def check(cls, values: Mapping[str, Any]) -> list[ParamProblem]:
        box, low, high = values.get("box"), values.get("min"), values.get("max")
        if box is not None:
            if low is not None or high is not None:
                return [ParamProblem("box", "give either a blackboard key or min and max, not both")]
            return []
        if low is None or high is None:
            missing = "max" if high is None and low is not None else "min"
            return [
                ParamProblem(
                    missing, f"condition 'left_workspace' is missing '{missing}'", f"write it as {cls.syntax}"
                )
            ]
        if any(lo >= hi for lo, hi in zip(low, high, strict=True)):
            return [
                ParamProblem(
                    "min", f"workspace box min {list(low)} must be below max {list(high)} on every axis"
                )
            ]
        return []

    def _bounds(self, ctx: Any) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(self.box, Ref):
            box = self.box.resolve(ctx.blackboard)
            checked = self._checked
            if checked is not None and checked[0] is box and checked[1] == _corners(box):
                return checked[2]  # the same box as at the last tick: checked then
            wrong = workspace_box_problem(box)
            if wrong:
                raise ConditionError(f"left_workspace: blackboard key '{self.box.key}': {wrong}")
            bounds = np.asarray(box["min"], dtype=float), np.asarray(box["max"], dtype=float)
            self._checked = (box, _corners(box), bounds)
            return bounds
        return self.box

    def holds(self, ctx: Any) -> bool:
        x, y, z = np.asarray(robot_state(ctx, self.kind).tool_position_m, dtype=float).tolist()
        low, high = self._bounds(ctx)
        (lx, ly, lz), (hx, hy, hz) = low.tolist(), high.tolist()
        return x < lx or y < ly or z < lz or x > hx or y > hy or z > hz

    def reason(self, ctx: Any) -> str:
        position = np.asarray(robot_state(ctx, self.kind).tool_position_m, dtype=float)
        low, high = self._bounds(ctx)
        return f"tool at {np.round(position, 3).tolist()} m is outside [{low.tolist()}, {high.tolist()}]"

    def describe(self) -> str:
        if isinstance(self.box, Ref):
            return f"left_workspace {self.box.key}"
        return f"left_workspace [{self.box[0].tolist()}, {self.box[1].tolist()}]"
