"""The `cut_through` condition: the knife is through the object, judged from observable signals only.

Reads the robot's state (tool height, estimated external wrench, tool velocity) and the detection on
the blackboard (its box centre gives the board height) and feeds `skills.cutting.cut_through`'s
detector: blade at board height, upward board force, blade stopped, for a dwell time. The simulator's
crack depth is never read (it serves the metrics only).

Under the comparison's paper protocol (`skills.protocol`) the condition never holds: the cutting skill
holds the action to its fixed end and judges the cut itself, so a monitor's `succeed_if: cut_through`
must not end the action at the cut-through.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.conditions.base import Condition, ConditionError, register_condition, robot_state
from skills.cutting.cut_through import CutThroughDetector, CutThroughParams, board_height_m
from skills.params import Param
from skills.protocol import holds_action

_DEFAULTS = CutThroughParams()


@register_condition
class CutThrough(Condition):
    kind = "cut_through"
    doc = (
        "The cut is through (observable signals only): the blade is at the board height (from the detection "
        "`target`), the board pushes it up with at least force_min_N and it has stopped, for dwell_s."
    )
    syntax = "cut_through or {cut_through: {target: target, tolerance_m: 0.0015, force_min_N: 3}}"
    params = (
        Param(
            "target", "read", default="target", doc="the detection record (its box gives the board height)"
        ),
        Param(
            "tolerance_m",
            "float",
            default=_DEFAULTS.tolerance_m,
            unit="m",
            min=0.0,
            doc="blade within this height of the board",
        ),
        Param(
            "force_min_N",
            "float",
            default=_DEFAULTS.force_min_N,
            unit="N",
            min=0.0,
            doc="upward force of the board on the blade at least this",
        ),
        Param(
            "speed_max_m_s",
            "float",
            default=_DEFAULTS.speed_max_m_s,
            unit="m/s",
            min=0.0,
            doc="the blade's vertical speed at most this",
        ),
        Param(
            "dwell_s",
            "float",
            default=_DEFAULTS.dwell_s,
            unit="s",
            min=0.0,
            doc="the signature lasts this long",
        ),
    )
    bare = True

    def __init__(
        self,
        target: str = "target",
        tolerance_m: float = _DEFAULTS.tolerance_m,
        force_min_N: float = _DEFAULTS.force_min_N,
        speed_max_m_s: float = _DEFAULTS.speed_max_m_s,
        dwell_s: float = _DEFAULTS.dwell_s,
    ) -> None:
        self.target_key = target
        self.detector = CutThroughDetector(CutThroughParams(tolerance_m, force_min_N, speed_max_m_s, dwell_s))

    def reset(self) -> None:
        self.detector.reset()

    @property
    def keeps_state(self) -> bool:
        return self.detector.params.dwell_s > 0

    def holds(self, ctx: Any) -> bool:
        if holds_action(getattr(ctx, "params", None) or {}):
            return False
        state = robot_state(ctx, self.kind)
        target = ctx.blackboard.get(self.target_key)
        try:
            board_z = board_height_m(target)
        except ValueError as exc:
            raise ConditionError(f"cut_through: blackboard '{self.target_key}': {exc}") from None
        return self.detector.update(
            float(ctx.clock.now_s()),
            float(np.asarray(state.tool_position_m)[2]),
            board_z,
            float(np.asarray(state.wrench_external)[2]),
            float(np.asarray(state.tool_twist)[2]),
        )

    def reason(self, ctx: Any) -> str:
        return f"cut through: {self.detector.last}"

    def describe(self) -> str:
        return "cut_through"
