"""The run protocol: the contract between a controller comparison and the skills that support it.

`hybridtree compare --protocol paper` runs every mode through the same action: a skill that supports
the protocol does not stop when it recognises its goal but holds its action to its own fixed end, and
records on the blackboard, under `ACTION_KEY`, when the action started, when the goal was recognised
and when the action ended. The comparison reads that record from each run's report and measures every
mode over one common window (`executive.protocol`). Under the default protocol (`tree`) nothing
changes: the skill ends as the tree says and records nothing.

The run parameter `PROTOCOL_PARAM` (`params.protocol` of the run) selects the protocol; skills read it
from `ctx.params`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

PROTOCOL_PARAM = "protocol"
"""The run parameter naming the protocol ('tree' or 'paper')."""

TREE = "tree"
PAPER = "paper"
PROTOCOLS = (TREE, PAPER)

ACTION_KEY = "action_window"
"""Blackboard key of the action record (`ActionRecord` as a mapping) a skill writes under `paper`."""


def holds_action(params: Mapping[str, Any]) -> bool:
    """Whether the run's protocol asks skills to hold their action to its fixed end."""
    return params.get(PROTOCOL_PARAM) == PAPER


@dataclass
class ActionRecord:
    """When one skill's action started, reached its goal and ended (simulated time, s), and the
    task's rule for the common window: the window ends `hold_s` after the latest goal among the
    compared modes; `hold_sensitivity_s` are the holds the comparison also reports, so that a reader
    sees how much of the result is the window."""

    start_s: float
    hold_s: float
    hold_sensitivity_s: list[float] = field(default_factory=list)
    goal_s: float | None = None
    goal_onset_s: float | None = None
    """When the observations the goal was recognised from began (e.g. the blade's board contact, a
    dwell before its recognition); the phases before and after the goal split here (None: goal_s)."""
    end_s: float | None = None
    goal: str = "goal"
    """What the goal is, in the task's words (e.g. 'cut through'), for the comparison's tables."""
    after_goal: str = "after the goal"
    """What the phase after the goal is, in the task's words (e.g. 'board phase')."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)
