"""A toy control law defined in the tests only: a Cartesian spring on the smoothed reference with
gravity compensation and joint damping, registered with its own mode `toy` (see conftest.py).

    tau = J^T K e + J^T F_ff + g + C dq - d dq          (`enabled: false`: g + C dq - d dq only)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.control.laws import ControlLaw
from skills.control.registry import ControllerMode
from skills.control.settings import Settings, flag, number

TOY_MODE = ControllerMode("toy", source="reference", law="toy", doc="the tests' toy law")


class ToyLaw(ControlLaw):
    """Cartesian spring + gravity compensation + joint damping."""

    name = "toy"

    @dataclass(frozen=True)
    class Config(Settings):
        joint_damping_Nms_rad: float = number(5.0, ge=0.0, doc="joint damping d")
        enabled: bool = flag(True, doc="false: gravity compensation and damping only")

    def reset(self, q: np.ndarray) -> None:
        self.steps = 0

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        ctx = self.context
        dyn, sm = ctx.dynamics, ctx.reference
        dyn.update(q, dq, task_inertia=False)
        self.steps += 1
        tau = dyn.nle - self.config.joint_damping_Nms_rad * dq
        if self.config.enabled:
            H = dyn.homogeneous_rows
            e = np.array(sm.pose_error([H[0][3], H[1][3], H[2][3]], [H[0][:3], H[1][:3], H[2][:3]]))
            F = sm.K.dot(e) + (sm.F if sm.F_active else 0.0)
            tau += dyn.J.T.dot(F)
        return tau
