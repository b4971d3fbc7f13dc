"""The robot backend interface the controller and skills consume (simulated or real robot).

The backend hosts the shared controller and runs it at the control rate (1 kHz). It offers only
what a real robot has: joint states, commanded torques, an estimated external wrench at the tool.
Ground truth of a simulator (contact forces, object state) is recorded for metrics, never exposed
through `state()`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RobotState:
    """One sample of what the robot reports. Poses and wrenches in the base frame."""

    t_s: float
    q: np.ndarray
    dq: np.ndarray
    tau_commanded_Nm: np.ndarray
    tool_position_m: np.ndarray
    tool_orientation_wxyz: np.ndarray
    tool_twist: np.ndarray
    """6: linear m/s then angular rad/s."""
    wrench_external: np.ndarray
    """6: estimated force N then torque N m that the environment applies to the tool."""


class RobotBackend(ABC):
    """A torque-controlled arm with a hosted impedance controller and a clock."""

    dt_s: float
    """Control period (1 ms)."""

    @property
    @abstractmethod
    def controller(self):
        """The shared impedance controller (skills set its reference, never torques)."""

    @abstractmethod
    def state(self) -> RobotState:
        """Latest robot state."""

    def external_wrench(self) -> np.ndarray:
        """`state().wrench_external`: the same sample; a backend may give it without the rest of the
        state (a force limit checked at every tick needs only this)."""
        return self.state().wrench_external

    @abstractmethod
    def now_s(self) -> float:
        """The backend's clock (simulated time in simulation)."""

    @abstractmethod
    def advance(self, duration_s: float) -> None:
        """Run the control loop (controller + physics or robot) for `duration_s` of robot time."""

    @abstractmethod
    def timeseries(self) -> dict[str, np.ndarray]:
        """Recorded signals for the run folder: t, q, dq, tau, x, x_d, K, F_contact (see DESIGN.md)."""

    def open_gripper(self) -> None:
        """Open the tool's gripper, releasing what it holds. A robot whose tool has no gripper raises
        NotImplementedError saying so."""
        raise NotImplementedError(f"{type(self).__name__}: this robot's tool has no gripper to open")
