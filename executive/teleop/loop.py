"""The teleoperation loop: device -> desired pose (paper 001 Eq. 32-33) -> shared controller, per tick.

Modes (the device's buttons switch them; button presses are edges):
  teleoperation   the desired pose moves by the device's displacement, Delta Z = [Delta P, Delta R]
                  = [v_max * twist_linear, w_max * twist_angular] * dt in the base frame (Eq. 32),
                  held with the panel's stiffness and damping;
  autonomous      the tree runs (from its start each time this mode is entered; leaving it halts
                  the tree and the controller holds) and its skills command the pose (Eq. 33);
  collaboration   as teleoperation, but the axes whose panel stiffness is zero, and the
                  `free_axes`, have no stiffness: an on-site person moves the tool along them, and
                  the desired pose follows the measured one there (so leaving the mode does not
                  pull the tool back).
Button 1: teleoperation <-> autonomous; button 2: collaboration on / off.

Every tick is recorded: the commanded pose (the reference sent to the controller: the impedance
equilibrium the operator demonstrates), its stiffness, the estimated contact force, and the device's
input (so the scripted operator can replay it).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, TextIO

import numpy as np
from py_trees.common import Status

from executive.teleop.device import DeviceInput, InputDevice
from executive.teleop.panel import ControllerPanel
from skills.control.reference import ImpedanceReference
from skills.control.rotations import rotation_from_wxyz, wxyz_from_rotation

MODES = ("teleoperation", "autonomous", "collaboration")
_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class TeleopParams:
    speed_m_s: float = 0.1
    """Desired-pose speed at full device deflection."""
    angular_speed_rad_s: float = 0.5
    free_axes: tuple[str, ...] = ("x",)
    """Axes without stiffness in collaboration mode (besides those the panel set to zero)."""
    realtime: bool = True
    """Pace the simulation at wall-clock speed (an operator in the loop); False: as fast as possible."""
    max_time_s: float = 600.0


@dataclass
class TeleopRecord:
    t: list[float] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    K: list[np.ndarray] = field(default_factory=list)
    F: list[np.ndarray] = field(default_factory=list)
    x_measured: list[np.ndarray] = field(default_factory=list)
    mode: list[str] = field(default_factory=list)
    inputs: list[tuple[float, DeviceInput]] = field(default_factory=list)


def _rotation_exp(r: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1.0 - np.cos(angle)) * Kx @ Kx


class TeleopLoop:
    """One teleoperation session on a robot backend (see module doc)."""

    def __init__(
        self,
        robot: Any,
        device: InputDevice,
        built: Any,
        params: TeleopParams,
        tick_hz: float = 100.0,
        panel: ControllerPanel | None = None,
        stream: TextIO | None = None,
    ) -> None:
        self.robot, self.device, self.built, self.params = robot, device, built, params
        self.dt = 1.0 / tick_hz
        self.panel = panel or ControllerPanel()
        self.stream = stream
        self.mode = "teleoperation"
        self.record = TeleopRecord()
        self.tree_status = "not run"
        self._prev_buttons = (False, False)
        state = robot.state()
        self.p_d = np.asarray(state.tool_position_m, dtype=float).copy()
        self.R_d = rotation_from_wxyz(np.asarray(state.tool_orientation_wxyz, dtype=float))
        self.v_d = np.zeros(6)

    # ------------------------------------------------------------------ modes
    def _switch(self, mode: str) -> None:
        if mode == self.mode:
            return
        if self.mode == "autonomous":
            self.built.root.stop(Status.INVALID)
            self.robot.controller.hold()
        state = self.robot.state()
        self.p_d = np.asarray(state.tool_position_m, dtype=float).copy()
        self.R_d = rotation_from_wxyz(np.asarray(state.tool_orientation_wxyz, dtype=float))
        self.mode = mode

    def _buttons(self, inp: DeviceInput) -> None:
        b1 = inp.buttons[0] and not self._prev_buttons[0]
        b2 = inp.buttons[1] and not self._prev_buttons[1]
        self._prev_buttons = inp.buttons
        if b1:
            self._switch("autonomous" if self.mode != "autonomous" else "teleoperation")
        if b2:
            self._switch("collaboration" if self.mode != "collaboration" else "teleoperation")

    def free_axes(self) -> list[int]:
        free = {i for i in range(3) if self.panel.stiffness_N_m[i] == 0.0}
        if self.mode == "collaboration":
            free |= {_AXES[a] for a in self.params.free_axes}
        return sorted(free)

    # ------------------------------------------------------------------ one tick
    def _teleoperate(self, inp: DeviceInput) -> None:
        tw = np.asarray(inp.twist, dtype=float)
        v = self.params.speed_m_s * tw[:3]
        w = self.params.angular_speed_rad_s * tw[3:]
        self.p_d = self.p_d + v * self.dt  # Eq. 32: Delta P
        self.R_d = _rotation_exp(w * self.dt) @ self.R_d  # Delta R, base frame
        K = self.panel.stiffness_N_m.copy()
        free = self.free_axes()
        if free:
            x = np.asarray(self.robot.state().tool_position_m, dtype=float)
            self.p_d[free] = x[free]
            v[free] = 0.0
            K[free] = 0.0
        self.robot.controller.set_reference(
            ImpedanceReference(
                position_m=self.p_d.copy(),
                orientation_wxyz=wxyz_from_rotation(self.R_d),
                linear_velocity_m_s=v,
                angular_velocity_rad_s=w,
                stiffness_translational_N_m=np.diag(K),
                stiffness_rotational_Nm_rad=np.eye(3) * self.panel.stiffness_rot_Nm_rad,
                damping_translational_N_s_m=np.diag(self.panel.damping_N_s_m),
            )
        )

    def tick(self, t_s: float) -> bool:
        """One tick; False when the session ends (device finished or quit)."""
        inp = self.device.read(t_s)
        self.record.inputs.append((t_s, inp))
        for command in inp.commands:
            self.panel.apply(command)
        self._buttons(inp)
        if self.mode == "autonomous":
            self.built.root.tick_once()
            if self.built.root.status in (Status.SUCCESS, Status.FAILURE):
                self.tree_status = self.built.root.status.name
                self._switch("teleoperation")
        if self.mode != "autonomous":
            self._teleoperate(inp)
        self._record(t_s)
        return not ("quit" in inp.commands or self.device.finished)

    def _record(self, t_s: float) -> None:
        ref = self.robot.controller.reference
        state = self.robot.state()
        r = self.record
        r.t.append(t_s)
        r.x.append(
            np.asarray(ref.position_m, dtype=float).copy()
            if ref is not None
            else state.tool_position_m.copy()
        )
        r.q.append(
            np.asarray(ref.orientation_wxyz if ref is not None else state.tool_orientation_wxyz, dtype=float)
            / np.linalg.norm(ref.orientation_wxyz if ref is not None else state.tool_orientation_wxyz)
        )
        r.K.append(np.asarray(self.robot.controller.stiffness_translational_N_m, dtype=float).copy())
        r.F.append(np.asarray(state.wrench_external[:3], dtype=float).copy())
        r.x_measured.append(np.asarray(state.tool_position_m, dtype=float).copy())
        r.mode.append(self.mode)

    def run(self) -> TeleopRecord:
        """Tick until the device ends the session or max_time_s; the panel refreshes at 10 Hz."""
        start_wall, start_sim = time.perf_counter(), self.robot.now_s()
        next_panel = 0.0
        while True:
            t = self.robot.now_s() - start_sim
            if not self.tick(t) or t >= self.params.max_time_s:
                break
            self.robot.advance(self.dt)
            if self.params.realtime:
                ahead = (self.robot.now_s() - start_sim) - (time.perf_counter() - start_wall)
                if ahead > 0:
                    time.sleep(ahead)
            if self.stream is not None and t >= next_panel:
                next_panel = t + 0.1
                state = self.robot.state()
                self.panel.show(
                    self.stream,
                    self.panel.line(
                        self.mode,
                        t,
                        state.wrench_external[:3],
                        np.diag(self.robot.controller.stiffness_translational_N_m),
                    ),
                )
        if self.stream is not None:
            self.stream.write("\n")
        return self.record
