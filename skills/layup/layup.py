"""The `layup` skill: roll the ply onto a plate given by its four vertices (paper 001, section 5.4-5.6).

When it starts it tiles the plate with strokes (`skills.layup.plate`), rolls out the stroke model
(a DMP learned from a teleoperated stroke) to each stroke's start and goal, joins them with
minimum-jerk transitions (`skills.layup.trajectory`) and plays the result under Cartesian impedance:
stiffness diag(K_u, K_v, K_n) and damping diag(D_u, D_v, D_n) in the plate frame (the paper's
K = (3000, 3000, 6000) N/m, D = (100, 100, 150) N s/m, so the normal is the stiff axis), the roller
normal to the plate, the null space pulled to mid-range (Eq. 12-13).

While it rolls it estimates coverage from what the robot observes: the share of the planned stroke
length rolled with the measured normal force inside [force_min_N, force_max_N]; it writes `out`
(default `layup`): strokes, strokes_done, coverage_estimate, tracking_max_m and orientation_max_rad
(commanded vs measured pose while in contact), force_mean_N; the record is rewritten each time a
stroke begins and at the end.

Returns RUNNING while rolling; SUCCESS after the final lift; FAILURE with a reason when the plate
record or the model is unusable. Ends (success, failure or halt) with the controller holding.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.base import Param, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.control.rotations import rotation_from_wxyz, wxyz_from_rotation
from skills.layup.impedance_params import impedance_params
from skills.layup.plate import Plate, TilingParams
from skills.layup.stroke_model import StrokeModel
from skills.layup.trajectory import TransitionParams, plan

RECORD_FIELDS = (
    "strokes",
    "strokes_done",
    "coverage_estimate",
    "tracking_max_m",
    "orientation_max_rad",
    "force_mean_N",
)


def plate_from_record(record: Any, where: str) -> Plate:
    if not isinstance(record, dict) or "vertices_m" not in record:
        raise ValueError(
            f"{where}: the plate record must be a mapping with vertices_m (four [x, y, z] in m), "
            f"got {type(record).__name__} (hint: --object big_plate, or an object file with "
            "blackboard: {plate: {vertices_m: [...]}})"
        )
    return Plate.from_vertices(record["vertices_m"], where)


def _log_rotation(R: np.ndarray) -> np.ndarray:
    c = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    angle = float(np.arccos(c))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * (0.5 if angle < 1e-9 else angle / (2.0 * np.sin(angle)))


def _exp_rotation(r: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1.0 - np.cos(angle)) * Kx @ Kx


@register_skill
class Layup(Skill):
    name = "layup"
    doc = (
        "Roll the ply onto the plate: strokes tiled from its four vertices, each a rollout of the "
        "learned stroke DMP, under Cartesian impedance normal to the plate."
    )
    params = (
        Param("plate", "mapping", ref=True, doc="the plate record with vertices_m (blackboard reference)"),
        Param("model", "model", default="layup/stroke", doc="the stroke DMP (TASK/NAME)"),
        Param(
            "roller_width_m",
            "float",
            default=0.04,
            unit="m",
            min=0.005,
            max=0.2,
            doc="width of the roller's contact line (the tool's wheel)",
        ),
        Param("overlap", "float", default=0.2, min=0.0, max=0.9, doc="least overlap of neighbouring strokes"),
        *impedance_params(
            "stiffness along the plate's u, v and normal (paper 001 Table 1)",
            "damping along u, v and the normal (paper 001 Table 1)",
            "rotational stiffness holding the roller normal to the plate",
        ),
        Param(
            "transition_speed_m_s",
            "float",
            default=0.1,
            unit="m/s",
            min=0.01,
            max=0.5,
            doc="peak speed between strokes",
        ),
        Param(
            "force_min_N",
            "float",
            default=4.0,
            unit="N",
            min=0.0,
            doc="coverage estimate: least normal force",
        ),
        Param(
            "force_max_N",
            "float",
            default=45.0,
            unit="N",
            min=0.0,
            doc="coverage estimate: largest normal force",
        ),
        Param("out", "key", default="layup", doc="blackboard key of the layup record"),
    )
    writes = ("out",)
    record_fields = {"out": RECORD_FIELDS}

    def initialise(self) -> None:
        self._failed = ""
        self.traj = None
        if self.ctx.robot is None or self.ctx.models is None:
            self._failed = "layup needs a robot and a model loader"
            return
        try:
            self.plate = plate_from_record(self.p["plate"], "layup: plate")
            self.model = StrokeModel(self.ctx.models(self.p["model"]))
        except (ValueError, FileNotFoundError, KeyError) as exc:
            self._failed = str(exc)
            return
        self.strokes = self.plate.strokes(TilingParams(self.p["roller_width_m"], self.p["overlap"]))
        state = self.ctx.robot.state()
        R0 = rotation_from_wxyz(np.asarray(state.tool_orientation_wxyz, dtype=float))
        self._R_goal = self.plate.tool_rotation
        self._turn = _log_rotation(self._R_goal @ R0.T)
        self._R0 = R0
        self.dt = 0.01
        self.traj = plan(
            self.plate,
            self.strokes,
            self.model,
            np.asarray(state.tool_position_m, dtype=float),
            float(np.linalg.norm(self._turn)),
            TransitionParams(speed_m_s=self.p["transition_speed_m_s"]),
            self.dt,
        )
        Rp = self.plate.rotation
        self._K = Rp @ np.diag(self.p["stiffness_N_m"]) @ Rp.T
        self._D = Rp @ np.diag(self.p["damping_N_s_m"]) @ Rp.T
        self._K_rot = np.eye(3) * self.p["stiffness_rot_Nm_rad"]
        self._q_goal = wxyz_from_rotation(self._R_goal)
        self._t0 = self.ctx.clock.now_s()
        self._rolled_in_band_m = 0.0
        self._planned_m = sum(s.length_m for s in self.strokes)
        self._force_sum, self._force_n = 0.0, 0
        self._track_max = self._orient_max = 0.0
        self._done = -1
        self._last_uv: np.ndarray | None = None
        self._write()
        self._send(0)

    def _orientation(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        T = self.traj.turn_s
        if t >= T:
            return self._q_goal, np.zeros(3)
        tau = t / T
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
        return wxyz_from_rotation(_exp_rotation(s * self._turn) @ self._R0), ds * self._turn

    def _send(self, i: int) -> None:
        q, w = self._orientation(i * self.dt)
        self.ctx.controller.set_reference(
            ImpedanceReference(
                position_m=self.traj.position_m[i],
                orientation_wxyz=q,
                linear_velocity_m_s=self.traj.velocity_m_s[i],
                angular_velocity_rad_s=w,
                stiffness_translational_N_m=self._K,
                stiffness_rotational_Nm_rad=self._K_rot,
                damping_translational_N_s_m=self._D,
            )
        )

    def update(self) -> Status:
        if self._failed:
            self.reason = self._failed
            return Status.FAILURE
        i = int(round((self.ctx.clock.now_s() - self._t0) / self.dt))
        last = len(self.traj.t_s) - 1
        self._observe(min(i, last))
        if i > last:
            self._write()
            return Status.SUCCESS
        self._send(i)
        if self._done != self._written:  # the record changes when a stroke has been rolled
            self._write()
        return Status.RUNNING

    def _observe(self, i: int) -> None:
        """Coverage estimate and tracking from the robot's own signals (commanded vs measured)."""
        state = self.ctx.robot.state()
        x = np.asarray(state.tool_position_m, dtype=float)
        n = self.plate.rotation[:, 2]
        force_n = float(-np.asarray(state.wrench_external)[:3] @ -n)  # plate pushes along +n
        k = int(self.traj.stroke[i])
        uv = self.plate.to_plate(x)[:2]
        if k >= 0 and force_n > 1.0:
            self._done = max(self._done, k)
            self._force_sum += force_n
            self._force_n += 1
            x_d = self.ctx.controller.desired_position_m
            self._track_max = max(self._track_max, float(np.linalg.norm(x_d - x)))
            R = rotation_from_wxyz(np.asarray(state.tool_orientation_wxyz, dtype=float))
            self._orient_max = max(self._orient_max, float(np.linalg.norm(_log_rotation(self._R_goal @ R.T))))
            if self.p["force_min_N"] <= force_n <= self.p["force_max_N"] and self._last_uv is not None:
                self._rolled_in_band_m += abs(float(uv[0] - self._last_uv[0]))
        self._last_uv = uv

    def _write(self) -> None:
        self._written = self._done
        self.ctx.blackboard.set(
            self.p["out"],
            {
                "strokes": len(self.strokes),
                "strokes_done": self._done + 1,
                "coverage_estimate": min(1.0, self._rolled_in_band_m / self._planned_m)
                if self._planned_m
                else 0.0,
                "tracking_max_m": self._track_max,
                "orientation_max_rad": self._orient_max,
                "force_mean_N": self._force_sum / self._force_n if self._force_n else 0.0,
            },
        )

    def terminate(self, new_status: Status) -> None:
        if self.ctx.controller is not None and self.traj is not None:
            self.ctx.controller.hold()
