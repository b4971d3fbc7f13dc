"""Conditions on blackboard values: compare, equals, in, exists."""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any

from skills.conditions.base import Condition, register_condition
from skills.params import Param, Ref, is_number, resolve

OPERATORS: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
}

_KEY = Param("key", "read", doc="the blackboard key (or a dotted field of one)")


def _is_number(value: Any) -> bool:
    return is_number(value)


@register_condition
class Compare(Condition):
    kind = "compare"
    doc = "A numeric blackboard value compared with a threshold (number or key); op one of < <= > >= == !=."
    syntax = "{compare: {key: target.width_m, op: '>', value: 0.04}}"
    params = (
        _KEY,
        Param("op", "str", choices=tuple(OPERATORS), doc="comparison (quote it in YAML: op: '>')"),
        Param("value", "float", ref=True, doc="the threshold"),
    )

    def __init__(self, key: str, op: str, value: float | Ref) -> None:
        self.key, self.op, self.value = key, op, value
        self._compare = OPERATORS[op]

    def holds(self, ctx: Any) -> bool:
        left = ctx.blackboard.get(self.key)
        right = resolve(self.value, ctx.blackboard)
        if not _is_number(left) or not _is_number(right):
            return False
        return bool(self._compare(left, right))

    def reason(self, ctx: Any) -> str:
        return (
            f"{self.key} = {ctx.blackboard.get(self.key)!r} {self.op} {resolve(self.value, ctx.blackboard)!r}"
        )

    def describe(self) -> str:
        value = self.value.key if isinstance(self.value, Ref) else f"{self.value:g}"
        return f"{self.key} {self.op} {value}"

    def number_reads(self) -> list[tuple[str, Any, Any]]:
        return [(key, loc, None) for key, loc in self.reads()]  # the key holds a number too


@register_condition
class Equals(Condition):
    kind = "equals"
    doc = "A blackboard value equals a given value (string, number or bool)."
    syntax = "{equals: {key: target.class, value: carrot}}"
    params = (_KEY, Param("value", "any", doc="the value it must equal"))

    def __init__(self, key: str, value: Any) -> None:
        self.key, self.value = key, value

    def holds(self, ctx: Any) -> bool:
        return ctx.blackboard.get(self.key) == self.value

    def reason(self, ctx: Any) -> str:
        return f"{self.key} == {self.value!r}"

    def describe(self) -> str:
        return f"{self.key} == {self.value!r}"


@register_condition
class InSet(Condition):
    kind = "in"
    doc = "A blackboard value is one of a set of values."
    syntax = "{in: {key: target.class, values: [carrot, potato]}}"
    params = (_KEY, Param("values", "values", doc="the allowed values"))

    def __init__(self, key: str, values: list[Any]) -> None:
        self.key, self.values = key, list(values)

    def holds(self, ctx: Any) -> bool:
        value = ctx.blackboard.get(self.key)
        return any(value == v for v in self.values) if not isinstance(value, dict | list) else False

    def reason(self, ctx: Any) -> str:
        return f"{self.key} = {ctx.blackboard.get(self.key)!r} is in {self.values}"

    def describe(self) -> str:
        return f"{self.key} in {self.values}"


@register_condition
class Exists(Condition):
    kind = "exists"
    doc = "A blackboard key (or a dotted field of one) has been written."
    syntax = "{exists: target.cut_point}"
    params = (_KEY,)
    shorthand = "key"

    def __init__(self, key: str) -> None:
        self.key = key

    def holds(self, ctx: Any) -> bool:
        return ctx.blackboard.exists(self.key)

    def reason(self, ctx: Any) -> str:
        return f"{self.key} exists"

    def describe(self) -> str:
        return f"exists {self.key}"
