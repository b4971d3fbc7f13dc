"""Reusable subtrees: named definitions with declared arguments, and their instances.

A tree file may define subtrees at the top level and use them as nodes anywhere in the same file
(BehaviorTree.CPP's SubTree with port remapping):

    subtrees:
      guarded_cut:
        args: {cut: {type: node, doc: the cutting leaf}, limit: {type: number, default: 60}}
        root: {monitor: {abort_if: [{force_above: $limit}], child: $cut}}
    ...
    - use: {tree: guarded_cut, args: {cut: {saw: {target: target}}}}

Inside a definition, a text value `$NAME` is replaced by argument NAME's value, and `$NAME.FIELD`
by the argument's text followed by `.FIELD` (a blackboard key remapped: `$detection.cut_point` with
`detection: target` reads `target.cut_point`). An instance is the definition's YAML with the arguments
put in; it is parsed like any node, and every location inside it carries the use (`Location.via`), so
a problem is reported at the definition and at the use.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from executive.errors import Location, Problems, Use, did_you_mean
from executive.parameters import is_number, show
from executive.source import SourceList, SourceMap, report_unknown_keys
from skills.params import is_key

ARG_TYPES = {
    "node": "a node",
    "key": "a blackboard key",
    "number": "a number",
    "text": "text",
    "any": "any YAML value",
}
SUBTREE_FIELDS = {"doc": "free text", "args": "declared arguments: NAME: {type, default, doc}",
                  "root": "the subtree's root node"}
ARG_FIELDS = ("type", "default", "doc")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_REFERENCE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)(\..+)?$")
_NO_DEFAULT: Any = object()


@dataclass
class Argument:
    """A declared argument of a subtree."""

    name: str
    loc: Location
    type: str = "any"
    default: Any = _NO_DEFAULT
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is _NO_DEFAULT


@dataclass
class Subtree:
    """A named subtree definition: its arguments and the YAML of its root node."""

    name: str
    loc: Location
    root: Any
    root_loc: Location
    args: dict[str, Argument] = field(default_factory=dict)
    doc: str = ""


def parse_subtrees(value: Any, loc: Location, problems: Problems) -> dict[str, Subtree]:
    """The `subtrees:` mapping of a tree file; problems are collected, good definitions returned."""
    if not isinstance(value, SourceMap) or not value:
        problems.add(loc, f"'subtrees' must map subtree names to definitions, got {show(value)}",
                     "e.g. subtrees: {guarded_cut: {args: {cut: {type: node}}, root: {...}}}")
        return {}
    out: dict[str, Subtree] = {}
    for name, body in value.items():
        where = value.where_key(name)
        if not isinstance(name, str) or not _NAME.match(name):
            problems.add(where, f"subtree name must be a word (letters, digits, _), got {show(name)}")
            continue
        if not isinstance(body, SourceMap) or "root" not in body:
            problems.add(value.where(name),
                         f"subtree '{name}' needs a mapping with `root:`, got {show(body)}",
                         "e.g. {args: {cut: {type: node}}, root: {sequence: [...]}}")
            continue
        report_unknown_keys(body, SUBTREE_FIELDS, body.loc, problems, context=f" in subtree '{name}'")
        args = _arguments(body.get("args"), body.where("args"), name, problems) if "args" in body else {}
        doc = body.get("doc", "")
        subtree = Subtree(name, where, body["root"], body.where("root"), args,
                          doc if isinstance(doc, str) else "")
        _check_references(subtree, problems)
        out[name] = subtree
    return out


def _arguments(value: Any, loc: Location, subtree: str, problems: Problems) -> dict[str, Argument]:
    if not isinstance(value, SourceMap):
        problems.add(loc, f"'args' of subtree '{subtree}' must map argument names to declarations, "
                     f"got {show(value)}", "e.g. args: {cut: {type: node, doc: the cutting leaf}}")
        return {}
    out: dict[str, Argument] = {}
    for name, decl in value.items():
        where = value.where_key(name)
        if not isinstance(name, str) or not _NAME.match(name):
            problems.add(where, f"argument name must be a word (letters, digits, _), got {show(name)}")
            continue
        if isinstance(decl, str) or decl is None:  # `cut: node`, or `cut:` (any value)
            decl = SourceMap({"type": decl or "any"})
            decl.loc, decl.key_loc, decl.value_loc = where, {}, {"type": value.where(name)}
        if not isinstance(decl, SourceMap):
            problems.add(value.where(name), f"argument '{name}' must be a type name or "
                         f"{{type, default, doc}}, got {show(decl)}", "e.g. cut: {type: node}")
            continue
        report_unknown_keys(decl, ARG_FIELDS, where, problems, context=f" for argument '{name}'")
        kind = decl.get("type", "any")
        if not isinstance(kind, str) or kind not in ARG_TYPES:
            problems.add(decl.where("type"), f"unknown argument type {show(kind)}",
                         did_you_mean(kind, ARG_TYPES))
            continue
        argument = Argument(name, where, kind, decl.get("default", _NO_DEFAULT), str(decl.get("doc", "")))
        if not argument.required and (message := _type_problem(argument, argument.default)):
            problems.add(decl.where("default"), f"default of argument '{name}' {message}")
        out[name] = argument
    return out


def _check_references(subtree: Subtree, problems: Problems) -> None:
    """Every `$NAME` in the definition names a declared argument; every argument is used."""
    used: set[str] = set()
    for text, loc in _strings(subtree.root, subtree.root_loc):
        match = _REFERENCE.match(text)
        if not match:
            continue
        name = match.group(1)
        used.add(name)
        if name not in subtree.args:
            hint = did_you_mean(name, subtree.args) if subtree.args else "declare it under `args:`"
            problems.add(loc, f"'${name}' is not an argument of subtree '{subtree.name}'", hint)
        elif match.group(2) and subtree.args[name].type not in ("key", "text", "any"):
            problems.add(loc, f"'{text}' appends a field to argument '{name}', which is "
                         f"{ARG_TYPES[subtree.args[name].type]}", "declare it as `type: key`")
    for name, argument in subtree.args.items():
        if name not in used:
            problems.add(argument.loc, f"argument '{name}' of subtree '{subtree.name}' is never used",
                         f"write ${name} where its value goes, or remove it")


def _strings(value: Any, loc: Location):
    """Every text value in a YAML structure with its location."""
    if isinstance(value, str):
        yield value, loc
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _strings(item, value.where(key) if isinstance(value, SourceMap) else loc)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _strings(item, value.where(i) if isinstance(value, SourceList) else loc)


def _type_problem(argument: Argument, value: Any) -> str:
    """Why `value` does not fit the argument's type ('' when it does)."""
    ok = {
        "node": isinstance(value, str | dict),
        "key": isinstance(value, str) and is_key(value),
        "number": is_number(value),
        "text": isinstance(value, str),
        "any": True,
    }[argument.type]
    return "" if ok else f"must be {ARG_TYPES[argument.type]}, got {show(value)}"


def instantiate(subtree: Subtree, args: Any, args_loc: Location, use_loc: Location,
                problems: Problems) -> Any | None:
    """The definition's root YAML with the use's arguments put in (None if the arguments are wrong).
    Every location from the definition gains the use in its `via`."""
    given = args if isinstance(args, dict) else {}
    if args is not None and not isinstance(args, dict):
        problems.add(args_loc, f"'args' must map argument names to values, got {show(args)}",
                     "e.g. args: {cut: {saw: {target: target}}}")
        return None
    ok = report_unknown_keys(given, subtree.args, args_loc, problems, what="argument",
                             context=f" of subtree '{subtree.name}'")
    use = Use(subtree.name, use_loc, subtree.loc)
    values: dict[str, tuple[Any, Location]] = {}
    for name, argument in subtree.args.items():
        if name not in given:
            if argument.required:
                problems.add(use_loc, f"use of subtree '{subtree.name}' is missing argument '{name}'"
                             + (f" ({argument.doc})" if argument.doc else ""),
                             f"add it under `args:` ({ARG_TYPES[argument.type]})")
                ok = False
            else:
                values[name] = (argument.default, _relocate(argument.loc, use))
            continue
        where = given.where(name) if isinstance(given, SourceMap) else args_loc
        if message := _type_problem(argument, given[name]):
            problems.add(where, f"argument '{name}' of subtree '{subtree.name}' {message}")
            ok = False
        values[name] = (given[name], where)
    if not ok:
        return None
    return _copy(subtree.root, values, use)


def _relocate(loc: Location, use: Use) -> Location:
    return Location(loc.file, loc.line, loc.col, (*loc.via, use))


def _copy(value: Any, values: dict[str, tuple[Any, Location]], use: Use) -> Any:
    """A copy of definition YAML with `$NAME` references replaced and locations relocated."""
    if isinstance(value, SourceMap):
        out = SourceMap()
        out.loc = _relocate(value.loc, use)
        out.key_loc = {k: _relocate(v, use) for k, v in value.key_loc.items()}
        out.value_loc = {}
        for key, item in value.items():
            out[key], out.value_loc[key] = _substitute(item, value.where(key), values, use)
        return out
    if isinstance(value, SourceList):
        out_list = SourceList()
        out_list.loc = _relocate(value.loc, use)
        out_list.item_loc = []
        for i, item in enumerate(value):
            copied, where = _substitute(item, value.where(i), values, use)
            out_list.append(copied)
            out_list.item_loc.append(where)
        return out_list
    return value


def _substitute(value: Any, loc: Location, values: dict[str, tuple[Any, Location]],
                use: Use) -> tuple[Any, Location]:
    """One value of definition YAML and its location, with an argument reference put in."""
    if isinstance(value, str) and (match := _REFERENCE.match(value)) and match.group(1) in values:
        given, where = values[match.group(1)]
        if match.group(2) is None:
            return given, getattr(given, "loc", where)
        return f"{given}{match.group(2)}", _relocate(loc, use)
    return _copy(value, values, use), _relocate(loc, use)


__all__ = ["ARG_TYPES", "Argument", "Subtree", "instantiate", "parse_subtrees"]
