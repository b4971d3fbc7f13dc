"""The `reach` skill: play a learned time-invariant stable DS to its attractor in a located frame
(paper 003 Alg. 2, reaching states).

The model (`skills.learning.state_models.CoupledDS`) holds x_dot = f(x) and the orientation
coupled to the position's progress, both in the coordinates of the state's frame; the frame is the
record `frame` names on the blackboard (written by `locate`), so the attractor moves with the object.
Each tick the reference position advances by f(x_r) over the tick period (speed capped at
`speed_max_m_s`) from where the tool is when the skill starts; the reference orientation is the
model's orientation at the reference position; both are mapped into the base frame and written as
an ImpedanceReference with the velocity as feed-forward.

Under a controller mode that replays a demonstration (`pos`, `imp`) the skill instead follows the
recorded segment `demonstration` / `samples` mapped into the located frame.

Returns RUNNING while moving; SUCCESS once the reference is at the attractor and the measured tool
is within `tolerance_m` / `tolerance_rad` of it (the attractor reached: the FSM's transition);
FAILURE if the frame or model is unusable or the attractor is not reached within `timeout_s`.
"""

from __future__ import annotations

import numpy as np

from skills.base import Param, ParamProblem, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.control.rotations import log_rotation, rotation_angle, rotation_from_wxyz, wxyz_from_rotation
from skills.motion.task_frame import SegmentReplay, frame_from_record, replays_demonstration


@register_skill
class Reach(Skill):
    name = "reach"
    doc = "Reach the attractor of a learned stable DS in a located frame (orientation coupled)."
    params = (
        Param("model", "model", doc="the learned reaching model (TASK/NAME, a coupled_ds file)",
              part_types=("coupled_ds",)),
        Param("frame", "read", doc="blackboard key of the located frame the model is expressed in"),
        Param("tolerance_m", "float", default=0.005, unit="m", min=1e-4, doc="arrival tolerance"),
        Param("tolerance_rad", "float", default=0.05, unit="rad", min=1e-4, doc="orientation tolerance"),
        Param("speed_max_m_s", "float", default=0.25, unit="m/s", min=0.01, max=1.0,
              doc="cap on the reference speed"),
        Param("stiffness_N_m", "float", default=800.0, unit="N/m", min=1.0, max=10000.0,
              doc="translational stiffness"),
        Param("stiffness_rot_Nm_rad", "float", default=40.0, unit="N m/rad", min=0.1, max=500.0,
              doc="rotational stiffness"),
        Param("variables", "strs", default=None,
              doc="variable of interest per axis of the frame (position or force), as segmentation found it"),
        Param("timeout_s", "float", default=20.0, unit="s", min=0.1, doc="FAILURE after this long"),
        Param("demonstration", "str", default="",
              doc="recorded demonstration (TASK/NAME) the replaying modes follow"),
        Param("samples", "floats", default=None, doc="[start, stop) samples of that demonstration"),
    )

    @classmethod
    def check(cls, values, params, scene=None):
        """`variables`: three of position / force (a reaching state: all position)."""
        found = values.get("variables")
        if found is None:
            return []
        if len(found) != 3 or any(v not in ("position", "force") for v in found) or "force" in found:
            return [ParamProblem("variables", f"{list(found)} is not three of position (a reaching state)",
                                 "a reaching state has position of interest on x, y and z (a state "
                                 "with force of interest is a contact state)")]
        return []

    def initialise(self) -> None:
        self._failed = ""
        if self.ctx.robot is None or self.ctx.controller is None:
            self._failed = "reach needs a robot with a controller"
            return
        try:
            self._R, self._d = frame_from_record(self.ctx.blackboard.get(self.p["frame"]),
                                                 f"reach frame '{self.p['frame']}'")
        except ValueError as exc:
            self._failed = str(exc)
            return
        self._t0 = self._t_last = self.ctx.clock.now_s()
        state = self.ctx.robot.state()
        self._replay = None
        if replays_demonstration(self.ctx) and self.p.get("demonstration"):
            try:
                self._replay = SegmentReplay(self.p["demonstration"], tuple(self.p["samples"] or (0, 1)),
                                             self._frame_name(), (self._R, self._d))
            except (ValueError, OSError) as exc:
                self._failed = f"cannot replay: {exc}"
            return
        try:
            self.model = self.ctx.models(self.p["model"])
        except Exception as exc:  # noqa: BLE001 (a damaged file is a failure with its reason)
            self._failed = f"cannot load model {self.p['model']}: {exc}"
            return
        self._x = (np.asarray(state.tool_position_m, float) - self._d) @ self._R  # frame coordinates
        self._R_prev = rotation_from_wxyz(state.tool_orientation_wxyz)

    def _frame_name(self) -> str:
        return str(self.p["frame"]).split(".")[-1]

    def _send(self, p, R, v, omega) -> None:
        K = float(self.p["stiffness_N_m"])
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=np.asarray(p, float), orientation_wxyz=wxyz_from_rotation(R),
            linear_velocity_m_s=np.asarray(v, float), angular_velocity_rad_s=np.asarray(omega, float),
            stiffness_translational_N_m=np.eye(3) * K,
            stiffness_rotational_Nm_rad=np.eye(3) * float(self.p["stiffness_rot_Nm_rad"]),
            stiffness_peak_N_m=K,
        ))

    def update(self) -> Status:
        if self._failed:
            self.reason = self._failed
            return Status.FAILURE
        now = self.ctx.clock.now_s()
        dt, self._t_last = max(now - self._t_last, 0.0), now
        elapsed = now - self._t0
        if self._replay is not None:
            p, R, v = self._replay.pose(elapsed)
            self._send(p, R, v, np.zeros(3))
            return Status.SUCCESS if elapsed >= self._replay.duration_s else Status.RUNNING
        v = self.model.velocity(self._x)
        speed = float(np.linalg.norm(v))
        if speed > self.p["speed_max_m_s"]:
            v *= self.p["speed_max_m_s"] / speed
        self._x = self._x + v * dt
        R_ref = self._R @ self.model.rotation(self._x)
        omega = self._R_prev @ log_rotation(self._R_prev.T @ R_ref) / dt if dt > 0 else np.zeros(3)
        self._R_prev = R_ref
        self._send(self._R @ self._x + self._d, R_ref, self._R @ v, omega)
        state = self.ctx.robot.state()
        target = self._R @ self.model.attractor + self._d
        pos_err = float(np.linalg.norm(np.asarray(state.tool_position_m) - target))
        R_target = self._R @ self.model.rotation(self.model.attractor)
        rot_err = rotation_angle(rotation_from_wxyz(state.tool_orientation_wxyz), R_target)
        arrived = float(np.linalg.norm(self._x - self.model.attractor)) <= self.p["tolerance_m"]
        if arrived and pos_err <= self.p["tolerance_m"] and rot_err <= self.p["tolerance_rad"]:
            return Status.SUCCESS
        if elapsed > self.p["timeout_s"]:
            self.reason = (f"attractor not reached within {self.p['timeout_s']:.1f} s: "
                           f"{pos_err * 1e3:.1f} mm, {rot_err:.3f} rad away")
            return Status.FAILURE
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status != Status.SUCCESS and self.ctx.controller is not None:
            self.ctx.controller.hold()
