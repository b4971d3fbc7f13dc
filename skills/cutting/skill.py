"""What the cutting skills (slice, saw, chop) share: frames from the detection, profile playback,
cut-through recognition, stall detection and the controller references.

A cutting skill builds a `CuttingProfile` when it starts (`make_profile`, per skill) and plays it:
position and velocity reference, Cartesian stiffness K(t) with its peak (the controller decides how
it is used: the joint law maps it to joint space by Eq. 22-24 normalised to the peak, the Cartesian
law uses it as it is, hic / lic replace it by constants), knife orientation fixed to the cutting pose.
The demonstrations' timing is only a guide: when the profile has reached its lowest point and the
cut is not through yet, the skill keeps cutting, the blade sweeping back and forth over the
profile's last `stroke_window_s` while the reference sinks at `press_speed_m_s` to `press_depth_m`
below the board. Within `landing_height_m` of the board the reference sinks at most at
`landing_speed_m_s` (`LandingLimit`), so the blade meets the board as slowly as the demonstrators'.

Under the comparison's paper protocol (`skills.protocol`, run parameter `protocol: paper`) the skill
does not stop when it recognises the cut as through: it goes on with the same action (the profile,
then the keep-cutting phase pressing on the board) to its fixed end, `continue_s` after the profile
(and at least `PAPER_HOLD_SENSITIVITY_S[-1]` after the cut-through), records the action's start,
cut-through and end on the blackboard (`skills.protocol.ACTION_KEY`), and then returns SUCCESS if
the cut was recognised as through at any time, else FAILURE; the stall test is off, so that every
mode runs the action to its end.

Returns RUNNING while cutting; SUCCESS when the cut is recognised as through (`CutThroughDetector`:
blade at board height, board-contact force, stopped); FAILURE with a reason when the blade makes no
downward progress for `stall_time_s` while the reference is below it (stuck in the material), when
the cut is not through `continue_s` after the profile ended or after `timeout_s`, or when the
detection, model or calibration is unusable. Ends (success, failure or halt) with the controller
holding the measured pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from skills.base import Param, ParamProblem, Skill, Status
from skills.control.reference import ImpedanceReference
from skills.control.rotations import wxyz_from_rotation
from skills.cutting.cut_through import CutThroughDetector, CutThroughParams, board_height_m
from skills.cutting.frames import TOOL_FROM_CUT, cut_rotation
from skills.cutting.landing import LandingLimit, LandingParams
from skills.cutting.profile import CuttingProfile
from skills.protocol import ACTION_KEY, ActionRecord, holds_action
from skills.sensing import calibration

PAPER_HOLD_S = 0.30
"""Paper protocol: the common window ends this long after the latest cut-through among the compared
modes: the longest board dwell of the demonstrators (0.17-0.30 s; `phases_s.board` in the
demonstrations' metadata), i.e. as long as a human kept the knife on the board after the cut."""

PAPER_HOLD_SENSITIVITY_S = (0.17, 0.30, 1.00)
"""The holds the comparison also reports: the shortest and longest demonstrated board dwell and a
long press of 1 s (the sensitivity of the result to the window)."""

COMMON_PARAMS: tuple[Param, ...] = (
    Param("target", "mapping", doc="the detection record (blackboard reference, e.g. target)", ref=True),
    Param("stall_time_s", "float", default=2.0, unit="s", min=0.1,
          doc="FAILURE after this long without downward progress while the reference is below the blade"),
    Param("stall_progress_m", "float", default=0.001, unit="m", min=1e-5,
          doc="downward travel that counts as progress"),
    Param("timeout_s", "float", default=30.0, unit="s", min=1.0, doc="FAILURE after this long"),
    Param("continue_s", "float", default=4.0, unit="s", min=0.0,
          doc="FAILURE if the cut is not through this long after the demonstrated profile ended"),
    Param("stroke_window_s", "float", default=1.0, unit="s", min=0.05,
          doc="after the profile's end: the blade sweeps back and forth over its last stroke_window_s"),
    Param("press_depth_m", "float", default=0.015, unit="m", min=0.0, max=0.05,
          doc="after the profile's end the reference sinks to this depth below the board"),
    Param("press_speed_m_s", "float", default=0.01, unit="m/s", min=0.001, max=0.1,
          doc="speed at which the reference sinks after the profile's end"),
    Param("landing_height_m", "float", default=0.01, unit="m", min=0.0, max=0.05,
          doc="within this height above the board the reference sinks at most at landing_speed_m_s"),
    Param("landing_speed_m_s", "float", default=0.03, unit="m/s", min=0.001, max=0.2,
          doc="fastest descent of the reference near the board (the demonstrators landed at 11-38 mm/s)"),
    Param("stiffness_rot_Nm_rad", "float", default=150.0, unit="N m/rad", min=0.1, max=500.0,
          doc="rotational stiffness holding the cutting pose"),
    Param("board_tolerance_m", "float", default=0.0015, unit="m", min=1e-4,
          doc="cut through: blade within this height of the board"),
    Param("board_force_N", "float", default=3.0, unit="N", min=0.1,
          doc="cut through: upward force of the board on the blade at least this"),
    Param("board_dwell_s", "float", default=0.15, unit="s", min=0.0,
          doc="cut through: the board-contact signature lasts this long"),
    calibration.CALIBRATION_PARAM,
)


def camera_rotation(ctx: Any, path: str = "") -> np.ndarray:
    """R_cam^rob from the calibration file (the stiffness model's frame), never the simulator's pose."""
    return np.asarray(calibration.load(path, ctx.params, ctx.scene).T_robot_camera, dtype=float)[:3, :3]


class CuttingSkill(Skill):
    """Base of slice, saw and chop (not registered itself)."""

    style = ""

    @classmethod
    def check(cls, values: Mapping[str, Any], params: Mapping[str, Any],
              scene: str | None = None) -> list[ParamProblem]:
        """The calibration file (read when the skill starts), before the run."""
        return calibration.check_calibration(values, params, scene)

    def make_profile(self, start_m: np.ndarray, end_m: np.ndarray, R_cut: np.ndarray) -> CuttingProfile:
        raise NotImplementedError

    # --------------------------------------------------------------- lifecycle
    def initialise(self) -> None:
        self._failed = ""
        self.profile: CuttingProfile | None = None
        if self.ctx.robot is None or self.ctx.controller is None:
            self._failed = f"{self.name} needs a robot with a controller (ctx.robot is None)"
            return
        target = self.p.get("target")
        try:
            if not isinstance(target, dict):
                raise ValueError(f"'target' must be a detection record (mapping), "
                                 f"got {type(target).__name__}")
            cut_point = np.asarray(target.get("cut_point"), dtype=float).reshape(3)
            self._board_z = board_height_m(target)
            direction = target.get("cutting_direction")
            if direction is None:
                raise ValueError("the detection has no cutting_direction")
            self._R_cut = cut_rotation(np.asarray(direction, dtype=float))
            state = self.ctx.robot.state()
            start = np.asarray(state.tool_position_m, dtype=float).copy()
            end = np.array([cut_point[0], cut_point[1], self._board_z])
            self.profile = self.make_profile(start, end, self._R_cut)
        except (ValueError, TypeError, FileNotFoundError) as exc:
            self._failed = str(exc)
            return
        self._q_tool = wxyz_from_rotation(self._R_cut @ TOOL_FROM_CUT)
        self._K_rot = np.eye(3) * self.p["stiffness_rot_Nm_rad"]
        self._K_peak = self.profile.peak_stiffness_N_m
        self._detector = CutThroughDetector(CutThroughParams(
            tolerance_m=self.p["board_tolerance_m"], force_min_N=self.p["board_force_N"],
            dwell_s=self.p["board_dwell_s"]))
        self._landing = LandingLimit(self._board_z, LandingParams(
            height_m=self.p["landing_height_m"], speed_m_s=self.p["landing_speed_m_s"],
            press_depth_m=self.p["press_depth_m"]))
        self._t0 = self.ctx.clock.now_s()
        self._best_z = float(start[2])
        self._t_progress = self._t0
        self._record: ActionRecord | None = None
        if holds_action(self.ctx.params):
            self._record = ActionRecord(start_s=self._t0, hold_s=PAPER_HOLD_S,
                                        hold_sensitivity_s=list(PAPER_HOLD_SENSITIVITY_S),
                                        goal="cut-through", after_goal="board phase")
            self._write_record()
        self._send(0.0)

    def _write_record(self) -> None:
        self.ctx.blackboard.set(ACTION_KEY, self._record.as_dict())

    def _held_end_s(self) -> float:
        """Paper protocol: time since the start at which the held action ends (see module doc)."""
        end = self.profile.duration_s + self.p["continue_s"]
        if self._record.goal_s is not None:
            end = max(end, self._record.goal_s - self._t0 + PAPER_HOLD_SENSITIVITY_S[-1])
        return end

    def _reference_at(self, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        prof = self.profile
        T = prof.duration_s
        if tau <= T:
            return prof.at(tau)
        # keep cutting: sweep back and forth over the last window, sink to press_depth below the board.
        # The profile time runs back and forth smoothly, s = T - W (1 - cos(pi p)) / 2, so the blade's
        # velocity reverses through zero instead of jumping at the ends of the window.
        W = min(self.p["stroke_window_s"], T)
        p = ((tau - T) % (2.0 * W)) / W
        s = T - 0.5 * W * (1.0 - np.cos(np.pi * p))
        ds_dtau = -0.5 * np.pi * np.sin(np.pi * p)
        x, v, K = prof.at(s)
        # the landing limit (in _send) stops the sinking press_depth_m below the board
        z = float(prof.x[-1][2]) - self.p["press_speed_m_s"] * (tau - T)
        x = np.array([x[0], x[1], z])
        v = np.array([ds_dtau * v[0], ds_dtau * v[1], -self.p["press_speed_m_s"]])
        return x, v, K

    def _send(self, tau: float) -> np.ndarray:
        x, v, K = self._reference_at(tau)
        x, v = self._landing(tau, x, v)
        self.ctx.controller.set_reference(ImpedanceReference(
            position_m=x,
            orientation_wxyz=self._q_tool,
            linear_velocity_m_s=v,
            stiffness_translational_N_m=K,
            stiffness_rotational_Nm_rad=self._K_rot,
            stiffness_peak_N_m=self._K_peak,
        ))
        return x

    def update(self) -> Status:
        if self._failed:
            self.reason = self._failed
            return Status.FAILURE
        now = self.ctx.clock.now_s()
        tau = now - self._t0
        state = self.ctx.robot.state()
        z = float(state.tool_position_m[2])
        force_up = float(np.asarray(state.wrench_external)[2])
        vz = float(np.asarray(state.tool_twist)[2])
        through = self._detector.update(now, z, self._board_z, force_up, vz)
        if through and self._record is None:
            self.cut_state = self._detector.last
            return Status.SUCCESS
        x_ref = self._send(tau)
        if self._record is not None:
            return self._update_held(now, tau, z, through)
        if z < self._best_z - self.p["stall_progress_m"] or x_ref[2] > z - 0.005:
            self._best_z = min(self._best_z, z)
            self._t_progress = now
        elif now - self._t_progress > self.p["stall_time_s"]:
            self.reason = (f"stalled: no downward progress of the blade for {self.p['stall_time_s']:.1f} s "
                           f"with the reference {(z - x_ref[2]) * 1e3:.1f} mm below it: {self._where(z)}")
            return Status.FAILURE
        if tau > self.profile.duration_s + self.p["continue_s"]:
            self.reason = (f"not through {self.p['continue_s']:.1f} s after the demonstrated cut ended: "
                           f"{self._where(z)}")
            return Status.FAILURE
        if tau > self.p["timeout_s"]:
            self.reason = (f"the cut was not through after {self.p['timeout_s']:.1f} s "
                           f"(blade {(z - self._board_z) * 1e3:.1f} mm above the board)")
            return Status.FAILURE
        return Status.RUNNING

    def _update_held(self, now: float, tau: float, z: float, through: bool) -> Status:
        """Paper protocol: the action goes on to its fixed end whatever happens before."""
        record = self._record
        if through and record.goal_s is None:
            record.goal_s = now
            record.goal_onset_s = self._detector.onset_s
            self.cut_state = self._detector.last
            self._write_record()
        if tau < self._held_end_s():
            return Status.RUNNING
        if record.goal_s is not None:
            return Status.SUCCESS
        self.reason = (f"not through {self.p['continue_s']:.1f} s after the demonstrated cut ended: "
                       f"{self._where(z)}")
        return Status.FAILURE

    def _where(self, z: float) -> str:
        """Where the blade was left when the cut is not recognised as through, and what that means."""
        height_mm = (z - self._board_z) * 1e3
        if height_mm <= self.p["board_tolerance_m"] * 1e3:
            return (f"the blade is at the board height ({height_mm:.1f} mm above it) but the board does "
                    f"not push back with {self.p['board_force_N']:.1f} N: the press at this stiffness is "
                    f"too weak to tell the board from the last of the material (the cut may be through)")
        return (f"the blade is {height_mm:.1f} mm above the board (the knife stays embedded: the "
                f"force at this stiffness is too low for the material)")

    def terminate(self, new_status: Status) -> None:
        if getattr(self, "_record", None) is not None and self._record.end_s is None:
            self._record.end_s = self.ctx.clock.now_s()
            self._write_record()
        if self.ctx.controller is not None and self.profile is not None:
            self.ctx.controller.hold()


def load_cutting_model(ctx: Any, name: str, target: dict, style: str):
    """The model `name`, or with "auto" the model of the detected class in this style, else the
    pooled model of the style (a vegetable never demonstrated in this style)."""
    from skills.cutting.profile import CuttingModel

    if ctx.models is None:
        raise ValueError("no model loader in this run (ctx.models is None)")
    if name and name != "auto":
        return CuttingModel.load(ctx.models, name)
    specific = f"cutting/{target.get('class')}_{style}"
    try:
        return CuttingModel.load(ctx.models, specific)
    except FileNotFoundError:
        return CuttingModel.load(ctx.models, f"cutting/{style}")
