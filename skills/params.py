"""One parameter vocabulary: what a skill, a condition or a built-in node type declares about its fields.

A `Param` names a field, its type, default, unit, bounds, choices and doc. The executive parses every
field of a tree (built-in node fields, skill parameters, condition parameters) with one code path
against these declarations, so the three speak one language in YAML, in error messages, in
`hybridtree nodes` and in the README's reference tables.

A parameter declared with `ref=True` also accepts a blackboard key ("target.cut_point" or
`{ref: KEY}`), kept as a `Ref` and resolved when the node runs.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "KEY_PATTERN",
    "PARAM_TYPES",
    "REQUIRED",
    "Param",
    "ParamProblem",
    "Ref",
    "is_key",
    "is_number",
    "resolve",
]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a parameter that the YAML must give."""

KEY_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*$"
"""A blackboard key: names separated by dots ("target", "target.cut_point")."""
_KEY = re.compile(KEY_PATTERN)


def is_key(value: Any) -> bool:
    """True if `value` is a blackboard key name."""
    return isinstance(value, str) and _KEY.match(value) is not None


def is_number(value: Any) -> bool:
    """A finite int or float (not a bool); an integer too large for a float (10**400) is not finite."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


PARAM_TYPES: dict[str, str] = {
    "float": "number",
    "int": "integer",
    "bool": "true/false",
    "str": "text",
    "vec3": "3 numbers",
    "quat": "4 numbers w x y z",
    "floats": "list of numbers",
    "strs": "list of names",
    "values": "list of plain values",
    "mapping": "mapping",
    "any": "any YAML value",
    "model": "model name TASK/NAME",
    "key": "blackboard key written",
    "read": "blackboard key read",
    "condition": "a condition",
    "conditions": "list of conditions",
    "node": "one child node",
    "nodes": "list of child nodes",
    "decision": "decision tree",
    "strategies": "mapping name -> node",
    "states": "mapping name -> state",
}
"""Parameter types and how the reference tables name them.

float/int/bool/str: scalars. vec3: 3 floats; quat: 4 floats, w x y z; floats/strs/values: lists.
model: a trained model name TASK/NAME such as "cutting/slice", checked against the model store when
the tree is loaded (files NAME_PART.npz for each of the Param's `parts`, else NAME.npz); its `choices`
are words accepted besides model names, which the skill resolves itself (e.g. "auto").
key: a blackboard key the node *writes* (`out: target`); read: a blackboard key the node reads.
condition(s), node(s), decision, strategies, states: the tree language's structures (see README).
"""


@dataclass(frozen=True)
class Param:
    """One declared field (name, type, default, unit, bounds, choices, doc).

    min/max bound a number, or each number of a vec3 / floats; every number is finite. parts: for a
    model parameter, the files a model name stands for (NAME_PART.npz each; empty: NAME.npz).
    check: for a `read` parameter, what the value read from the blackboard must be: a function that
    returns None for a good value, else what is wrong with it; applied at validation to values known
    then (initial blackboard, params) and by the node when it reads the key.
    """

    name: str
    type: str
    default: Any = REQUIRED
    doc: str = ""
    unit: str = ""
    min: float | None = None
    max: float | None = None
    choices: tuple[Any, ...] | None = None
    ref: bool = False
    parts: tuple[str, ...] = ()
    part_types: tuple[str, ...] = ()
    """For a model parameter: the model type (`skills.learning.io.MODEL_TYPES`) of each file, in the
    order of `parts` (empty: any type)."""
    check: Callable[[Any], str | None] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.type not in PARAM_TYPES:
            raise ValueError(
                f"parameter {self.name!r}: unknown type {self.type!r}; use one of {', '.join(PARAM_TYPES)}"
            )
        if self.parts and self.type != "model":
            raise ValueError(f"parameter {self.name!r}: only a model parameter has parts")

    def model_types(self) -> tuple[str | None, ...]:
        """The expected model type of each of `model_files` (None: any)."""
        count = max(1, len(self.parts))
        return tuple(self.part_types) if len(self.part_types) == count else (None,) * count

    def model_files(self, name: str) -> tuple[str, ...]:
        """The model-store names a model name stands for ("cutting/saw" -> "cutting/saw_position", ...)."""
        return tuple(f"{name}_{part}" for part in self.parts) or (name,)

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def text(self) -> str:
        """Type, unit, range and choices in words (for hints and reference tables)."""
        parts = [self.type + (f" in {self.unit}" if self.unit else "")]
        if self.min is not None or self.max is not None:
            low = self.min if self.min is not None else "-inf"
            high = self.max if self.max is not None else "inf"
            parts.append(f"range [{low}, {high}]")
        if self.choices:
            words = ", ".join(map(str, self.choices))
            parts.append(("or " if self.type == "model" else "one of ") + words)
        if self.ref:
            parts.append("or a blackboard key")
        return "; ".join(parts)


@dataclass(frozen=True)
class ParamProblem:
    """What a declaration's own check found wrong with one parameter's value, and how to fix it."""

    param: str
    message: str
    hint: str = ""
    file: str = ""
    """The problem is in this file the parameter names (e.g. a calibration file), at `key_path`; the
    executive reports it at that key's line and column."""
    key_path: tuple[str, ...] = ()


class Ref:
    """A parameter value read from the blackboard when the node runs, e.g. "target.cut_point"."""

    __slots__ = ("key",)

    def __init__(self, key: str) -> None:
        self.key = key

    def resolve(self, blackboard: Any) -> Any:
        return blackboard.get(self.key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Ref) and other.key == self.key

    def __hash__(self) -> int:
        return hash(("Ref", self.key))

    def __repr__(self) -> str:
        return f"Ref({self.key!r})"


def resolve(value: Any, blackboard: Any) -> Any:
    """`value` itself, or the blackboard value it refers to."""
    return value.resolve(blackboard) if isinstance(value, Ref) else value
