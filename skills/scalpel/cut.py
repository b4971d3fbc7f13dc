"""`scalpel_cut`: play the behaviour prior of paper 002 from the entry point: desired position,
velocity and force per tick (the force with its per-axis bounds, min/max of the prior's F_d).

Phase. The prior is indexed by time, but under force tracking (the `qp` law tracks F_d on every
axis, as paper 002's Fig. 4 does) the feed speed is whatever the sheet's drag allows under the
desired force, not the demonstrations' speed. The prior's time tau therefore advances with the
blade: at full rate while the blade is within `lag_ok_m` of the prior's position along the cut,
slower beyond, not at all from `lag_max_m` on (phase stopping), for at most `hold_budget_s` in
all (then at full rate again, so that a stiffness that cannot feed the blade, e.g. a low constant
one, still ends). So the prior lifts out where the blade is, not 20 mm behind it.

Force only in the sheet. The desired force is sent while the blade is in the sheet (the tool below
the entry surface + `contact_margin_m`), and not before the blade has entered it nor after the cut
has ended: once the cut has been deep, the blade leaving the sheet or running ahead of the prior by
more than `lag_max_m` (nothing resists it any more) ends the force for good. There the prior's F_d
is the blend of demonstrations that were already in the air, and a force with nothing to push
against drives the tool away. Without a desired force the controller holds the prior's position
with the reference's stiffness (and critical damping).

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
        Param("lag_ok_m", "float", default=0.003, unit="m", min=0.0, max=0.1,
              doc="blade lag along the cut below which the prior's time runs at full rate"),
        Param("lag_max_m", "float", default=0.006, unit="m", min=0.001, max=0.1,
              doc="blade lag along the cut from which the prior's time stops"),
        Param("hold_budget_s", "float", default=15.0, unit="s", min=0.0, max=60.0,
              doc="longest the prior's time may fall behind the clock by phase stopping"),
        Param("contact_margin_m", "float", default=0.0, unit="m", min=0.0, max=0.01,
              doc="height above the entry surface still counted as in the sheet"),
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
        self.t_last = self.t0
        self.tau = 0.0
        """The prior's time (s): the clock's, slowed while the blade lags (module doc)."""
        self.entered = self.exited = False
        start, end = self.prior.at(0.0).position_m, self.prior.at(self.duration_s).position_m
        along = np.array([end[0] - start[0], end[1] - start[1], 0.0])
        self.cut_direction = along / max(float(np.linalg.norm(along)), 1e-9)
        self.depths_m: list[float] = []
        K = self.p["stiffness_N_m"]
        self.K_t, self.K_r = np.eye(3) * K, np.eye(3) * self.p["stiffness_rot_Nm_rad"]

    def update(self) -> Status:
        now = self.ctx.clock.now_s()
        dt, self.t_last = now - self.t_last, now
        state = self.ctx.robot.state()
        p = self.p
        tool = np.asarray(state.tool_position_m, dtype=float)
        lag = float(np.dot(self.entry + self.prior.at(self.tau).position_m - tool, self.cut_direction))
        rate = 1.0
        if (now - self.t0) - self.tau < p["hold_budget_s"] and lag > p["lag_ok_m"]:
            rate = max(0.0, (p["lag_max_m"] - lag) / max(p["lag_max_m"] - p["lag_ok_m"], 1e-9))
        self.tau += rate * dt
        t = self.tau
        needed = p["depth_fraction"] * p["depth_m"]
        if t >= self.duration_s:
            depth = float(np.median(self.depths_m)) if self.depths_m else 0.0
            if depth < needed:
                self.reason = (f"depth not reached: the blade held {1e3 * depth:.2f} mm below the entry "
                               f"point (median while the prior cut), {1e3 * needed:.2f} mm needed")
                return Status.FAILURE
            return Status.SUCCESS
        sample = self.prior.at(t)
        depth = float(self.entry[2] - tool[2])
        if -sample.position_m[2] >= needed:
            self.depths_m.append(depth)
        in_sheet = depth > -p["contact_margin_m"]
        self.entered = self.entered or in_sheet
        if self.entered and self.depths_m and max(self.depths_m) >= needed and (
                not in_sheet or lag < -p["lag_max_m"]):
            self.exited = True  # the cut is over: the blade left the sheet or runs ahead of the prior
        cutting = in_sheet and not self.exited
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=self.entry + sample.position_m,
            orientation_wxyz=self.orientation,
            linear_velocity_m_s=sample.velocity_m_s,
            stiffness_translational_N_m=self.K_t,
            stiffness_rotational_Nm_rad=self.K_r,
            desired_force_N=sample.force_N if cutting else None,
            force_min_N=self.F_min if cutting else None,
            force_max_N=self.F_max if cutting else None,
        ))
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.ctx.controller is not None:
            self.ctx.controller.hold()
