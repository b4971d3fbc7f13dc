"""The `approach` skill: bring the tool to a target pose along a minimum-jerk reference.

The target position is `to` (three numbers, or a blackboard reference such as "target.cut_point")
plus `offset` (base frame, or with `offset_along` the frame whose x is that horizontal direction and
z up: "11 cm before the cut along the blade" whatever the object's yaw); the target orientation is
`orientation` (w x y z, or a reference), or the tool's orientation when the skill starts. The
reference moves along a minimum-jerk profile (position straight line, orientation along the
geodesic) whose duration follows from the speed limits unless `duration_s` is given; it carries the
velocity so the controller tracks it without lag.

Returns RUNNING while moving or settling; SUCCESS once the reference has arrived and the measured
tool pose is within `tolerance_m` / `tolerance_rad` of the target while slower than
`settle_speed_m_s`; FAILURE if the target is outside the reachable workspace (no inverse-kinematics
solution within the joint limits; checked at the start) or not reached within `timeout_s`.
On success the controller keeps holding the target; on failure or halt it holds the current pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from skills.base import Param, ParamProblem, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.control.rotations import (
    exp_rotation,
    log_rotation,
    rotation_angle,
    rotation_from_wxyz,
    wxyz_from_rotation,
)
from skills.cutting.frames import cut_rotation
from skills.motion.minimum_jerk import minimum_jerk


def _position_of(value: Any, what: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Position (and orientation, if the value carries one) from a parameter or blackboard value."""
    orientation = None
    if isinstance(value, Mapping):
        for key in ("position_m", "position", "point"):
            if key in value:
                orientation = value.get("orientation_wxyz", value.get("orientation"))
                value = value[key]
                break
        else:
            raise ValueError(f"{what}: a mapping target needs a 'position_m' entry, got keys {sorted(value)}")
    elif hasattr(value, "position_m"):
        orientation = getattr(value, "orientation_wxyz", None)
        value = value.position_m
    p = np.asarray(value, dtype=float).reshape(-1)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise ValueError(f"{what} must be 3 finite numbers (m), got {value!r}")
    return p, None if orientation is None else np.asarray(orientation, dtype=float)


@register_skill
class Approach(Skill):
    name = "approach"
    doc = "Move the tool to a target pose (parameter or blackboard reference + offset), minimum-jerk path."
    params = (
        Param("to", "vec3", doc="target tool position in the base frame, or a blackboard reference",
              unit="m", ref=True),
        Param("offset", "vec3", default=(0.0, 0.0, 0.0), unit="m",
              doc="added to the target position (base frame, or the offset_along frame)"),
        Param("offset_along", "vec3", default=None, ref=True,
              doc="a horizontal direction (e.g. target.cutting_direction): the offset is then given in "
                  "the frame with x along it (pointing away from the robot), z up"),
        Param("orientation", "quat", default=None, ref=True,
              doc="target tool orientation w x y z (default: keep the orientation at the start)"),
        Param("speed_m_s", "float", default=0.15, unit="m/s", min=0.005, max=1.0,
              doc="peak linear speed of the reference"),
        Param("angular_speed_rad_s", "float", default=0.6, unit="rad/s", min=0.01, max=3.0,
              doc="peak angular speed of the reference"),
        Param("duration_s", "float", default=0.0, unit="s", min=0.0,
              doc="motion duration (0: from the speed limits)"),
        Param("tolerance_m", "float", default=0.003, unit="m", min=1e-5, doc="position tolerance"),
        Param("tolerance_rad", "float", default=0.03, unit="rad", min=1e-5, doc="orientation tolerance"),
        Param("settle_speed_m_s", "float", default=0.01, unit="m/s", min=1e-5,
              doc="the tool counts as settled below this speed"),
        Param("timeout_s", "float", default=0.0, unit="s", min=0.0,
              doc="FAILURE after this long (0: motion duration + 3 s)"),
        Param("stiffness_N_m", "float", default=1000.0, unit="N/m", min=1.0, max=10000.0,
              doc="translational stiffness during the approach"),
        Param("stiffness_rot_Nm_rad", "float", default=50.0, unit="N m/rad", min=0.1, max=500.0,
              doc="rotational stiffness during the approach"),
    )

    @classmethod
    def check(cls, values: Mapping[str, Any], params: Mapping[str, Any],
              scene: str | None = None) -> list[ParamProblem]:
        """A literal `offset_along` must have a horizontal part (the offset frame's x), before the run."""
        along = values.get("offset_along")
        if along is None:
            return []
        try:
            cut_rotation(np.asarray(along, dtype=float))
        except ValueError:
            return [ParamProblem("offset_along", f"{list(along)} has no horizontal component",
                                 "give a direction with an x or y part, e.g. [1.0, 0.0, 0.0]")]
        return []

    def initialise(self) -> None:
        self._failed = ""
        robot = self.ctx.robot
        if robot is None or self.ctx.controller is None:
            self._failed = "approach needs a robot with a controller (ctx.robot is None)"
            return
        try:
            target, ref_orientation = _position_of(self.p["to"], "approach 'to'")
            offset = np.asarray(self.p.get("offset", (0.0, 0.0, 0.0)), dtype=float).reshape(3)
            along = self.p.get("offset_along")
            if along is not None:
                offset = cut_rotation(np.asarray(along, dtype=float)) @ offset
        except ValueError as exc:
            self._failed = str(exc)
            return
        state = robot.state()
        self._p0 = np.asarray(state.tool_position_m, dtype=float).copy()
        self._R0 = rotation_from_wxyz(state.tool_orientation_wxyz)
        orientation = self.p.get("orientation")
        if orientation is None:
            orientation = ref_orientation
        self._p1 = target + offset
        self._R1 = self._R0.copy() if orientation is None else rotation_from_wxyz(orientation)
        self._q1 = wxyz_from_rotation(self._R1)
        self._phi = self._R0 @ log_rotation(self._R0.T @ self._R1)  # base-frame rotation vector
        distance = float(np.linalg.norm(self._p1 - self._p0))
        angle = float(np.linalg.norm(self._phi))
        duration = float(self.p.get("duration_s") or 0.0)
        if duration <= 0.0:  # minimum jerk peaks at 1.875 x the mean speed
            duration = max(0.5, 1.875 * distance / self.p["speed_m_s"],
                           1.875 * angle / self.p["angular_speed_rad_s"])
        self._duration = duration
        timeout = float(self.p.get("timeout_s") or 0.0)
        self._timeout = timeout if timeout > 0.0 else duration + 3.0
        self._K_t = np.eye(3) * self.p["stiffness_N_m"]
        self._K_r = np.eye(3) * self.p["stiffness_rot_Nm_rad"]
        self._K_peak = float(self.p["stiffness_N_m"])  # constant: its own peak (joint law, Eq. 22)
        self._t0 = self.ctx.clock.now_s()
        ctrl = self.ctx.controller
        if hasattr(ctrl, "solve_ik"):
            ik = ctrl.solve_ik(self._p1, self._q1)
            if not ik.success:
                ik = ctrl.solve_ik(self._p1, self._q1, q0=0.5 * (ctrl.arm.q_min + ctrl.arm.q_max))
            if not ik.success:
                p = ", ".join(f"{v:.3f}" for v in self._p1)
                self._failed = (f"target ({p}) m is outside the reachable workspace: no joint solution "
                                f"within limits (closest {ik.position_error_m * 1e3:.1f} mm, "
                                f"{ik.orientation_error_rad:.2f} rad away)")
                return
        self._send(0.0)

    def _send(self, elapsed_s: float) -> None:
        T = self._duration
        s, ds, _ = minimum_jerk(elapsed_s / T)
        position = self._p0 + s * (self._p1 - self._p0)
        velocity = (ds / T) * (self._p1 - self._p0)
        R = exp_rotation(s * self._phi) @ self._R0
        omega = (ds / T) * self._phi
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=position,
            orientation_wxyz=wxyz_from_rotation(R),
            linear_velocity_m_s=velocity,
            angular_velocity_rad_s=omega,
            stiffness_translational_N_m=self._K_t,
            stiffness_rotational_Nm_rad=self._K_r,
            stiffness_peak_N_m=self._K_peak,
        ))

    def update(self) -> Status:
        if self._failed:
            self.reason = self._failed
            return Status.FAILURE
        elapsed = self.ctx.clock.now_s() - self._t0
        if elapsed < self._duration:
            self._send(elapsed)
            return Status.RUNNING
        self._send(self._duration)
        state = self.ctx.robot.state()
        pos_err = float(np.linalg.norm(np.asarray(state.tool_position_m) - self._p1))
        rot_err = rotation_angle(rotation_from_wxyz(state.tool_orientation_wxyz), self._R1)
        speed = float(np.linalg.norm(np.asarray(state.tool_twist)[:3]))
        if pos_err <= self.p["tolerance_m"] and rot_err <= self.p["tolerance_rad"] \
                and speed <= self.p["settle_speed_m_s"]:
            return Status.SUCCESS
        if elapsed > self._timeout:
            self.reason = (f"did not settle at the target within {self._timeout:.1f} s: position error "
                           f"{pos_err * 1e3:.1f} mm, orientation error {rot_err:.3f} rad, "
                           f"speed {speed:.3f} m/s")
            return Status.FAILURE
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status != Status.SUCCESS and self.ctx.controller is not None:
            self.ctx.controller.hold()
