"""The toy task's condition: the pad pushes the tool up with at least a given force."""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.conditions.base import Condition, register_condition, robot_state
from skills.params import Param


@register_condition
class ToyPressed(Condition):
    kind = "toy_pressed"
    doc = "Test task: the estimated upward force on the tool is at least force_N."
    syntax = "{toy_pressed: 5}"
    params = (Param("force_N", "float", unit="N", min=0.0, ref=True, doc="upward force"),)
    shorthand = "force_N"

    def __init__(self, force_N: float) -> None:
        self.force_N = force_N

    def holds(self, ctx: Any) -> bool:
        up = float(np.asarray(robot_state(ctx, self.kind).wrench_external)[2])
        return up >= self.number("force_N", self.force_N, ctx)
