"""`MujocoRobotBackend`: the simulated torque-controlled Panda hosting the shared controller.

Each control period (1 ms): read joint encoders, let the controller compute torques, apply them to
the motors, run scene step hooks (contact models), step the physics, record one row of the
timeseries. `state()` offers what a real Panda offers: joint states, commanded torques, TCP pose and
twist (from the robot model and the encoders) and the external wrench from a modelled wrist
force/torque sensor (gravity of the tool removed, Gaussian noise added). The simulator's ground
truth (contact forces on the tool, object state) is recorded for metrics only.
"""

from __future__ import annotations

import gc
from collections.abc import Callable

import mujoco
import numpy as np

from skills.control.backend import RobotBackend, RobotState
from skills.control.controller import ImpedanceController
from skills.control.kernels import jit
from skills.control.robot import ARM_JOINTS, Tool

FIXED_CHANNELS = (("t", ()), ("q", (7,)), ("dq", (7,)), ("tau", (7,)), ("x", (3,)), ("x_d", (3,)),
                  ("K", (3, 3)), ("K_applied", (3, 3)), ("F_contact", (3,)), ("F_d", (3,)))
"""The channels every run records, side by side in this order in the recorder's fixed rows."""


def _columns(channels: tuple[tuple[str, tuple[int, ...]], ...]) -> dict[str, slice]:
    """The columns of each channel when the channels' rows are laid side by side."""
    columns, start = {}, 0
    for name, shape in channels:
        width = int(np.prod(shape, dtype=int))
        columns[name], start = slice(start, start + width), start + width
    return columns


COLUMNS = _columns(FIXED_CHANNELS)
N_COLUMNS = COLUMNS["F_d"].stop
_Q, _DQ, _TAU, _X, _X_D, _K, _K_APPLIED, _F_CONTACT, _F_D = (
    COLUMNS[name].start for name in ("q", "dq", "tau", "x", "x_d", "K", "K_applied", "F_contact", "F_d"))


@jit
def _record_row(row, t, q, dq, tau, H, desired, K, K_applied, F_d, F_contact):
    """One row of the fixed channels in one call: x from the TCP pose H, x_d from the smoother's
    `desired`, K the smoothed 6x6 stiffness's translational block."""
    row[0] = t
    for j in range(7):
        row[_Q + j] = q[j]
        row[_DQ + j] = dq[j]
        row[_TAU + j] = tau[j]
    for r in range(3):
        row[_X + r] = H[r, 3]
        row[_X_D + r] = desired[r]
        row[_F_CONTACT + r] = F_contact[r]
        row[_F_D + r] = F_d[r]
        for c in range(3):
            row[_K + 3 * r + c] = K[r, c]
            row[_K_APPLIED + 3 * r + c] = K_applied[r, c]


@jit
def _external_wrench(R_site, force_sensor, torque_sensor, site, com, tcp, weight, noise, out):
    """The wrench estimate of `MujocoRobotBackend.wrench_estimate` into `out`: the sensor's reading in
    the base frame (R_site row-major 3x3), the tool's weight removed with its moment about the
    sensor (centre of mass `com`), the torque moved to the TCP, plus the noise sample."""
    f = np.empty(3)
    m = np.empty(3)
    for r in range(3):
        fr = R_site[3 * r] * force_sensor[0] + R_site[3 * r + 1] * force_sensor[1] \
            + R_site[3 * r + 2] * force_sensor[2]
        tr = R_site[3 * r] * torque_sensor[0] + R_site[3 * r + 1] * torque_sensor[1] \
            + R_site[3 * r + 2] * torque_sensor[2]
        f[r] = -fr - weight[r]
        m[r] = -tr
    # torque about the sensor origin: t_meas + r_com x weight + t_ext_about_site = 0 (static),
    # then moved to the TCP: t_ext_tcp = t_ext_site - r_tcp x f_ext
    rx, ry, rz = com[0] - site[0], com[1] - site[1], com[2] - site[2]
    wx, wy, wz = weight[0], weight[1], weight[2]
    mx = m[0] - (ry * wz - rz * wy)
    my = m[1] - (rz * wx - rx * wz)
    mz = m[2] - (rx * wy - ry * wx)
    rx, ry, rz = tcp[0] - site[0], tcp[1] - site[1], tcp[2] - site[2]
    fx, fy, fz = f[0], f[1], f[2]
    mx, my, mz = mx - (ry * fz - rz * fy), my - (rz * fx - rx * fz), mz - (rx * fy - ry * fx)
    out[0], out[1], out[2] = fx + noise[0], fy + noise[1], fz + noise[2]
    out[3], out[4], out[5] = mx + noise[3], my + noise[4], mz + noise[5]


_NO_FORCE = np.full(3, np.nan)
"""F_d's row where the reference gives no desired force."""


class _Recorder:
    """Growable preallocated rows, one per control step: the fixed channels side by side in one array
    (one compiled write per step), the law's channels each in an array of its own."""

    def __init__(self, channels: dict[str, tuple[int, ...]], capacity: int = 4096) -> None:
        self._n = 0
        self.fixed = np.zeros((capacity, N_COLUMNS))
        self.law = {k: np.zeros((capacity, *s)) for k, s in channels.items()}

    def next_index(self) -> int:
        """Index of the next row (grows the buffers when full)."""
        if self._n == len(self.fixed):
            self.fixed = np.concatenate([self.fixed, np.zeros_like(self.fixed)])
            self.law = {k: np.concatenate([b, np.zeros_like(b)]) for k, b in self.law.items()}
        self._n += 1
        return self._n - 1

    def arrays(self) -> dict[str, np.ndarray]:
        n = self._n
        fixed = {name: self.fixed[:n, COLUMNS[name]].reshape(n, *shape).copy()
                 for name, shape in FIXED_CHANNELS}
        return {**fixed, **{k: b[:n].copy() for k, b in self.law.items()}}

    def __len__(self) -> int:
        return self._n


class MujocoRobotBackend(RobotBackend):
    """The simulated Panda (see module doc). Time is simulated time, starting at 0."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, controller: ImpedanceController,
                 tool: Tool, *, rng: np.random.Generator, force_noise_N: float = 0.1,
                 torque_noise_Nm: float = 0.005,
                 step_hooks: list[Callable[[mujoco.MjModel, mujoco.MjData], None]] | None = None,
                 record: bool = True) -> None:
        self.model = model
        self.data = data
        self.dt_s = float(model.opt.timestep)
        if abs(self.dt_s - controller.dt_s) > 1e-12:
            raise ValueError(
                f"physics timestep {self.dt_s} s differs from the controller period {controller.dt_s} s"
            )
        self._controller = controller
        self.tool = tool
        self.rng = rng
        self._noise_std = np.array([force_noise_N] * 3 + [torque_noise_Nm] * 3, dtype=float)
        self.step_hooks = list(step_hooks or [])
        self._force_sources = [h for h in self.step_hooks if hasattr(type(h), "force_world_N")]
        """Step hooks that apply a force to the tool outside MuJoCo's contacts (e.g. the cutting model):
        their `force_world_N` is added to the recorded F_contact."""
        self._qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in ARM_JOINTS])
        self._dofadr = np.array([model.jnt_dofadr[model.joint(j).id] for j in ARM_JOINTS])
        self._contiguous = bool(np.all(np.diff(self._qadr) == 1) and np.all(np.diff(self._dofadr) == 1))
        self._q0, self._v0 = int(self._qadr[0]), int(self._dofadr[0])
        actuators = np.array([model.actuator(f"motor{i}").id for i in range(1, 8)])
        in_order = bool(np.array_equal(actuators, np.arange(7))) and model.nu == 7
        self._motors = slice(None) if in_order else actuators
        """Index of the joint motors in `data.ctrl` (all of it when they are its only entries, in order)."""
        self._tool_body = model.body("tool").id
        self._ft_site = model.site("ft_sensor").id
        self._tcp_site = model.site("tcp").id
        self._force_adr = model.sensor_adr[model.sensor("ft_force").id]
        self._torque_adr = model.sensor_adr[model.sensor("ft_torque").id]
        in_tool = [b == self._tool_body for b in range(model.nbody)]
        for b in range(model.nbody):  # bodies below the tool (a roller's wheel) belong to it
            parent = b
            while parent and not in_tool[b]:
                parent = int(model.body_parentid[parent])
                in_tool[b] = parent == self._tool_body
        self._is_tool_geom = np.asarray(in_tool)[np.asarray(model.geom_bodyid)]
        self._tool_has_bodies = bool(sum(in_tool) > 1)
        """A tool with bodies of its own (a wheel): its centre of mass is the subtree's."""
        self._has_tool_geoms = bool(self._is_tool_geom.any())
        self._contact_force = np.zeros(6)
        self._tool_weight_N = tool.mass_kg * np.array(model.opt.gravity)
        # views of the data's fixed buffers read at every step or state (an attribute read of MjData
        # makes a new array each time)
        tool_com = data.subtree_com if self._tool_has_bodies else data.xipos
        self._wrist = (data.site_xmat[self._ft_site], data.sensordata[self._force_adr:self._force_adr + 3],
                       data.sensordata[self._torque_adr:self._torque_adr + 3], data.site_xpos[self._ft_site],
                       tool_com[self._tool_body], data.site_xpos[self._tcp_site])
        if self._contiguous:
            self._q_view = data.qpos[self._q0:self._q0 + 7]
            self._dq_view = data.qvel[self._v0:self._v0 + 7]
        self._ctrl = data.ctrl
        self.record_enabled = record
        self._law = controller.law
        self._law_channels = dict(type(controller.law).channels)
        self._rec = _Recorder(self._law_channels)
        self._F_d_recorded = False
        """Whether some reference gave a desired force (only then is `F_d` in the timeseries)."""
        self.steps = 0
        self._state: RobotState | None = None
        self._state_step = -1
        self._wrench: np.ndarray | None = None
        self._wrench_step = -1
        mujoco.mj_forward(model, data)
        controller.reset(self.now_s(), self._read_q(), self._read_dq())
        self._ctrl[self._motors] = controller.tau

    # ------------------------------------------------------------------ RobotBackend
    @property
    def controller(self) -> ImpedanceController:
        return self._controller

    def now_s(self) -> float:
        return float(self.data.time)

    def advance(self, duration_s: float) -> None:
        """Run controller + physics for `duration_s` (rounded to whole control periods)."""
        if duration_s < 0:
            raise ValueError(f"advance: duration_s must be >= 0, got {duration_s}")
        # the control loop allocates no reference cycles: keep the cyclic garbage collector's pauses
        # out of it (it runs again between calls)
        gc_enabled = gc.isenabled()
        gc.disable()
        try:
            for _ in range(int(round(duration_s / self.dt_s))):
                self.step()
        finally:
            if gc_enabled:
                gc.enable()

    def step(self) -> None:
        """One control period: controller, step hooks, physics, recording."""
        m, d = self.model, self.data
        t = d.time
        if self._contiguous:  # the encoders (as `_read_q` / `_read_dq`, inlined: once per period)
            q = self._q_view.copy()
            dq = self._dq_view.copy()
        else:
            q, dq = self._read_q(), self._read_dq()
        tau = self._controller.compute(t, q, dq)
        self._ctrl[self._motors] = tau
        for hook in self.step_hooks:
            hook(m, d)
        mujoco.mj_step(m, d)
        self.steps += 1
        if self.record_enabled:
            self._record(t, q, dq, tau)

    def state(self) -> RobotState:
        """The robot's state at this control instant: computed once per instant and shared by every
        reader (conditions, skills, trace), with one wrench-sensor sample, as a real sensor gives."""
        if self._state is not None and self._state_step == self.steps:
            return self._state
        d, c = self.data, self._controller
        q, dq = self._read_q(), self._read_dq()
        H, J = c.dyn.kinematics_at(q)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, H[:3, :3].flatten())
        # one buffer for every vector of the instant, read-only: shared by every reader of it
        values = np.concatenate((q, dq, c.tau, H[:3, 3], quat, J @ dq, self.external_wrench()))
        values.setflags(write=False)
        state = RobotState(
            t_s=float(d.time),
            q=values[0:7],
            dq=values[7:14],
            tau_commanded_Nm=values[14:21],
            tool_position_m=values[21:24],
            tool_orientation_wxyz=values[24:28],
            tool_twist=values[28:34],
            wrench_external=values[34:40],
        )
        self._state, self._state_step = state, self.steps
        return state

    def external_wrench(self) -> np.ndarray:
        """The estimated external wrench at this control instant (read-only): the sample `state()` of
        the instant holds, drawn once per instant at its first read by either (the same noise
        sequence however the readers ask), without computing the rest of the state."""
        if self._wrench is not None and self._wrench_step == self.steps:
            return self._wrench
        wrench = self.wrench_estimate()
        wrench.setflags(write=False)
        self._wrench, self._wrench_step = wrench, self.steps
        return wrench

    def timeseries(self) -> dict[str, np.ndarray]:
        """t, q, dq, tau, x, x_d, K (applied translational stiffness), F_contact; F_d (NaN where the
        reference gave no desired force) when some reference gave one; the law's own channels."""
        arrays = self._rec.arrays()
        if not self._F_d_recorded:
            del arrays["F_d"]
        return arrays

    def open_gripper(self) -> None:
        """Open the gripper: the scene's object held in it (a step hook with `open_gripper`) is released."""
        grippers = [h for h in self.step_hooks if callable(getattr(h, "open_gripper", None))]
        if not grippers:
            raise NotImplementedError(f"the tool {self.tool.name!r} holds nothing a gripper could release "
                                      "(the scene has no held object)")
        for hook in grippers:
            hook.open_gripper()

    # ------------------------------------------------------------------ sensing
    @property
    def force_noise_N(self) -> float:
        """Standard deviation of the wrist sensor's force noise (fixed at construction)."""
        return float(self._noise_std[0])

    @property
    def torque_noise_Nm(self) -> float:
        """Standard deviation of the wrist sensor's torque noise (fixed at construction)."""
        return float(self._noise_std[3])

    def wrench_estimate(self) -> np.ndarray:
        """External wrench on the tool (base frame, force at the TCP) from the wrist F/T sensor.

        The sensor measures the force the flange exerts on the tool (site frame). In a static
        state that is -(tool weight + external force), so F_ext = -F_sensor - m_tool g; torques are
        moved to the TCP. Inertial forces of the tool are not removed (as on a real sensor without
        an acceleration model); Gaussian noise is added.
        """
        noise = self.rng.normal(0.0, 1.0, 6) * self._noise_std
        wrench = np.empty(6)
        R_site, force, torque, site, com, tcp = self._wrist
        _external_wrench(R_site, force, torque, site, com, tcp, self._tool_weight_N, noise, wrench)
        return wrench

    def force_on_tool_truth(self) -> np.ndarray:
        """Ground truth: the total force (N, base frame) the scene applies to the tool, MuJoCo's
        contacts and the step hooks' forces (e.g. a cutting model) alike; what F_contact records."""
        total = self.contact_force_on_tool() if self.data.ncon else np.zeros(3)
        for source in self._force_sources:
            total += source.force_world_N
        return total

    def contact_force_on_tool(self) -> np.ndarray:
        """Ground truth: total contact force (N, base frame) the scene applies to the tool."""
        d, m = self.data, self.model
        total = np.zeros(3)
        if d.ncon == 0 or not self._has_tool_geoms:
            return total
        con = d.contact
        in_a = self._is_tool_geom[con.geom1]
        in_b = self._is_tool_geom[con.geom2]
        touching = np.flatnonzero(in_a != in_b)
        if touching.size == 0:
            return total
        f6 = self._contact_force
        frames = con.frame
        for i in touching.tolist():
            mujoco.mj_contactForce(m, d, i, f6)
            f_world = frames[i].reshape(3, 3).T.dot(f6[:3])  # force on geom2 from geom1, world axes
            total += f_world if in_b[i] else -f_world
        return total

    # ------------------------------------------------------------------ internals
    def _read_q(self) -> np.ndarray:
        if self._contiguous:
            return self._q_view.copy()
        return self.data.qpos[self._qadr].copy()

    def _read_dq(self) -> np.ndarray:
        if self._contiguous:
            return self._dq_view.copy()
        return self.data.qvel[self._dofadr].copy()

    def _record(self, t: float, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> None:
        rec, c = self._rec, self._controller
        i = rec.next_index()
        F_d = c.targets.desired_force_N
        if F_d is None:
            F_d = _NO_FORCE
        else:
            self._F_d_recorded = True
        _record_row(rec.fixed[i], t, q, dq, tau, c.dyn.homogeneous, c.smoother.desired, c.smoother.K,
                    self._law.applied_stiffness_N_m(), F_d, self.force_on_tool_truth())
        if self._law_channels:
            self._law.record(rec.law, i)
