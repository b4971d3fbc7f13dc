"""Parsing conditions: `{KIND: BODY}` (or a bare KIND) into a checked `Condition` object.

The condition kinds, their parameters and what they check live outside the executive
(`skills.conditions` and the task packages); this module reads a YAML condition against the kind's
declared parameters with the same code as every other field of a tree (`executive.parameters`).
"""

from __future__ import annotations

from typing import Any

from executive.errors import Location, Problems, did_you_mean
from executive.parameters import Collected, ParamParser, show
from executive.parameters import owner as owner_of
from executive.source import SourceMap, location_of
from skills.conditions.base import Condition, ConditionError, condition_types, register_condition

__all__ = [
    "Condition",
    "ConditionError",
    "condition_types",
    "parse_condition",
    "register_condition",
]

_MAPPING_TYPES = ("condition", "mapping")
"""Shorthand parameter types whose value is itself a mapping (`{not: {exists: target}}`)."""


def parse_condition(
    data: Any, loc: Location, problems: Problems, parser: ParamParser | None = None
) -> Condition | None:
    """Parse `{KIND: BODY}` (or a bare KIND for kinds without required parameters); None on problems."""
    parser = parser or ParamParser(problems)
    loc = location_of(data, loc)
    kinds = parser.condition_kinds()
    if isinstance(data, str):
        cls = kinds.get(data)
        if cls is None:
            problems.add(loc, f"unknown condition '{data}'", did_you_mean(data, kinds, "hybridtree nodes"))
            return None
        if not cls.bare:
            problems.add(loc, f"condition '{data}' needs a value", f"write it as {cls.syntax}")
            return None
        body, key_loc, body_loc = None, loc, loc
    elif isinstance(data, dict) and len(data) == 1:
        ((kind, body),) = data.items()
        key_loc = data.where_key(kind) if isinstance(data, SourceMap) else loc
        body_loc = data.where(kind) if isinstance(data, SourceMap) else loc
        cls = kinds.get(kind)
        if cls is None:
            problems.add(
                key_loc, f"unknown condition '{kind}'", did_you_mean(kind, kinds, "hybridtree nodes")
            )
            return None
    else:
        problems.add(
            loc,
            f"a condition must be a one-key mapping like {{force_above: 60}}, got {show(data)}",
            "known conditions: " + ", ".join(sorted(kinds)),
        )
        return None
    fields = _fields(cls, body, body_loc, problems)
    if fields is None:
        return None
    owner = owner_of("condition", cls.kind, cls.syntax)
    collected = Collected()
    values = parser.fields(owner, cls.params, fields, body_loc, key_loc, collected)
    if values is None or not parser.report(owner, cls.check(values), fields, body_loc):
        return None
    condition = cls(**values)
    condition.loc = loc
    condition.read_keys = collected.reads
    condition.number_keys = collected.number_reads
    condition.checked_keys = collected.checked_reads
    return condition


def _fields(cls: type[Condition], body: Any, loc: Location, problems: Problems) -> dict | None:
    """The body as a mapping of parameters: a shorthand body fills the shorthand parameter."""
    if body is None:
        return SourceMap()
    shorthand = next((p for p in cls.params if p.name == cls.shorthand), None)
    if shorthand is not None and (not isinstance(body, dict) or shorthand.type in _MAPPING_TYPES):
        return {shorthand.name: body}
    if isinstance(body, dict):
        return body
    required = [p.name for p in cls.params if p.required]
    problems.add(
        loc,
        f"'{cls.kind}' needs a mapping with {', '.join(required) or 'its parameters'}, got {show(body)}",
        f"write it as {cls.syntax}",
    )
    return None
