"""The `grate` skill: one grating pass played from the grating state's learned models (paper 003
Table I, contact state; Alg. 2; the law of Eq. 7).

Models (`model: grating/grate` stands for three files): `_stroke` (the pass's attractors top and
bottom, durations, lift, orientation in contact), `_force` (F = f(x) on the force axes) and
`_lambda` (lambda = f(x) on every axis), all in the coordinates of the located `frame`.
One activation is one pass:

  approach position control on every axis: at the top attractor on the non-force axes, moving
           towards the surface along the force axes at `approach_speed_m_s`, until the measured
           normal force reaches `contact_N` (no impact: a force-controlled axis in free space
           would accelerate the tool into the blades)
  press    the desired force ramps up from the contact force to the force model's value while the
           approach's last reference keeps pressing; until the measured normal force reaches
           `contact_fraction` of it. From the stroke on, the force axes carry no position term
           (their reference follows the measured tool)
  stroke   the position reference moves from top to bottom along a minimum-jerk profile over the
           demonstrated duration; the desired force is the force model's at the measured position,
           clipped to the band [force_min_N, force_max_N]; lambda from the lambda model
  lift     force off, back up by the demonstrated lift (position on every axis)
  return   to the top, lifted (position on every axis); then SUCCESS

Writes the record `out` ({passes, height_m, force_mean_N}) at the end of each stroke: passes counts
the strokes completed since the record was reset, height_m is the tool's coordinate along the force
axis (its height above the located surface) at the end of that stroke, so the fsm's transitions
can end grating on the pass count or on the height (the vegetable used up).

Under a replaying mode (`pos`, `imp`) the skill follows the recorded segment `demonstration` /
`samples` (all its passes) mapped into the located frame, and counts the stroke model's passes.

FAILURE: no contact during press within `contact_timeout_s`; a stalled stroke (the tool advanced
less than `stall_distance_m` along the pass in `stall_s` while the reference was ahead); unusable
frame or models. On failure or halt the controller holds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.base import Param, ParamProblem, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.control.rotations import rotation_from_wxyz, wxyz_from_rotation
from skills.motion.minimum_jerk import minimum_jerk
from skills.motion.task_frame import SegmentReplay, frame_from_record, replays_demonstration

LIFT_S = 0.4
"""Duration of the lift after a stroke (s)."""



@register_skill
class Grate(Skill):
    name = "grate"
    doc = "One grating pass: force on the force axes from the force GMR, position on the others, lambda GMR."
    params = (
        Param("model", "model", doc="the grating state's models (TASK/NAME: _stroke, _force, _lambda)",
              parts=("stroke", "force", "lambda"), part_types=("stroke", "frame_gmr", "frame_gmr")),
        Param("frame", "read", doc="blackboard key of the located frame (the grater's)"),
        Param("out", "key", default="grating",
              doc="blackboard key of the record {passes, height_m, force_mean_N}"),
        Param("variables", "strs", default=None,
              doc="variable of interest per axis of the frame (position or force), as segmentation found it"),
        Param("force_min_N", "float", default=2.0, unit="N", min=0.0, max=100.0, ref=True,
              doc="lower end of the force band the learned force is clipped to"),
        Param("force_max_N", "float", default=30.0, unit="N", min=0.1, max=100.0, ref=True,
              doc="upper end of the force band the learned force is clipped to"),
        Param("stiffness_N_m", "float", default=1500.0, unit="N/m", min=1.0, max=10000.0,
              doc="translational stiffness K (the hybrid law scales it by lambda per axis)"),
        Param("stiffness_rot_Nm_rad", "float", default=60.0, unit="N m/rad", min=0.1, max=500.0,
              doc="rotational stiffness"),
        Param("contact_fraction", "float", default=0.7, min=0.05, max=1.0,
              doc="press ends when the measured normal force reaches this fraction of the desired one"),
        Param("contact_timeout_s", "float", default=3.0, unit="s", min=0.1, doc="FAILURE without contact"),
        Param("approach_speed_m_s", "float", default=0.03, unit="m/s", min=0.001, max=0.2,
              doc="speed towards the surface before contact (position control: no impact)"),
        Param("contact_N", "float", default=2.0, unit="N", min=0.05, max=20.0,
              doc="rise of the normal force over its free-space value that counts as contact"),
        Param("stall_s", "float", default=1.0, unit="s", min=0.05, doc="stall detection time"),
        Param("stall_distance_m", "float", default=0.002, unit="m", min=0.0,
              doc="a stroke advancing less than this in stall_s while the reference is ahead stalls"),
        Param("demonstration", "str", default="",
              doc="recorded demonstration (TASK/NAME) the replaying modes follow"),
        Param("samples", "floats", default=None, doc="[start, stop) samples of that demonstration"),
    )
    writes = ("out",)
    reference_fields = ("desired_force_N",)
    record_fields = {"out": ("passes", "height_m", "force_mean_N")}

    @classmethod
    def check(cls, values, params, scene=None):
        """`variables`: three of position / force."""
        found = values.get("variables")
        if found is None:
            return []
        if len(found) != 3 or any(v not in ("position", "force") for v in found):
            return [ParamProblem("variables", f"{list(found)} is not three of position / force",
                                 "give one of position / force per axis x, y, z of the frame")]
        return []

    def initialise(self) -> None:
        self._failed = ""
        if self.ctx.robot is None or self.ctx.controller is None or self.ctx.models is None:
            self._failed = "grate needs a robot with a controller and a model store"
            return
        try:
            self._R, self._d = frame_from_record(self.ctx.blackboard.get(self.p["frame"]),
                                                 f"grate frame '{self.p['frame']}'")
        except ValueError as exc:
            self._failed = str(exc)
            return
        self._t0 = self.ctx.clock.now_s()
        try:
            self.stroke = self.ctx.models(f"{self.p['model']}_stroke")
            self.force = self.ctx.models(f"{self.p['model']}_force")
            self.lam = self.ctx.models(f"{self.p['model']}_lambda")
        except Exception as exc:  # noqa: BLE001 (a damaged file is a failure with its reason)
            self._failed = f"cannot load model {self.p['model']}: {exc}"
            return
        self._replay = None
        self._forces: list[float] = []
        self._height = float("nan")
        if replays_demonstration(self.ctx) and self.p.get("demonstration"):
            try:
                self._replay = SegmentReplay(self.p["demonstration"], tuple(self.p["samples"] or (0, 1)),
                                             str(self.p["frame"]).split(".")[-1], (self._R, self._d))
            except (ValueError, OSError) as exc:
                self._failed = f"cannot replay: {exc}"
            return
        self._axes = list(self.stroke.force_axes)
        declared = self.p.get("variables")
        if declared is not None and [d for d, v in enumerate(declared) if v == "force"] != self._axes:
            self._failed = (f"variables {list(declared)} do not match the model's force axes "
                            f"{['xyz'[d] for d in self._axes]}; segment again or fix `variables`")
            return
        self._pos_axes = [d for d in range(3) if d not in self._axes]
        self._pass = int(self.stroke.pass_axis)
        state = self.ctx.robot.state()
        x = self._to_frame(state.tool_position_m)
        self._R_tool = (self._R @ self.stroke.rotation if self.stroke.rotation is not None
                        else rotation_from_wxyz(state.tool_orientation_wxyz))
        self._top = np.asarray(self.stroke.top, float).copy()
        self._bottom = np.asarray(self.stroke.bottom, float).copy()
        self._top[self._axes] = x[self._axes]
        self._phase, self._phase_t0 = "approach", self._t0
        self._baseline: float | None = None
        self._touching = 0
        self._contact_N = 0.0
        self._press_ref = np.zeros(len(self._axes))
        self._normal = np.zeros(3)
        self._normal[self._axes] = 1.0  # the outward normal: the force axes, pointing away from the surface
        self._x_start = x
        self._progress: list[tuple[float, float]] = []
        self._height = float(x[self._axes].mean())

    # ----- helpers --------------------------------------------------------------------------------
    def _to_frame(self, p) -> np.ndarray:
        return (np.asarray(p, float) - self._d) @ self._R

    def _normal_force(self, state) -> float:
        F = np.asarray(state.wrench_external, float)[:3] @ self._R
        return float(F[self._axes].sum())

    def _send(self, x_ref, v_ref, F_axes=None, lam=None) -> None:
        K = float(self.p["stiffness_N_m"])
        fields: dict[str, Any] = {}
        if F_axes is not None:
            F = np.zeros(3)
            F[self._axes] = F_axes
            fields["desired_force_N"] = self._R @ F
        fields["selection_lambda"] = np.ones(3) if lam is None else np.clip(lam, 0.0, 1.0)
        fields["selection_frame_R"] = self._R.copy()
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=self._R @ x_ref + self._d, orientation_wxyz=wxyz_from_rotation(self._R_tool),
            linear_velocity_m_s=self._R @ v_ref,
            stiffness_translational_N_m=np.eye(3) * K,
            stiffness_rotational_Nm_rad=np.eye(3) * float(self.p["stiffness_rot_Nm_rad"]),
            stiffness_peak_N_m=K, **fields))

    def _desired_force(self, x) -> np.ndarray:
        return np.clip(self.force.predict_one(x), self.p["force_min_N"], self.p["force_max_N"])

    def _record(self, passes_done: int) -> None:
        record = self.ctx.blackboard.get(self.p["out"]) or {}
        passes = int(record.get("passes", 0)) if isinstance(record, dict) else 0
        self.ctx.blackboard.set(self.p["out"], {
            "passes": passes + passes_done, "height_m": self._height,
            "force_mean_N": float(np.mean(self._forces)) if self._forces else 0.0})

    def _enter(self, phase: str, now: float) -> None:
        self._phase, self._phase_t0 = phase, now

    # ----- lifecycle ------------------------------------------------------------------------------
    def update(self) -> Status:
        if self._failed:
            self.reason = self._failed
            return Status.FAILURE
        now = self.ctx.clock.now_s()
        if self._replay is not None:
            return self._update_replay(now)
        state = self.ctx.robot.state()
        x = self._to_frame(state.tool_position_m)
        t = now - self._phase_t0
        zero = np.zeros(3)
        if self._phase == "approach":  # down to the surface under position control, slowly
            x_ref = self._top.copy()
            x_ref[self._axes] = self._x_start[self._axes] - self.p["approach_speed_m_s"] * t
            self._send(x_ref, -self._normal * self.p["approach_speed_m_s"])
            if self._baseline is None:  # tare: the estimate's offset in free space
                self._baseline = self._normal_force(state)
            touching = self._normal_force(state) - self._baseline >= self.p["contact_N"]
            self._touching = self._touching + 1 if touching else 0
            if self._touching >= 3:  # three ticks in a row: not a blip of the estimate
                self._contact_N = max(self._normal_force(state) - self._baseline, 0.0)
                self._press_ref = x_ref[self._axes].copy()
                self._enter("press", now)
            elif t > self.p["contact_timeout_s"]:
                self.reason = (f"no contact with the surface within {self.p['contact_timeout_s']:.1f} s "
                               f"(normal force {self._normal_force(state):.1f} N)")
                return Status.FAILURE
            return Status.RUNNING
        if self._phase == "press":  # in contact: the force ramps up to the learned one
            target = self._desired_force(self._top)
            ramp = min(1.0, t / 0.5)
            x_ref = self._top.copy()
            # the approach's reference stays (its stiffness keeps pressing) while the learned force
            # ramps up from what the approach pressed with: letting go of the position term at once
            # would leave the surface for a moment, until the (low-passed) force builds up
            x_ref[self._axes] = self._press_ref
            start = np.full_like(target, self._contact_N / max(len(self._axes), 1))
            self._send(x_ref, zero, start + ramp * (target - start), self.lam.predict_one(self._top))
            if ramp >= 1.0 and self._normal_force(state) >= self.p["contact_fraction"] * float(target.sum()):
                self._enter("stroke", now)
                self._progress = [(now, float(x[self._pass]))]
            elif t > self.p["contact_timeout_s"]:
                self.reason = (f"the normal force did not build up within "
                               f"{self.p['contact_timeout_s']:.1f} s "
                               f"({self._normal_force(state):.1f} N, wanted {float(target.sum()):.1f} N)")
                return Status.FAILURE
            return Status.RUNNING
        if self._phase == "stroke":
            T = self.stroke.stroke_duration_s
            s, ds, _ = minimum_jerk(min(t / T, 1.0))
            x_ref = self._top + s * (self._bottom - self._top)
            v_ref = (ds / T) * (self._bottom - self._top) if t < T else zero
            x_ref[self._axes] = x[self._axes]
            v_ref[self._axes] = 0.0
            F_des = self._desired_force(x)
            self._send(x_ref, v_ref, F_des, self.lam.predict_one(x))
            self._forces.append(self._normal_force(state))
            self._progress.append((now, float(x[self._pass])))
            while self._progress and self._progress[0][0] < now - self.p["stall_s"]:
                self._progress.pop(0)
            span = abs(self._bottom[self._pass] - self._top[self._pass])
            done = abs(x[self._pass] - self._top[self._pass]) >= span - 0.01
            if t >= T and done:
                self._height = float(x[self._axes].mean())
                self._record(1)
                self._lift_from = x.copy()
                self._enter("lift", now)
                return Status.RUNNING
            behind = abs(x_ref[self._pass] - x[self._pass]) > 0.01
            moved = abs(self._progress[-1][1] - self._progress[0][1])
            if t > self.p["stall_s"] and behind and moved < self.p["stall_distance_m"]:
                self.reason = (f"pass stalled: the tool advanced {moved * 1e3:.1f} mm along the pass in "
                               f"{self.p['stall_s']:.1f} s, "
                               f"{abs(x_ref[self._pass] - x[self._pass]) * 1e3:.0f} mm behind the reference")
                return Status.FAILURE
            return Status.RUNNING
        lift = np.zeros(3)
        lift[self._axes] = self.stroke.lift_m
        if self._phase == "lift":
            s, _, _ = minimum_jerk(min(t / LIFT_S, 1.0))
            self._send(self._lift_from + s * lift, zero)
            if t >= LIFT_S:
                self._enter("return", now)
            return Status.RUNNING
        T = self.stroke.return_duration_s
        a, b = self._lift_from + lift, self._top + lift
        b[self._axes] = a[self._axes]
        s, ds, _ = minimum_jerk(min(t / T, 1.0))
        self._send(a + s * (b - a), (ds / T) * (b - a) if t < T else zero)
        return Status.SUCCESS if t >= T else Status.RUNNING

    def _update_replay(self, now: float) -> Status:
        elapsed = now - self._t0
        p, R, v = self._replay.pose(elapsed)
        self._R_tool = R
        K = float(self.p["stiffness_N_m"])
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=p, orientation_wxyz=wxyz_from_rotation(R), linear_velocity_m_s=v,
            stiffness_translational_N_m=np.eye(3) * K,
            stiffness_rotational_Nm_rad=np.eye(3) * float(self.p["stiffness_rot_Nm_rad"]),
            stiffness_peak_N_m=K))
        if elapsed < self._replay.duration_s:
            return Status.RUNNING
        x = self._to_frame(self.ctx.robot.state().tool_position_m)
        self._height = float(x[list(self.stroke.force_axes)].mean())
        self._record(int(self.stroke.passes))
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status != Status.SUCCESS and self.ctx.controller is not None:
            self.ctx.controller.hold()
