"""`scalpel_cut`: play the behaviour prior of paper 002 from the entry point: desired position,
velocity and force per tick (the force with its per-axis bounds, min/max of the prior's F_d).

RUNNING while the prior's progress is below 1; then SUCCESS if the blade held at least
`depth_fraction` of `depth_m` below the entry point (observed from the tool position: the median
depth over the ticks where the prior's own depth is at least that much), FAILURE ("depth not
reached: ...") otherwise. On halt the controller holds.
"""

from __future__ import annotations

import numpy as np

from skills.base import Param, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.scalpel.prior import MATERIALS, BehaviourPrior


@register_skill
class ScalpelCut(Skill):
    name = "scalpel_cut"
    doc = ("Paper 002: a straight scalpel cut playing the GMR behaviour prior (time, material) -> desired "
           "position, velocity and force; SUCCESS when the prior ends with the depth reached.")
    params = (
        Param("model", "model", default="scalpel/prior", doc="the behaviour prior (GMR)"),
        Param("material", "str", choices=MATERIALS, ref=True, doc="sheet material, the prior's input M"),
        Param("entry", "vec3", unit="m", ref=True, doc="entry point on the sheet surface (base frame)"),
        Param("depth_m", "float", unit="m", min=0.0, max=0.05, ref=True, doc="depth the cut must reach"),
        Param("depth_fraction", "float", default=0.9, min=0.0, max=1.0,
              doc="fraction of depth_m the blade must reach below the entry point"),
        Param("stiffness_N_m", "float", default=2000.0, unit="N/m", min=1.0, max=10000.0,
              doc="translational stiffness of the reference (modes that apply the reference's)"),
        Param("stiffness_rot_Nm_rad", "float", default=50.0, unit="N m/rad", min=0.1, max=500.0,
              doc="rotational stiffness holding the scalpel's orientation"),
    )
    reference_fields = ("desired_force_N",)

    def initialise(self) -> None:
        self.reason = ""
        self.prior = BehaviourPrior(self.ctx.models(self.p["model"]), self.p["material"])
        self.duration_s = self.prior.duration_s()
        self.F_min, self.F_max = self.prior.force_bounds_N(self.duration_s)
        state = self.ctx.robot.state()
        self.entry = np.asarray(self.p["entry"], dtype=float)
        self.orientation = np.asarray(state.tool_orientation_wxyz, dtype=float).copy()
        self.t0 = self.ctx.clock.now_s()
        self.depths_m: list[float] = []
        K = self.p["stiffness_N_m"]
        self.K_t, self.K_r = np.eye(3) * K, np.eye(3) * self.p["stiffness_rot_Nm_rad"]

    def update(self) -> Status:
        t = self.ctx.clock.now_s() - self.t0
        state = self.ctx.robot.state()
        needed = self.p["depth_fraction"] * self.p["depth_m"]
        if t >= self.duration_s:
            depth = float(np.median(self.depths_m)) if self.depths_m else 0.0
            if depth < needed:
                self.reason = (f"depth not reached: the blade held {1e3 * depth:.2f} mm below the entry "
                               f"point (median while the prior cut), {1e3 * needed:.2f} mm needed")
                return Status.FAILURE
            return Status.SUCCESS
        sample = self.prior.at(t)
        if -sample.position_m[2] >= needed:
            self.depths_m.append(float(self.entry[2] - state.tool_position_m[2]))
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=self.entry + sample.position_m,
            orientation_wxyz=self.orientation,
            linear_velocity_m_s=sample.velocity_m_s,
            stiffness_translational_N_m=self.K_t,
            stiffness_rotational_Nm_rad=self.K_r,
            desired_force_N=sample.force_N,
            force_min_N=self.F_min,
            force_max_N=self.F_max,
        ))
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.ctx.controller is not None:
            self.ctx.controller.hold()
