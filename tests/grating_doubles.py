"""Test doubles for the grating skills' tick tests: a robot that follows references ideally.

`FollowingRobot` puts the tool at the latest reference position each tick; along the located
surface's normal it stops `held_m` above the surface, and a reference carrying a desired force makes the
surface push back with exactly that force (ideal force control). `stuck_along` freezes the tool's
motion along a base-frame direction (a pass caught on the blades); `broken` takes the held end away
(nothing stops the tool above the surface and nothing pushes back). No physics.
"""

from __future__ import annotations

import numpy as np

from executive.clock import ManualClock
from executive.testing import ScriptedController
from skills.control.backend import RobotBackend, RobotState

SURFACE_STIFFNESS_N_M = 3000.0


class FollowingRobot(RobotBackend):
    dt_s = 0.001

    def __init__(self, surface_R=None, surface_d=None, start=(0.5, 0.0, 0.3),
                 held_m: float = 0.1) -> None:
        self.held_m = held_m  # the tool stops this far above the surface (the held vegetable's length)
        self.clock = ManualClock()
        self._controller = ScriptedController("amp")
        self.R = np.eye(3) if surface_R is None else np.asarray(surface_R, float)
        self.d = np.zeros(3) if surface_d is None else np.asarray(surface_d, float)
        self.tool_position_m = np.asarray(start, float).copy()
        self.tool_orientation_wxyz = np.array([0.0, 1.0, 0.0, 0.0])
        self.force = np.zeros(3)
        self.stuck_along: np.ndarray | None = None
        self.broken = False

    @property
    def controller(self) -> ScriptedController:
        return self._controller

    def state(self) -> RobotState:
        return RobotState(self.clock.now_s(), np.zeros(7), np.zeros(7), np.zeros(7),
                          self.tool_position_m.copy(), self.tool_orientation_wxyz.copy(), np.zeros(6),
                          np.concatenate([self.force, np.zeros(3)]))

    def now_s(self) -> float:
        return self.clock.now_s()

    def advance(self, duration_s: float) -> None:
        self.clock.advance(duration_s)
        refs = self._controller.references
        if not refs:
            return
        ref = refs[-1]
        target = np.asarray(ref.position_m, float)
        self.tool_orientation_wxyz = np.asarray(ref.orientation_wxyz, float)
        local = (target - self.d) @ self.R
        F = getattr(ref, "desired_force_N", None)
        pressing = F is not None and np.linalg.norm(F) > 1e-9
        depth = self.held_m - local[2]  # how far a position reference reaches below the surface
        if self.broken:
            pressing, depth = False, -1.0  # the end is gone: the reference is reached, nothing pushes
        elif pressing or depth >= 0.0:
            local[2] = self.held_m  # the vegetable's end on the surface
        new = self.R @ local + self.d
        if self.stuck_along is not None:
            u = self.stuck_along / np.linalg.norm(self.stuck_along)
            new = new - u * ((new - self.tool_position_m) @ u)
        self.tool_position_m = new
        if pressing:
            self.force = np.asarray(F, float).copy()
        else:  # a position reference below the surface presses with the surface's stiffness
            self.force = self.R[:, 2] * SURFACE_STIFFNESS_N_M * max(depth, 0.0)

    def timeseries(self) -> dict[str, np.ndarray]:
        return {}
