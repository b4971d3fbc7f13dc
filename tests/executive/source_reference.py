"""The located YAML reading as it was before its fast paths (`executive.source` with PyYAML's own
`resolve` and the general builder for every value), kept as the reference that the loader's values,
locations and problems are compared against (`test_source.py`)."""

from __future__ import annotations

from typing import Any

import yaml

from executive.errors import Location, Problems, shorten
from executive.source import (
    _BASE_LOADER,
    _MAP_TAG,
    _SCALAR_TAGS,
    _SEQ_TAG,
    _STANDARD,
    MAX_DEPTH,
    MAX_VALUES,
    SourceList,
    SourceMap,
    _character_index,
    _implicit_resolvers,
    _position,
    _too_deep,
)


def _reader_class(base: type) -> type:
    """PyYAML's reader `base` (libyaml's or the pure-Python one) with PyYAML's own `resolve`."""
    return type("ReferenceReader", (base,), {"yaml_implicit_resolvers": _implicit_resolvers()})


def _mark(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


def _tag_name(tag: str) -> str:
    return "!!" + tag[len(_STANDARD):] if tag.startswith(_STANDARD) else tag


class _Builder:
    """Turns a composed YAML node graph into SourceMap / SourceList / scalars, within the budget."""

    def __init__(self, reader: Any, file: str, problems: Problems) -> None:
        self.reader, self.file, self.problems = reader, file, problems
        self.values = 0
        self.exhausted = False
        """The budget ran out: nothing more is built or reported."""
        self.failed = False
        """A value could not be read (reported): the document is not used."""

    def build(self, node: yaml.Node, depth: int = 0) -> Any:
        if self.exhausted:
            return None
        self.values += 1
        if self.values > MAX_VALUES:
            self.exhausted = True
            self.problems.add(
                _mark(self.file, node),
                f"the document expands to more than {MAX_VALUES} values here (aliases included)",
                "use fewer or smaller aliases (*name); each use of an alias copies what it names",
            )
            return None
        if depth > MAX_DEPTH:
            self.exhausted = True
            self.problems.add(_mark(self.file, node), f"YAML nested more than {MAX_DEPTH} levels deep",
                              "flatten the structure or split the tree into included files")
            return None
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, depth)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ_TAG:
                return self._wrong_tag(node, "a sequence", "!!seq")
            result = SourceList(self.build(child, depth + 1) for child in node.value)
            result.loc = _mark(self.file, node)
            result.item_loc = [_mark(self.file, child) for child in node.value]
            return result
        return self._scalar(node)

    def _wrong_tag(self, node: yaml.Node, kind: str, allowed: str) -> None:
        self.failed = True
        self.problems.add(
            _mark(self.file, node),
            f"YAML tag {shorten(_tag_name(node.tag))} is not allowed on {kind}",
            f"remove the tag; {kind} takes {allowed} at most" if allowed
            else "remove the tag (only !!str, !!int, !!float, !!bool, !!null, !!seq and !!map are read)",
        )

    def _scalar(self, node: yaml.ScalarNode) -> Any:
        if node.tag not in _SCALAR_TAGS:
            allowed = "!!str, !!int, !!float, !!bool or !!null" if node.tag in (_SEQ_TAG, _MAP_TAG) else ""
            return self._wrong_tag(node, "a scalar", allowed)
        try:
            return self.reader.yaml_constructors[node.tag](self.reader, node)
        except (ValueError, KeyError, TypeError, OverflowError, yaml.YAMLError) as exc:
            detail = "more than 4300 digits" if "digits" in str(exc) else "not of that type"
            self.failed = True
            self.problems.add(
                _mark(self.file, node),
                f"{shorten(repr(node.value))} cannot be read as {_tag_name(node.tag)} ({detail})",
                "quote the value if it is meant as text, or write a valid value for the tag",
            )
            return None

    def _mapping(self, node: yaml.MappingNode, depth: int) -> Any:
        if node.tag != _MAP_TAG:
            return self._wrong_tag(node, "a mapping", "!!map")
        try:
            self.reader.flatten_mapping(node)  # merge keys (<<: *base)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            self.failed = True
            self.problems.add(Location(self.file, mark.line + 1, mark.column + 1),
                              f"YAML merge: {exc.problem or exc.context}", "merge (<<) only mappings")
            return None
        result = SourceMap()
        result.loc = _mark(self.file, node)
        result.key_loc, result.value_loc = {}, {}
        for key_node, value_node in node.value:
            if self.exhausted:
                return None
            if not isinstance(key_node, yaml.ScalarNode):
                self.problems.add(_mark(self.file, key_node), "a mapping key must be a plain name, not a "
                                  f"{'mapping' if isinstance(key_node, yaml.MappingNode) else 'sequence'}",
                                  "use a plain word as key")
                continue
            failed, self.failed = self.failed, False
            key = self.build(key_node, depth + 1)
            key_failed, self.failed = self.failed, self.failed or failed
            if self.exhausted or key_failed:
                continue
            if isinstance(key, bool):
                key = key_node.value  # YAML 1.1 reads `on:`/`yes:` keys as booleans; keys are names here
            if not isinstance(key, str | int | float) or key is None:
                self.problems.add(_mark(self.file, key_node),
                                  f"mapping key {shorten(repr(key))} is not a plain name",
                                  "use a plain word as key")
                continue
            if key in result:
                self.problems.add(
                    _mark(self.file, key_node),
                    f"duplicate key '{shorten(str(key))}' (first at line {result.key_loc[key].line})",
                    "each key may appear once in a mapping",
                )
                continue
            result[key] = self.build(value_node, depth + 1)
            result.key_loc[key] = _mark(self.file, key_node)
            result.value_loc[key] = _mark(self.file, value_node)
        return result


def reference_load_yaml_text(text: str, file: str, problems: Problems, base: type = _BASE_LOADER) -> Any:
    """Parse YAML text within the module's limits; every problem is reported with its location
    (the result is None when the text could not be read)."""
    deep = _too_deep(text)
    if deep is not None:
        line, col = _position(text, deep)
        problems.add(Location(file, line, col), f"YAML nested more than {MAX_DEPTH} levels deep",
                     "flatten the structure or split the tree into included files")
        return None
    reader = None
    try:
        try:
            reader = _reader_class(base)(text)
            node = reader.get_single_node()
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            loc = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
            message = shorten(exc.problem or exc.context or "invalid YAML")
            problems.add(loc, f"YAML syntax: {message}", "check indentation, colons and brackets near here")
            return None
        except yaml.reader.ReaderError as exc:
            index = exc.position if base is yaml.SafeLoader else _character_index(text, exc.position)
            line, col = _position(text, index)
            problems.add(Location(file, line, col),
                         f"YAML text: character {exc.character!r} is not allowed in a YAML file",
                         "remove control characters (NUL, ...) from the file")
            return None
        except yaml.YAMLError as exc:
            problems.add(Location(file), f"YAML syntax: {shorten(str(exc))}", "check the file is valid YAML")
            return None
        except RecursionError:
            mark = reader.get_mark() if reader is not None and hasattr(reader, "get_mark") else None
            loc = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
            problems.add(loc, "YAML nested too deeply to read",
                         "flatten the structure or split the tree into included files")
            return None
        except (ValueError, TypeError, OverflowError) as exc:  # a value PyYAML itself cannot convert
            problems.add(Location(file), f"YAML value: {shorten(str(exc))}", "quote the value if it is text")
            return None
        if node is None:
            return None
        builder = _Builder(reader, file, problems)
        result = builder.build(node)
        return None if builder.exhausted or builder.failed else result
    finally:
        if reader is not None and hasattr(reader, "dispose"):
            reader.dispose()
