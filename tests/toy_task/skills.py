"""The toy task's skill: sink the tool straight down from where it is, under Cartesian impedance."""

from __future__ import annotations

import numpy as np

from skills.base import Param, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference


@register_skill
class ToyPress(Skill):
    name = "toy_press"
    doc = "Test task: sink the tool straight down at speed_m_s by travel_m, then hold for hold_s."
    params = (
        Param("travel_m", "float", default=0.05, unit="m", min=0.0, max=0.2,
              doc="how far the reference sinks"),
        Param("speed_m_s", "float", default=0.05, unit="m/s", min=0.001, max=0.2, doc="sinking speed"),
        Param("hold_s", "float", default=0.5, unit="s", min=0.0, doc="hold at the end, then SUCCESS"),
        Param("stiffness_N_m", "float", default=800.0, unit="N/m", min=1.0, max=5000.0,
              doc="translational stiffness"),
    )

    def initialise(self) -> None:
        state = self.ctx.robot.state()
        self.start_m = np.asarray(state.tool_position_m, dtype=float).copy()
        self.orientation = np.asarray(state.tool_orientation_wxyz, dtype=float).copy()
        self.t0 = self.ctx.clock.now_s()

    def update(self) -> Status:
        t = self.ctx.clock.now_s() - self.t0
        duration = self.p["travel_m"] / self.p["speed_m_s"]
        sink = min(t, duration) * self.p["speed_m_s"]
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=self.start_m - np.array([0.0, 0.0, sink]),
            orientation_wxyz=self.orientation,
            linear_velocity_m_s=np.array([0.0, 0.0, -self.p["speed_m_s"] if t < duration else 0.0]),
            stiffness_translational_N_m=np.eye(3) * self.p["stiffness_N_m"],
        ))
        return Status.SUCCESS if t >= duration + self.p["hold_s"] else Status.RUNNING
