"""Conditions made of conditions: not, all, any."""

from __future__ import annotations

from typing import Any

from skills.conditions.base import Condition, register_condition
from skills.params import Param


@register_condition
class Not(Condition):
    kind = "not"
    doc = "Holds when the inner condition does not."
    syntax = "{not: {exists: target}}"
    params = (Param("condition", "condition", doc="the inner condition"),)
    shorthand = "condition"

    def __init__(self, condition: Condition) -> None:
        self.inner = condition

    def holds(self, ctx: Any) -> bool:
        return not self.inner.holds(ctx)

    def reset(self) -> None:
        self.inner.reset()

    @property
    def keeps_state(self) -> bool:
        return self.inner.keeps_state

    def reason(self, ctx: Any) -> str:
        return f"not ({self.inner.describe()})"

    def describe(self) -> str:
        return f"not ({self.inner.describe()})"


class _Combination(Condition):
    params = (Param("conditions", "conditions", doc="the listed conditions (at least one)"),)
    shorthand = "conditions"

    def __init__(self, conditions: list[Condition]) -> None:
        self.inner = list(conditions)

    def reset(self) -> None:
        for condition in self.inner:
            condition.reset()

    @property
    def keeps_state(self) -> bool:
        return any(c.keeps_state for c in self.inner)


@register_condition
class AllOf(_Combination):
    kind = "all"
    doc = "Holds when every listed condition holds."
    syntax = "{all: [{exists: target}, {force_below: 5}]}"

    def holds(self, ctx: Any) -> bool:
        return all(c.holds(ctx) for c in self.inner)

    def reason(self, ctx: Any) -> str:
        return " and ".join(c.reason(ctx) for c in self.inner)

    def describe(self) -> str:
        return "all(" + "; ".join(c.describe() for c in self.inner) + ")"


@register_condition
class AnyOf(_Combination):
    kind = "any"
    doc = "Holds when at least one listed condition holds."
    syntax = "{any: [{force_above: 60}, {left_workspace: board}]}"

    def holds(self, ctx: Any) -> bool:
        return any(c.holds(ctx) for c in self.inner)

    def reason(self, ctx: Any) -> str:
        return next(c.reason(ctx) for c in self.inner if c.holds(ctx))

    def describe(self) -> str:
        return "any(" + "; ".join(c.describe() for c in self.inner) + ")"
