"""Parsing conditions: `{KIND: BODY}` (or a bare KIND) into a checked `Condition` object.

The condition kinds, their parameters and what they check live outside the executive
(`skills.conditions` and the task packages); this module reads a YAML condition against the kind's
declared parameters with the same code as every other field of a tree (`executive.parameters`).
"""

from __future__ import annotations

from typing import Any

from executive.errors import Location, Problems, did_you_mean
from executive.parameters import STRUCTURES, Collected, ParamParser, show, value_location
from executive.parameters import owner as owner_of
from executive.source import SourceMap
from skills.conditions.base import Condition, ConditionError, condition_types, register_condition
from skills.params import Ref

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
    loc = getattr(data, "loc", loc)  # `location_of`
    kinds = parser._condition_kinds or parser.condition_kinds()
    if isinstance(data, str):
        cls = kinds.get(data)
        if cls is None:
            problems.add(loc, f"unknown condition '{data}'", did_you_mean(data, kinds, "hybridtree nodes"))
            return None
        if not cls.bare:
            problems.add(loc, f"condition '{data}' needs a value", f"write it as {cls.syntax}")
            return None
        kind, body, body_loc = data, None, loc
    elif isinstance(data, dict) and len(data) == 1:
        ((kind, body),) = data.items()
        body_loc = None  # `_body_location`, made where it is used
        cls = kinds.get(kind)
        if cls is None:
            problems.add(
                _key_location(data, kind, loc), f"unknown condition '{kind}'",
                did_you_mean(kind, kinds, "hybridtree nodes"),
            )
            return None
    else:
        problems.add(
            loc,
            f"a condition must be a one-key mapping like {{force_above: 60}}, got {show(data)}",
            "known conditions: " + ", ".join(sorted(kinds)),
        )
        return None
    shorthand, templated = _declaration(cls)
    if shorthand is None and isinstance(body, dict):
        fields = body  # what `_fields` gives, in the common case
    else:
        if body_loc is None:
            body_loc = _body_location(data, kind, loc)
        fields = _fields(cls, body, body_loc, problems, shorthand)
        if fields is None:
            return None
    content = _content(cls, fields) if templated else None
    if content is not None:
        template = parser.condition_templates.get(content)
        if template is not None:
            return template.instance(loc, fields, body_loc, data, kind)
    if body_loc is None:
        body_loc = _body_location(data, kind, loc)
    owner = owner_of("condition", cls.kind, cls.syntax)
    collected = Collected()
    values = parser.fields(owner, cls.params, fields, body_loc, _key_location(data, kind, loc), collected)
    if values is None or not parser.report(owner, cls.check(values), fields, body_loc):
        return None
    condition = cls(**values)
    condition.loc = loc
    condition.read_keys = collected.reads
    condition.number_keys = collected.number_reads
    condition.checked_keys = collected.checked_reads
    if content is not None:
        template = _Template.of(cls, values, collected, fields, body_loc)
        if template is not None:
            parser.condition_templates[content] = template
    return condition


def _body_location(data: Any, kind: Any, loc: Location) -> Location:
    """Where the body of condition `{kind: BODY}` is written."""
    return data.where(kind) if isinstance(data, SourceMap) else loc


def _key_location(data: Any, kind: Any, loc: Location) -> Location:
    """Where the condition's kind is written (asked for only where it is used: a reused parse does
    not need it)."""
    return data.where_key(kind) if isinstance(data, SourceMap) else loc


_SCALARS = frozenset((str, int, float, bool, type(None)))
_UNTEMPLATED = frozenset(("condition", "conditions", "model", *STRUCTURES))
"""Parameter types whose parse holds other conditions or nodes, or reads files: not reused."""
_BODY = object()
"""`_Template`'s place for a location that is the body's own (a default read)."""


_DECLARATIONS: dict[type[Condition], tuple[Any, Any, tuple[Any, bool]]] = {}


def _declaration(cls: type[Condition]) -> tuple[Any, bool]:
    """(the shorthand parameter or None, whether a parse may be reused) of condition kind `cls`,
    computed once per kind (and again if its parameters are replaced)."""
    found = _DECLARATIONS.get(cls)
    if found is not None and found[0] is cls.params and found[1] is cls.shorthand:
        return found[2]
    shorthand = next((p for p in cls.params if p.name == cls.shorthand), None)
    templated = not any(p.type in _UNTEMPLATED for p in cls.params)
    _DECLARATIONS[cls] = (cls.params, cls.shorthand, (shorthand, templated))
    return shorthand, templated


def _content(cls: type[Condition], fields: dict) -> tuple | None:
    """What the parse of a condition depends on besides locations, when it may be reused: a body of
    plain scalars (each with its type, and a float's text so that -0.0 is not 0.0) of a kind whose
    parameters hold no conditions and name no files (`_declaration`); else None."""
    items = []
    for key, value in fields.items():
        kind = value.__class__
        if kind not in _SCALARS:
            return None
        items.append((key, kind, value, repr(value)) if kind is float else (key, kind, value))
    return cls, fields.__class__, tuple(items)


class _Template:
    """A parsed condition to make again for the same content written elsewhere: its values and the
    keys it reads, each with the place in the body its location came from (a field or the body)."""

    def __init__(self, cls: type[Condition], values: dict[str, Any], reads: list, number_reads: list,
                 checked_reads: list) -> None:
        self.cls, self.values = cls, values
        self.refs = tuple(name for name, value in values.items() if type(value) is Ref)
        """The values that are references: each condition gets its own `Ref`s."""
        places: list[Any] = []
        """The distinct places the locations of the reads come from, in order of first use."""
        lists = []
        for found in (reads, number_reads, checked_reads):
            entries = []
            for key, place, *rest in found:
                if place not in places:
                    places.append(place)
                entries.append((key, places.index(place), tuple(rest)))
            lists.append(tuple(entries))
        self.places = tuple(places)
        self.reads, self.number_reads, self.checked_reads = lists

    @classmethod
    def of(cls, kind: type[Condition], values: dict[str, Any], collected: Collected, fields: dict,
           body_loc: Location) -> _Template | None:
        """The template of a condition parsed from `fields`, or None when one of its values may be
        changed in place or one of its read locations is not a field's or the body's."""
        defaults = {p.name: p.default for p in kind.params}
        for name, value in values.items():
            if type(value) not in _SCALARS and type(value) is not Ref and value is not defaults[name]:
                return None
        places = {id(value_location(fields, name, body_loc)): name for name in reversed(list(fields))}
        places.setdefault(id(body_loc), _BODY)
        lists = []
        for found in (collected.reads, collected.number_reads, collected.checked_reads):
            entries = []
            for key, loc, *rest in found:
                place = places.get(id(loc))
                if place is None:
                    return None
                entries.append((key, place, *rest))
            lists.append(entries)
        return cls(kind, values, *lists)

    def instance(
        self, loc: Location, fields: dict, body_loc: Location | None, data: Any, kind: Any
    ) -> Condition:
        """The condition as `parse_condition` makes it from `fields` at `loc` (written as `data`, whose
        body is at `body_loc`; None: not asked for yet, `_body_location`)."""
        values = self.values
        if self.refs:
            values = dict(values)
            for name in self.refs:
                values[name] = Ref(values[name].key)
        condition = self.cls(**values)
        condition.loc = loc
        located = isinstance(fields, SourceMap)
        locs = []
        for place in self.places:  # `value_location`
            if place is not _BODY and located and place in fields:
                locs.append(fields.where(place))
                continue
            if body_loc is None:
                body_loc = _body_location(data, kind, loc)
            locs.append(body_loc)
        reads, number_reads, checked_reads = self.reads, self.number_reads, self.checked_reads
        condition.read_keys = [(key, locs[at], *rest) for key, at, rest in reads] if reads else []
        condition.number_keys = (
            [(key, locs[at], *rest) for key, at, rest in number_reads] if number_reads else [])
        condition.checked_keys = (
            [(key, locs[at], *rest) for key, at, rest in checked_reads] if checked_reads else [])
        return condition


def _fields(
    cls: type[Condition], body: Any, loc: Location, problems: Problems, shorthand: Any
) -> dict | None:
    """The body as a mapping of parameters: a shorthand body fills the shorthand parameter (the kind's,
    from `_declaration`)."""
    if body is None:
        return SourceMap()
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
