"""A list of conditions checked in order, as a monitor checks its `abort_if` or `succeed_if`.

`first_holding(ctx)` is the first condition that holds, as calling each one's `holds` in turn gives,
but a run of consecutive conditions that are fixed limits on the same quantity of the instant
(`Condition.threshold()`, e.g. `{force_above: 100}, {force_above: 120}`) reads that quantity once and
compares it with the run's lowest `above` and highest `below` limit, so a monitor of 100 force limits
costs one force read and two comparisons per tick while none of them holds.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from executive.conditions import Condition


class _Run:
    """Consecutive conditions with fixed limits on one quantity, in their order."""

    def __init__(self, quantity: Any, read: Any) -> None:
        self.quantity, self.read = quantity, read
        self.members: list[tuple[Condition, bool, float]] = []
        self.lowest_above = math.inf
        self.highest_below = -math.inf

    def add(self, condition: Condition, above: bool, limit: float) -> None:
        self.members.append((condition, above, limit))
        if above:
            self.lowest_above = min(self.lowest_above, limit)
        else:
            self.highest_below = max(self.highest_below, limit)

    def first_holding(self, ctx: Any) -> Condition | None:
        value = self.read(ctx)
        if not (value > self.lowest_above or value < self.highest_below):
            return None
        for condition, above, limit in self.members:
            if (value > limit) if above else (value < limit):
                return condition
        return None  # not reached: some member's limit is the one crossed


class ConditionList:
    """`conditions` checked in order; runs of fixed limits on one quantity read it once per check."""

    def __init__(self, conditions: Iterable[Condition]) -> None:
        self.conditions = list(conditions)
        self._steps: list[Condition | _Run] = []
        for condition in self.conditions:
            threshold = condition.threshold()
            if threshold is None:
                self._steps.append(condition)
                continue
            last = self._steps[-1] if self._steps else None
            if type(last) is not _Run or last.quantity != threshold.quantity:
                last = _Run(threshold.quantity, threshold.read)
                self._steps.append(last)
            last.add(condition, threshold.above, threshold.limit)

    def first_holding(self, ctx: Any) -> Condition | None:
        """The first condition that holds now, or None."""
        for step in self._steps:
            if type(step) is _Run:
                found = step.first_holding(ctx)
                if found is not None:
                    return found
            elif step.holds(ctx):
                return step
        return None
