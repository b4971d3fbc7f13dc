"""One code path for every declared field of a tree: built-in node fields, skill and condition parameters.

Each field is declared as a `skills.params.Param` (type, default, unit, bounds, choices, blackboard
references). `ParamParser.fields` checks a YAML body against the declarations (unknown and missing
fields, types, ranges, choices, model names, blackboard keys) and returns the values with defaults
filled in; every problem is collected with its FILE:LINE:COL and a hint, never raised. Blackboard keys
read and written are collected on the node being parsed (`Collected`), for the writer check.

The tree language's structures (child nodes, decision trees, strategies, FSM states) are parsed by
`executive.language.TreeParser`, which this parser hands those types to.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from executive.blackboard import plain_copy
from executive.errors import Location, Problems, did_you_mean
from executive.source import SourceMap, report_unknown_keys
from skills.params import PARAM_TYPES, Param, ParamProblem, Ref, is_key
from skills.params import is_number as _is_number

__all__ = ["INVALID", "STRUCTURES", "Collected", "Owner", "ParamParser", "is_number", "owner", "show",
           "value_location"]

STRUCTURES = ("node", "nodes", "decision", "strategies", "states")
"""Types the tree parser handles (they hold nodes)."""
_STRUCTURE_TYPES = frozenset(STRUCTURES)
_CONDITION_TYPES = frozenset(("condition", "conditions"))


def show(value: Any) -> str:
    """A value as an error message quotes it (shortened)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def is_number(value: Any) -> bool:
    """A finite int or float (not a bool; not an integer beyond the float range)."""
    return _is_number(value)


class _Invalid:
    def __repr__(self) -> str:
        return "INVALID"


INVALID: Any = _Invalid()
"""Returned for a value that had a problem (already reported)."""


@dataclass
class Collected:
    """What parsing one node or condition found besides its values: keys read and written, children."""

    reads: list[tuple[str, Location]] = field(default_factory=list)
    number_reads: list[tuple[str, Location, Param | None]] = field(default_factory=list)
    """Keys among `reads` that must hold numbers, with the parameter whose bounds they keep."""
    checked_reads: list[tuple[str, Location, Param]] = field(default_factory=list)
    """Keys among `reads` whose value a parameter's `check` constrains."""
    writes: list[str] = field(default_factory=list)
    children: list[Any] = field(default_factory=list)


@dataclass(frozen=True)
class Owner:
    """Whose fields are parsed (a built-in node type, a skill or a condition kind), for the messages."""

    kind: str
    """"node", "skill" or "condition"."""
    name: str
    syntax: str = ""

    def what(self, param: Param) -> str:
        if self.kind == "node":
            return f"'{param.name}' of '{self.name}'"
        if self.kind == "skill":
            return f"parameter '{param.name}' of '{self.name}'"
        return f"parameter '{param.name}' of condition '{self.name}'"

    def missing(self, param: Param) -> tuple[str, str]:
        if self.kind == "node":
            return (
                f"'{self.name}' is missing required field '{param.name}' ({param.doc})",
                f"add `{param.name}:` ({PARAM_TYPES[param.type]})",
            )
        if self.kind == "skill":
            return (
                f"skill '{self.name}' is missing required parameter '{param.name}' "
                f"({param.doc or param.type})",
                f"add `{param.name}:` ({param.text()})",
            )
        return f"condition '{self.name}' is missing '{param.name}'", f"write it as {self.syntax}"

    def unknown(self) -> dict[str, str]:
        """report_unknown_keys' wording for this owner."""
        if self.kind == "node":
            return {"context": f" for '{self.name}'"}
        if self.kind == "skill":
            return {"what": "parameter", "context": f" for skill '{self.name}'"}
        return {"what": "parameter", "context": f" in condition '{self.name}'"}


@functools.cache
def owner(kind: str, name: str, syntax: str = "") -> Owner:
    """The `Owner` of these names, made once (it is immutable): a tree has thousands of fields."""
    return Owner(kind, name, syntax)


Structure = Callable[[Owner, Param, Any, Location, Collected], Any]
"""Parses a structural value (child nodes, decision, strategies, states); INVALID on problems."""


def value_location(mapping: Any, key: str, default: Location) -> Location:
    """Where the value at `key` of `mapping` is written (`default` for a plain dict or a missing key)."""
    return mapping.where(key) if isinstance(mapping, SourceMap) and key in mapping else default


class ParamParser:
    """Checks values against their declarations, collecting problems (see the module doc)."""

    def __init__(
        self,
        problems: Problems,
        stored_models: Callable[[], Sequence[str]] | None = None,
        structure: Structure | None = None,
    ) -> None:
        self.problems = problems
        self.stored_models = stored_models
        """The store's model names ("cutting/saw_position", ...); None: model names are not checked."""
        self.structure = structure
        from executive.conditions import parse_condition  # imports this module

        self._parse_condition = parse_condition
        self._condition_kinds: dict[str, Any] | None = None
        self.condition_templates: dict[tuple, Any] = {}
        """Parsed conditions by content, reused where the same condition is written again
        (`executive.conditions`)."""
        self._allowed_keys: dict[tuple[int, tuple[str, ...]], tuple[Sequence[Param], frozenset[str]]] = {}

    def _allowed(self, params: Sequence[Param], extra: Sequence[str]) -> frozenset[str]:
        """The names of `params` and `extra`, computed once per declaration."""
        key = (id(params), tuple(extra))
        found = self._allowed_keys.get(key)
        if found is None or found[0] is not params:
            found = self._allowed_keys[key] = (params, frozenset([*(p.name for p in params), *extra]))
        return found[1]

    def condition_kinds(self) -> dict[str, Any]:
        """The registered condition kinds (`condition_types`), looked up once per parser."""
        if self._condition_kinds is None:
            from skills.conditions.base import condition_types

            self._condition_kinds = condition_types()
        return self._condition_kinds

    def fields(
        self,
        owner: Owner,
        params: Sequence[Param],
        body: Mapping[str, Any],
        body_loc: Location | None,
        type_loc: Location,
        collected: Collected,
        extra: Sequence[str] = (),
    ) -> dict[str, Any] | None:
        """The values of `body` by parameter name, defaults filled in; None if any had a problem.

        body_loc: where the body is (None: `body` is a `SourceMap` and its own location is made where
        it is used); extra: keys the caller handles itself (e.g. `name`)."""
        allowed = self._allowed(params, extra)
        ok = allowed.issuperset(body) or report_unknown_keys(
            body, allowed, body.loc if body_loc is None else body_loc, self.problems, **owner.unknown()
        )
        values: dict[str, Any] = {}
        located = isinstance(body, SourceMap)
        for param in params:
            name = param.name
            if name not in body:
                if param.required:
                    message, hint = owner.missing(param)
                    self.problems.add(type_loc, message, hint)
                    ok = False
                    continue
                values[param.name] = param.default
                if param.type == "model" and isinstance(param.default, str) and self.stored_models:
                    if self._model(owner.what(param), param, param.default, type_loc) is INVALID:
                        ok = False
                if param.type == "read" and param.default is not None:
                    collected.reads.append((param.default, body.loc if body_loc is None else body_loc))
                continue
            where = body.where(name) if located else body_loc  # `value_location`
            value = self.value(owner, param, body[name], where, collected)
            if value is INVALID:
                ok = False
            else:
                values[name] = value
        return values if ok else None

    def report(self, owner: Owner, found: list[ParamProblem], body: Any, loc: Location) -> bool:
        """Add a declaration's own check results at their parameters' places; True if there were none."""
        for problem in found:
            self.problems.add(value_location(body, problem.param, loc), problem.message, problem.hint)
        return not found

    def value(self, owner: Owner, param: Param, value: Any, where: Location, collected: Collected) -> Any:
        """One value checked against its declaration; INVALID (reported) if it does not fit."""
        kind = param.type
        if kind in _STRUCTURE_TYPES:
            return self.structure(owner, param, value, where, collected)
        if kind in _CONDITION_TYPES:
            return self._conditions(owner, param, value, where, collected)
        what = owner.what(param)
        if param.ref:
            key = None
            if isinstance(value, dict) and set(value) == {"ref"}:
                key = value["ref"]
            elif isinstance(value, str) and kind not in ("str", "strs", "key", "read", "model"):
                key = value
            if key is not None:
                if not is_key(key):
                    self.problems.add(
                        where,
                        f"{what}: {show(key)} is not a blackboard key",
                        "write a key such as target.cut_point",
                    )
                    return INVALID
                collected.reads.append((key, where))
                if kind in ("float", "int"):
                    collected.number_reads.append((key, where, param))
                return Ref(key)
        if kind in ("key", "read"):
            if not is_key(value):
                self.problems.add(
                    where,
                    f"{what} must be a blackboard key such as 'target.width_m', got {show(value)}",
                    "keys are names separated by dots",
                )
                return INVALID
            if kind == "key":
                if value not in collected.writes:
                    collected.writes.append(value)
            else:
                collected.reads.append((value, where))
                if param.check is not None:
                    collected.checked_reads.append((value, where, param))
            return value
        choices = None if kind == "model" else param.choices  # a model's choices: extra words
        value = self._scalar(what, param, value, where, choices)
        if value is not INVALID and kind == "model":
            return self._model(what, param, value, where)
        return value

    def _conditions(
        self, owner: Owner, param: Param, value: Any, where: Location, collected: Collected
    ) -> Any:
        parse_condition = self._parse_condition
        if param.type == "condition":
            condition = parse_condition(value, where, self.problems, self)
            if condition is None:
                return INVALID
            collected.reads.extend(condition.reads())
            collected.number_reads.extend(condition.number_reads())
            collected.checked_reads.extend(condition.checked_reads())
            return condition
        if owner.kind == "condition" and (not isinstance(value, list) or not value):
            self.problems.add(
                where,
                f"'{owner.name}' needs a non-empty list of conditions, got {show(value)}",
                f"write it as {owner.syntax}",
            )
            return INVALID
        items = value if isinstance(value, list) else [value]
        conditions = [
            parse_condition(item, value.where(i) if hasattr(value, "where") else where, self.problems, self)
            for i, item in enumerate(items)
        ]
        if any(c is None for c in conditions):
            return INVALID
        for condition in conditions:
            collected.reads.extend(condition.reads())
            collected.number_reads.extend(condition.number_reads())
            collected.checked_reads.extend(condition.checked_reads())
        return conditions

    def _scalar(
        self, what: str, param: Param, value: Any, where: Location, choices: tuple[Any, ...] | None
    ) -> Any:
        """A scalar or list value of a declared type; the value (converted) or INVALID."""
        kind, low, high, unit, example = param.type, param.min, param.max, param.unit, param.default
        unit_text = f" {unit}" if unit else ""
        if value is None and kind == "strs":
            return None
        if kind == "bool":
            if not isinstance(value, bool):
                self.problems.add(where, f"{what} must be true or false, got {show(value)}")
                return INVALID
        elif kind in ("int", "float"):
            if kind == "int" and not (isinstance(value, int) and not isinstance(value, bool)):
                self.problems.add(where, f"{what} must be an integer, got {show(value)}")
                return INVALID
            if not is_number(value):
                self.problems.add(
                    where,
                    f"{what} must be a number{unit_text}, got {show(value)}",
                    "write a plain number; units are fixed by the parameter name/doc",
                )
                return INVALID
            if low is not None and value < low:
                self.problems.add(
                    where, f"{what} = {value}{unit_text} is below the minimum {low:g}{unit_text}"
                )
                return INVALID
            if high is not None and value > high:
                self.problems.add(
                    where, f"{what} = {value}{unit_text} is above the maximum {high:g}{unit_text}"
                )
                return INVALID
            value = float(value) if kind == "float" else value
        elif kind in ("str", "model"):
            if not isinstance(value, str) or not value:
                self.problems.add(where, f"{what} must be text, got {show(value)}")
                return INVALID
        elif kind in ("vec3", "quat", "floats"):
            size = {"vec3": 3, "quat": 4}.get(kind)
            if (
                not isinstance(value, list)
                or not all(is_number(v) for v in value)
                or (size and len(value) != size)
            ):
                shape = f"a list of {size} numbers" if size else "a list of numbers"
                if isinstance(example, list | tuple) and (not size or len(example) == size):
                    hint = f"e.g. {list(example)}"
                else:
                    hint = "e.g. [0.0, 0.0, 0.05]" if kind == "vec3" else ""
                self.problems.add(
                    where,
                    f"{what} must be {shape}{' in' if unit else ''}{unit_text}, got {show(value)}",
                    hint,
                )
                return INVALID
            if kind == "quat" and np.linalg.norm(value) < 1e-9:
                self.problems.add(where, f"{what} is a zero quaternion", "write w x y z, e.g. [1, 0, 0, 0]")
                return INVALID
            for v in value:  # bounds apply to each number
                if low is not None and v < low:
                    bound = f"below the minimum {low:g}"
                elif high is not None and v > high:
                    bound = f"above the maximum {high:g}"
                else:
                    continue
                self.problems.add(
                    where, f"{what} = {show(value)}{unit_text}: {v:g}{unit_text} is {bound}{unit_text}"
                )
                return INVALID
            value = [float(v) for v in value]
        elif kind == "strs":
            if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                self.problems.add(where, f"{what} must be a list of names, got {show(value)}")
                return INVALID
            value = list(value)
        elif kind == "values":
            if not isinstance(value, list) or any(isinstance(v, dict | list) for v in value):
                self.problems.add(where, f"{what} must be a list of plain values, got {show(value)}")
                return INVALID
            value = list(value)
        elif kind == "mapping":
            if not isinstance(value, dict):
                self.problems.add(where, f"{what} must be a mapping, got {show(value)}")
                return INVALID
            value = plain_copy(value)
        elif kind == "any":
            value = plain_copy(value)
        if choices is not None and value not in choices:
            self.problems.add(where, f"{what} = {show(value)} is not allowed", did_you_mean(value, choices))
            return INVALID
        return value

    def _model(self, what: str, param: Param, value: str, where: Location) -> Any:
        """A model name: one of the parameter's words (e.g. auto), TASK/NAME whose files are stored and
        load (type, version, dimensions), or the path of a model file (`skills.model_store.is_model_path`)."""
        from skills.model_store import MODEL_NAME_PATTERN, is_model_path, model_path_base, model_store

        if param.choices and value in param.choices:
            if self.stored_models is not None:  # a word the skill resolves: any stored model it may pick
                stored = set(self.stored_models())
                for name in _model_names(param, stored):
                    if not self._model_files_load(what, param, name, where):
                        return INVALID
            return value
        if is_model_path(value):
            base = model_path_base(value, param.model_files(""))
            files = [f"{base}{part}.npz" for part in param.model_files("")]
            missing = [f for f in files if not os.path.isfile(f)]
            if missing:
                self.problems.add(where, f"{what}: no model file {', '.join(missing)}",
                                  "a relative path is relative to the folder hybridtree runs in"
                                  + ("; a model of several files is named by its common prefix, e.g. "
                                     f"DIR/NAME for DIR/NAME{param.model_files('')[0]}.npz"
                                     if len(param.model_files("")) > 1 else ""))
                return INVALID
            return base
        words = f" (or {', '.join(map(str, param.choices))})" if param.choices else ""
        if not MODEL_NAME_PATTERN.match(value):
            self.problems.add(
                where, f"{what}: model names are TASK/NAME, got {show(value)}",
                f"e.g. {_example_model(param)}{words}",
            )
            return INVALID
        if self.stored_models is None:
            return value
        stored = set(self.stored_models())
        store = model_store()
        missing = [store.describe(f) for f in param.model_files(value) if f not in stored]
        if not missing:
            return value if self._model_files_load(what, param, value, where) else INVALID
        task = value.split("/")[0]
        available = _model_names(param, {f for f in stored if f.startswith(task + "/")})
        tasks = sorted({f.split("/")[0] for f in stored})
        hint = (
            f"available {task} models: {', '.join(available)}{words}"
            if available
            else f"no {task} models are stored; tasks with models: {', '.join(tasks) or 'none'}{words}"
        )
        self.problems.add(where, f"{what}: unknown model '{value}' (no {', '.join(missing)})", hint)
        return INVALID


    def _model_files_load(self, what: str, param: Param, name: str, where: Location) -> bool:
        """Every file of model `name` opens as a model of its expected type; else reported."""
        from skills.model_store import model_store

        store, ok = model_store(), True
        for file, expected in zip(param.model_files(name), param.model_types(), strict=True):
            wrong = store.problem(file, expected)
            if wrong:
                self.problems.add(where, f"{what}: model '{name}': {store.describe(file)} {wrong}",
                                  "retrain it (`hybridtree train TASK`) or restore the file")
                ok = False
        return ok


def _example_model(param: Param) -> str:
    """A stored model's name for hints (TASK/NAME when none is stored)."""
    from skills.model_store import model_store

    names = _model_names(param, set(model_store().names()))
    return names[-1] if names else "TASK/NAME"


def _model_names(param: Param, stored: set[str]) -> list[str]:
    """The model names whose files (`param.model_files`) are all among the stored ones."""
    suffix = param.model_files("")[0]  # "_position" for a model of several files, "" for one file
    names = {f[: len(f) - len(suffix)] for f in stored if f.endswith(suffix)}
    return sorted(n for n in names if set(param.model_files(n)) <= stored)
