"""The grating task's conditions, from what the robot measures (wrist wrench, tool pose and twist)
and the grater's located frame; never from the simulator's record.

vegetable_broken  the TCP is over the grater's plate and nearer to its surface than a whole vegetable
                  allows: the end that stuck out of the gripper is gone (a vegetable pressed this
                  close has snapped).
pass_stalled      caught on the blades: the arm pushes along the grater's surface with at least
                  `force_min_N` while the tool does not move along it (speed below
                  `speed_max_m_s`), for `dwell_s`, with the vegetable pressed on the surface.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.conditions.base import Condition, ConditionError, register_condition
from skills.grating.frames import frame_from_record
from skills.params import Param


def _state(ctx: Any, kind: str):
    if ctx.robot is None:
        raise ConditionError(f"{kind} needs a robot")
    return ctx.robot.state()


@register_condition
class VegetableBroken(Condition):
    kind = "vegetable_broken"
    doc = ("The TCP is over the grater's plate (its projection along the surface normal inside the "
           "plate's outline, blackboard frame `frame`) and within `height_min_m` of the surface: nearer "
           "than the held vegetable's end allows, so it has broken off.")
    syntax = "vegetable_broken or {vegetable_broken: {frame: grater, height_min_m: 0.025}}"
    params = (
        Param("frame", "read", default="grater", doc="blackboard key of the grater's frame (locate)"),
        Param("height_min_m", "float", default=0.025, unit="m", min=0.0, max=0.2,
              doc="closest the TCP comes to the surface with the vegetable whole"),
        Param("plate_x_m", "floats", default=[-0.09, 0.15], unit="m",
              doc="the plate's extent along the pass (grater x, from the frame's origin)"),
        Param("plate_half_width_m", "float", default=0.045, unit="m", min=0.0, max=0.5,
              doc="the plate's half width (grater y)"),
    )
    shorthand = "frame"
    bare = True

    def __init__(self, frame: str = "grater", height_min_m: float = 0.025,
                 plate_x_m: list | tuple = (-0.09, 0.15), plate_half_width_m: float = 0.045) -> None:
        self.frame, self.height_min_m = frame, height_min_m
        self.plate_x_m = (float(plate_x_m[0]), float(plate_x_m[1]))
        self.plate_half_width_m = plate_half_width_m
        self._height = float("nan")

    def holds(self, ctx: Any) -> bool:
        R, d = frame_from_record(ctx.blackboard.get(self.frame), f"{self.kind}: {self.frame}")
        st = _state(ctx, self.kind)
        x, y, self._height = (R.T @ (np.asarray(st.tool_position_m) - d)).tolist()
        over = self.plate_x_m[0] <= x <= self.plate_x_m[1] and abs(y) <= self.plate_half_width_m
        return over and self._height < self.height_min_m

    def reason(self, ctx: Any) -> str:
        return (f"the TCP is {1000 * self._height:.1f} mm above the grater's plate (< "
                f"{1000 * self.height_min_m:.0f} mm): the vegetable's end is gone")

    def describe(self) -> str:
        return f"vegetable_broken({self.frame})"


@register_condition
class PassStalled(Condition):
    kind = "pass_stalled"
    doc = ("Caught on the blades: the measured force along the grater's surface is at least "
           "`force_min_N`, the normal force at least `press_min_N` and the tool's speed along the "
           "surface below `speed_max_m_s`, for `dwell_s`.")
    syntax = "pass_stalled or {pass_stalled: {frame: grater, dwell_s: 0.5}}"
    params = (
        Param("frame", "read", default="grater", doc="blackboard key of the grater's frame (locate)"),
        Param("force_min_N", "float", default=3.0, unit="N", min=0.0, max=100.0,
              doc="tangential force the arm pushes with"),
        Param("press_min_N", "float", default=1.0, unit="N", min=0.0, max=100.0,
              doc="normal force: the vegetable is on the surface"),
        Param("speed_max_m_s", "float", default=0.003, unit="m/s", min=0.0, max=0.5,
              doc="speed along the surface below which the tool stands still"),
        Param("dwell_s", "float", default=0.5, unit="s", min=0.0, max=10.0, doc="how long"),
    )
    shorthand = "frame"
    bare = True

    def __init__(self, frame: str = "grater", force_min_N: float = 3.0, press_min_N: float = 1.0,
                 speed_max_m_s: float = 0.003, dwell_s: float = 0.5) -> None:
        self.frame, self.force_min_N, self.press_min_N = frame, force_min_N, press_min_N
        self.speed_max_m_s, self.dwell_s = speed_max_m_s, dwell_s
        self._since: float | None = None
        self._last = (0.0, 0.0)

    @property
    def keeps_state(self) -> bool:
        return True

    def reset(self) -> None:
        self._since = None

    def holds(self, ctx: Any) -> bool:
        R, _ = frame_from_record(ctx.blackboard.get(self.frame), f"{self.kind}: {self.frame}")
        st = _state(ctx, self.kind)
        f = R.T @ np.asarray(st.wrench_external[:3], dtype=float)
        v = R.T @ np.asarray(st.tool_twist[:3], dtype=float)
        tangential, speed = float(np.hypot(f[0], f[1])), float(np.hypot(v[0], v[1]))
        self._last = (tangential, speed)
        caught = tangential >= self.force_min_N and f[2] >= self.press_min_N and speed < self.speed_max_m_s
        if not caught:
            self._since = None
            return False
        if self._since is None:
            self._since = st.t_s
        return st.t_s - self._since >= self.dwell_s - 1e-9

    def reason(self, ctx: Any) -> str:
        tangential, speed = self._last
        return (f"caught on the blades: {tangential:.1f} N along the surface at {1000 * speed:.1f} mm/s "
                f"for {self.dwell_s:g} s")

    def describe(self) -> str:
        return f"pass_stalled({self.frame})"
