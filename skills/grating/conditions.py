"""The grating task's conditions, from what the robot measures (wrist wrench, tool pose and twist)
and the grater's located frame; never from the simulator's record.

vegetable_broken  the held end gave way: over the grater's plate the measured normal force collapses
                  within a few tens of milliseconds and the surface stays away although the tool
                  does not leave it (the end that stuck out of the gripper has snapped off).
pass_stalled      caught on the blades: the arm pushes along the grater's surface with at least
                  `force_min_N` while the tool does not move along it (speed below
                  `speed_max_m_s`), for `dwell_s`, with the vegetable pressed on the surface.
"""

from __future__ import annotations

from collections import deque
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
    doc = ("The held end gave way: over the grater's plate (blackboard frame `frame`) the measured normal "
           "force fell by at least `drop_min_N` within `drop_s`, the tool did not rise more than "
           "`lift_max_m` above where it pressed hardest for `confirm_s` after (a lift or a bounce does), "
           "and then the surface does not push back (the force averaged over 50 ms is below `release_N`).")
    syntax = "vegetable_broken or {vegetable_broken: {frame: grater, drop_min_N: 15.0, confirm_s: 0.2}}"
    params = (
        Param("frame", "read", default="grater", doc="blackboard key of the grater's frame (locate)"),
        Param("drop_min_N", "float", default=15.0, unit="N", min=0.5, max=150.0,
              doc="fall of the normal force within drop_s that can be a break (below the softest "
                  "vegetable's break force)"),
        Param("release_N", "float", default=1.0, unit="N", min=0.1, max=50.0,
              doc="normal force (50 ms mean) below which nothing pushes back"),
        Param("drop_s", "float", default=0.03, unit="s", min=0.001, max=1.0,
              doc="how fast the force falls at a break"),
        Param("confirm_s", "float", default=0.2, unit="s", min=0.0, max=5.0,
              doc="how long the tool must stay at the surface after the fall"),
        Param("lift_max_m", "float", default=0.0005, unit="m", min=0.0, max=0.1,
              doc="moving away from the surface by more than this is a lift or a bounce (after a break the "
                  "arm, unloaded, moves towards the surface)"),
        Param("plate_x_m", "floats", default=[-0.09, 0.15], unit="m",
              doc="the plate's extent along the pass (grater x, from the frame's origin)"),
        Param("plate_half_width_m", "float", default=0.045, unit="m", min=0.0, max=0.5,
              doc="the plate's half width (grater y)"),
    )
    shorthand = "frame"
    bare = True

    def __init__(self, frame: str = "grater", drop_min_N: float = 15.0, release_N: float = 1.0,
                 drop_s: float = 0.03, confirm_s: float = 0.2, lift_max_m: float = 0.0005,
                 plate_x_m: list | tuple = (-0.09, 0.15), plate_half_width_m: float = 0.045) -> None:
        self.frame, self.drop_min_N, self.release_N = frame, drop_min_N, release_N
        self.drop_s, self.confirm_s, self.lift_max_m = drop_s, confirm_s, lift_max_m
        self.plate_x_m = (float(plate_x_m[0]), float(plate_x_m[1]))
        self.plate_half_width_m = plate_half_width_m
        self.reset()

    @property
    def keeps_state(self) -> bool:
        return True

    def reset(self) -> None:
        self._recent: deque[tuple[float, float, float]] = deque()  # (t, normal force, height), drop_s
        self._after: deque[tuple[float, float]] = deque()  # (t, normal force) since the fall, MEAN_S
        self._gave_way: tuple[float, float, float] | None = None  # (t, height at the peak, peak force)

    MEAN_S = 0.05
    """The force that counts as the surface pushing back again is averaged over this long: the
    wrist's reading rings for a few tens of milliseconds with the tool's own inertia after an impact."""

    def holds(self, ctx: Any) -> bool:
        R, d = frame_from_record(ctx.blackboard.get(self.frame), f"{self.kind}: {self.frame}")
        st = _state(ctx, self.kind)
        x, y, height = (R.T @ (np.asarray(st.tool_position_m) - d)).tolist()
        normal = float(R[:, 2] @ np.asarray(st.wrench_external[:3], dtype=float))
        t = float(st.t_s)
        recent = self._recent
        while recent and recent[0][0] < t - self.drop_s - 1e-9:
            recent.popleft()
        peak = max(recent, key=lambda sample: sample[1], default=(t, normal, height))
        recent.append((t, normal, height))
        if self._gave_way is not None:
            t0, h_peak, _ = self._gave_way
            after = self._after
            after.append((t, normal))
            while after[0][0] < t - self.MEAN_S - 1e-9:
                after.popleft()
            if height - h_peak > self.lift_max_m:
                self._gave_way = None  # the tool left the surface: a lift or a bounce
            elif t - t0 >= self.confirm_s - 1e-9:
                if sum(f for _, f in after) / len(after) < self.release_N:
                    return True
                self._gave_way = None  # the surface pushes back: a drop of the press, not a break
            return False
        over = self.plate_x_m[0] <= x <= self.plate_x_m[1] and abs(y) <= self.plate_half_width_m
        if over and peak[1] - normal >= self.drop_min_N:
            self._gave_way = (t, peak[2], peak[1])
            self._after = deque([(t, normal)])
            return self.confirm_s <= 0.0 and normal < self.release_N
        return False

    def reason(self, ctx: Any) -> str:
        t0, _, before = self._gave_way or (float("nan"),) * 3
        return (f"the vegetable gave way at t = {t0:.2f} s: the normal force fell from {before:.1f} N "
                f"by more than {self.drop_min_N:g} N within {1000 * self.drop_s:.0f} ms, the tool did "
                f"not move away from the surface and {self.confirm_s:g} s later nothing pushes back "
                f"(below {self.release_N:g} N)")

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
