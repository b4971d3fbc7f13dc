"""YAML loading that remembers where every value came from (file, line, column), and that no file
can crash or hang.

Mappings load as `SourceMap` (a dict) and sequences as `SourceList` (a list); both carry the location
of themselves, of each key and of each value, so validation can point at the exact token. Duplicate
keys, which plain YAML silently overwrites, are reported as problems.

Limits (each a located problem, never an exception): only regular files are read (no devices, FIFOs
or folders), at most `MAX_FILE_BYTES` (1 MiB); a path with a NUL byte, a name longer than 255 bytes
or a path longer than 4096 bytes is refused; aliases may be used, but a document expands to at most
`MAX_VALUES` values (50 000) and `MAX_DEPTH` levels of nesting (200), so a "billion laughs" file is
refused where the budget runs out; tags are limited to the standard ones (`!!str !!int !!float
!!bool !!null` on scalars, `!!seq` on sequences, `!!map` on mappings) and must fit the value they
tag (`!!bool maybe` is an error); dates and `=` read as text; `1e6` reads as a number (YAML 1.2).

Two readings give the same values, locations and problems. With libyaml, a text without anchors,
aliases, tags, merge keys, keys that are collections, duplicate keys, unreadable values or a limit
reached is read straight from libyaml's event stream (`_read_events`); any other text, and every
text with a problem, is read through PyYAML's node graph (`_Reader`, `_Builder`), which reports the
problems. Without libyaml, PyYAML's pure-Python parser feeds the node graph.
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Collection
from typing import Any

import yaml

from executive.errors import Location, Problems, did_you_mean, shorten

MAX_FILE_BYTES = 1 << 20
"""Largest YAML file read (1 MiB; the shipped trees are a few KB)."""
MAX_VALUES = 50_000
"""Most values (mappings, sequences, scalars) a document may expand to, counting every alias use."""
MAX_DEPTH = 200
"""Deepest nesting of mappings and sequences."""
MAX_PATH_BYTES = 4096
MAX_NAME_BYTES = 255


try:
    from yaml._yaml import Mark as _EVENT_MARK
except ImportError:  # PyYAML without libyaml: no event reading (`_read_events`)
    _EVENT_MARK = None
"""The position of a libyaml event (0-based `line` and `column`)."""


def _located(table: Any, key: Any, file: str) -> Location:
    """`table[key]`, made a `Location` (and kept in the table) where it is still an event position or
    the collection written there (whose own `loc` it is)."""
    at = table[key]
    kind = at.__class__
    if kind is _EVENT_MARK:
        at = table[key] = Location(file, at.line + 1, at.column + 1)
    elif kind is SourceMap or kind is SourceList:
        at = table[key] = at.loc
    return at


class _Located:
    """The `loc` of a `SourceMap` or `SourceList`: read from a file, it is kept as the event position of
    the collection's start (with `_file`) and made a `Location` when first asked for."""

    __slots__ = ()

    @property
    def loc(self) -> Location:
        at = self._loc
        if at.__class__ is _EVENT_MARK:
            at = self._loc = Location(self._file, at.line + 1, at.column + 1)
        return at

    @loc.setter
    def loc(self, loc: Location) -> None:
        self._loc, self._file = loc, loc.file


class _LocationTable:
    """A `SourceMap`'s `key_loc` or `value_loc`: read or replaced whole, every event position of the
    map's tables is made a `Location` first."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.slot = "_" + name

    def __get__(self, mapping: SourceMap | None, owner: type | None = None) -> Any:
        if mapping is None:
            return self
        if mapping._positions:
            mapping._locate_all()
        return getattr(mapping, self.slot)

    def __set__(self, mapping: SourceMap, table: dict[Any, Location]) -> None:
        if getattr(mapping, "_positions", False):
            mapping._locate_all()
        setattr(mapping, self.slot, table)
        mapping._positions = False


class SourceMap(_Located, dict):
    """A YAML mapping with locations: `loc`, `key_loc[key]`, `value_loc[key]`.

    Read from a file, the locations of keys and of values are kept as libyaml's event positions (a
    collection's as the collection, whose own `loc` is one) and made `Location`s when first asked
    for (`loc`, `where`, `where_key`, or the tables `key_loc` / `value_loc`, which are then made
    whole): a tree reads a few of them, a file has tens of thousands. Each is made once, so asking
    twice gives the same object, and a collection's location in its parent is its own `loc`."""

    __slots__ = ("_loc", "_file", "_key_loc", "_value_loc", "_positions")
    key_loc = _LocationTable()
    value_loc = _LocationTable()

    def where(self, key: Any) -> Location:
        """Location of the value at `key` (or of the mapping itself if absent)."""
        table = self._value_loc
        at = table.get(key)  # `_located`, inline: this runs for most values of a tree
        if at is None:
            return self.loc
        kind = at.__class__
        if kind is _EVENT_MARK:
            at = table[key] = Location(self._file, at.line + 1, at.column + 1)
        elif kind is SourceMap or kind is SourceList:
            at = table[key] = at.loc
        return at

    def where_key(self, key: Any) -> Location:
        table = self._key_loc
        at = table.get(key)
        if at is None:
            return self.loc
        if at.__class__ is _EVENT_MARK:
            at = table[key] = Location(self._file, at.line + 1, at.column + 1)
        return at

    def _locate_all(self) -> None:
        """Every event position of the tables made a `Location`."""
        file = self._file
        for table in (self._key_loc, self._value_loc):
            for key in table:
                _located(table, key, file)
        self._positions = False


class SourceList(_Located, list):
    """A YAML sequence with locations: `loc`, `item_loc[i]` (kept as event positions until asked
    for, as in `SourceMap`)."""

    __slots__ = ("_loc", "_file", "_item_loc", "_positions")

    @property
    def item_loc(self) -> list[Location]:
        if self._positions:
            file, table = self._file, self._item_loc
            for index in range(len(table)):
                _located(table, index, file)
            self._positions = False
        return self._item_loc

    @item_loc.setter
    def item_loc(self, table: list[Location]) -> None:
        self._item_loc, self._positions = table, False

    def where(self, index: int) -> Location:
        table = self._item_loc
        return _located(table, index, self._file) if 0 <= index < len(table) else self.loc


def location_of(value: Any, default: Location) -> Location:
    return getattr(value, "loc", default)


def report_unknown_keys(
    mapping: dict,
    allowed: Collection[Any],
    default: Location,
    problems: Problems,
    what: str = "field",
    context: str = "",
) -> bool:
    """Report each key of `mapping` not in `allowed` as "unknown WHAT 'KEY'CONTEXT" at the key, with a
    did-you-mean hint; True when every key is allowed. `default` locates keys of a plain dict."""
    unknown = [key for key in mapping if key not in allowed]
    for key in unknown:
        where = mapping.where_key(key) if isinstance(mapping, SourceMap) else default
        problems.add(where, f"unknown {what} '{shorten(str(key))}'{context}", did_you_mean(key, allowed))
    return not unknown


_STANDARD = "tag:yaml.org,2002:"
_SCALAR_TAGS = {_STANDARD + name for name in ("str", "int", "float", "bool", "null")}
_SEQ_TAG, _MAP_TAG, _STR_TAG = _STANDARD + "seq", _STANDARD + "map", _STANDARD + "str"


_BASE_LOADER = getattr(yaml, "CSafeLoader", None) or yaml.SafeLoader
"""libyaml's parser when PyYAML has it (linear time; the pure-Python scanner is quadratic in the
depth of flow nesting), else PyYAML's own."""


_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")
"""YAML 1.2 exponents: 1e6, 1.5E-3 (YAML 1.1 reads them as text)."""


def _implicit_resolvers() -> dict[str | None, list[tuple[str, re.Pattern]]]:
    """PyYAML's safe implicit resolvers without timestamps (dates read as text) and `=` values, plus
    YAML 1.2 exponent floats."""
    left_out = (_STANDARD + "timestamp", _STANDARD + "value")
    resolvers = {
        first: [(tag, regexp) for tag, regexp in found if tag not in left_out]
        for first, found in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    for first in "-+0123456789.":
        resolvers.setdefault(first, []).append((_STANDARD + "float", _EXPONENT_FLOAT))
    return resolvers


class _Resolving:
    """How this module's readers tag nodes: PyYAML's `resolve` with `_implicit_resolvers`, the tag of
    each plain text computed once per document (keys, names and numbers recur); with no path
    resolvers (these readers have none) a collection's tag is the default, as is a quoted scalar's."""

    yaml_implicit_resolvers = _implicit_resolvers()
    yaml_path_resolvers: dict = {}

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.plain_tags: dict[str, str] = {}
        """Tag of each plain scalar text resolved so far."""

    def resolve(self, kind: type, value: str | None, implicit: Any) -> str:
        if kind is yaml.ScalarNode:
            if not implicit[0]:
                return _STR_TAG
            tag = self.plain_tags.get(value)
            if tag is None:
                tag = self.plain_tags[value] = super().resolve(kind, value, implicit)
            return tag
        return _MAP_TAG if kind is yaml.MappingNode else _SEQ_TAG

    def descend_resolver(self, current_node: Any, current_index: Any) -> None:
        """Nothing to track without path resolvers."""

    def ascend_resolver(self) -> None:
        """Nothing to track without path resolvers."""


class _Reader(_Resolving, _BASE_LOADER):
    """PyYAML's safe parser and composer with the resolving of `_Resolving` (the constructing is
    `_Builder`'s)."""


def _mark(file: str, node: yaml.Node) -> Location:
    mark = node.start_mark
    return Location(file, mark.line + 1, mark.column + 1)


def _tag_name(tag: str) -> str:
    return "!!" + tag[len(_STANDARD):] if tag.startswith(_STANDARD) else tag


_FLATTEN_TAGS = (_STANDARD + "merge", _STANDARD + "value")
"""Key tags that `flatten_mapping` acts on (merge keys `<<`, `!!value` keys); other mappings skip it."""
_COLLECTIONS = (SourceMap, SourceList)


class _Builder:
    """Turns a composed YAML node graph into SourceMap / SourceList / scalars, within the budget.

    Text keys and values, the most common by far, are read in the loops over a mapping's or a
    sequence's items (their `!!str` value is the node's text); everything else goes through `build`.
    A collection's own location is also the location of its entry in the parent."""

    def __init__(self, reader: _Reader, file: str, problems: Problems) -> None:
        self.reader, self.file, self.problems = reader, file, problems
        self.values = 0
        self.exhausted = False
        """The budget ran out: nothing more is built or reported."""
        self.failed = False
        """A value could not be read (reported): the document is not used."""
        self.scalars: dict[tuple[str, str], Any] = {}
        """Values of the non-text scalars read so far, by (tag, text): each distinct `2.0` is
        converted once. NaN is not kept (each stays its own object, as it was)."""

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
            return self._sequence(node, depth)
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
        tag = node.tag
        if tag == _STR_TAG:
            return node.value
        if tag not in _SCALAR_TAGS:
            allowed = "!!str, !!int, !!float, !!bool or !!null" if tag in (_SEQ_TAG, _MAP_TAG) else ""
            return self._wrong_tag(node, "a scalar", allowed)
        known = (tag, node.value)
        if known in self.scalars:
            return self.scalars[known]
        try:
            value = self.reader.yaml_constructors[tag](self.reader, node)
        except (ValueError, KeyError, TypeError, OverflowError, yaml.YAMLError) as exc:
            detail = "more than 4300 digits" if "digits" in str(exc) else "not of that type"
            self.failed = True
            self.problems.add(
                _mark(self.file, node),
                f"{shorten(repr(node.value))} cannot be read as {_tag_name(tag)} ({detail})",
                "quote the value if it is meant as text, or write a valid value for the tag",
            )
            return None
        if value == value:  # not NaN
            self.scalars[known] = value
        return value

    def _sequence(self, node: yaml.SequenceNode, depth: int) -> Any:
        if node.tag != _SEQ_TAG:
            return self._wrong_tag(node, "a sequence", "!!seq")
        file, child_depth = self.file, depth + 1
        shallow = child_depth <= MAX_DEPTH
        result = SourceList()
        result.loc = _mark(file, node)
        result.item_loc = item_loc = []
        for child in node.value:
            if shallow and child.tag == _STR_TAG and type(child) is yaml.ScalarNode \
                    and self.values < MAX_VALUES:
                self.values += 1
                result.append(child.value)
            else:
                value = self.build(child, child_depth)
                if self.exhausted:
                    return None  # the document is not used, and nothing more is reported
                result.append(value)
                if type(value) in _COLLECTIONS:
                    item_loc.append(value.loc)
                    continue
            mark = child.start_mark
            item_loc.append(Location(file, mark.line + 1, mark.column + 1))
        return result

    def _mapping(self, node: yaml.MappingNode, depth: int) -> Any:
        if node.tag != _MAP_TAG:
            return self._wrong_tag(node, "a mapping", "!!map")
        for key_node, _ in node.value:
            if key_node.tag in _FLATTEN_TAGS:
                if not self._flatten(node):
                    return None
                break
        file, child_depth = self.file, depth + 1
        shallow = child_depth <= MAX_DEPTH
        result = SourceMap()
        result.loc = _mark(file, node)
        result.key_loc, result.value_loc = key_loc, value_loc = {}, {}
        for key_node, value_node in node.value:
            if shallow and key_node.tag == _STR_TAG and type(key_node) is yaml.ScalarNode \
                    and self.values < MAX_VALUES:
                self.values += 1
                key = key_node.value
            else:
                key = self._key(key_node, child_depth)
                if self.exhausted:
                    return None  # the document is not used, and nothing more is reported
                if key is _NO_KEY:
                    continue
            if key in result:
                self.problems.add(
                    _mark(file, key_node),
                    f"duplicate key '{shorten(str(key))}' (first at line {key_loc[key].line})",
                    "each key may appear once in a mapping",
                )
                continue
            mark = key_node.start_mark
            key_loc[key] = Location(file, mark.line + 1, mark.column + 1)
            if shallow and value_node.tag == _STR_TAG and type(value_node) is yaml.ScalarNode \
                    and self.values < MAX_VALUES:
                self.values += 1
                result[key] = value_node.value
            else:
                result[key] = value = self.build(value_node, child_depth)
                if self.exhausted:
                    return None
                if type(value) in _COLLECTIONS:
                    value_loc[key] = value.loc
                    continue
            mark = value_node.start_mark
            value_loc[key] = Location(file, mark.line + 1, mark.column + 1)
        return result

    def _flatten(self, node: yaml.MappingNode) -> bool:
        """Apply the merge keys (`<<: *base`) of `node`; False when a merge is invalid (reported)."""
        try:
            self.reader.flatten_mapping(node)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            self.failed = True
            self.problems.add(Location(self.file, mark.line + 1, mark.column + 1),
                              f"YAML merge: {exc.problem or exc.context}", "merge (<<) only mappings")
            return False
        return True

    def _key(self, key_node: yaml.Node, depth: int) -> Any:
        """A mapping key other than plain text, or `_NO_KEY` when it cannot be used (reported, or
        the budget ran out)."""
        if not isinstance(key_node, yaml.ScalarNode):
            self.problems.add(_mark(self.file, key_node), "a mapping key must be a plain name, not a "
                              f"{'mapping' if isinstance(key_node, yaml.MappingNode) else 'sequence'}",
                              "use a plain word as key")
            return _NO_KEY
        failed, self.failed = self.failed, False
        key = self.build(key_node, depth)
        key_failed, self.failed = self.failed, self.failed or failed
        if self.exhausted or key_failed:
            return _NO_KEY
        if isinstance(key, bool):
            key = key_node.value  # YAML 1.1 reads `on:`/`yes:` keys as booleans; keys are names here
        if not isinstance(key, str | int | float) or key is None:
            self.problems.add(_mark(self.file, key_node),
                              f"mapping key {shorten(repr(key))} is not a plain name",
                              "use a plain word as key")
            return _NO_KEY
        return key


_NO_KEY = object()
"""`_Builder._key`'s answer for a key that is skipped."""


def _character_index(text: str, position: int) -> int:
    """A reader error's position as a character index: libyaml counts UTF-8 bytes, PyYAML characters."""
    if _BASE_LOADER is yaml.SafeLoader:
        return position
    return len(text.encode("utf-8")[:position].decode("utf-8", errors="ignore"))


def _position(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of character `index` of `text`."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


_FLOW_SPECIAL = re.compile(r"[\[\]{}'\"#\n]")
"""The characters `_too_deep` acts on: brackets, quotes, comment starts and line ends."""
_QUOTED_OR_COMMENT = re.compile(
    r"""'(?<![^ \t\n\[{,:-]')[^'\n]*['\n]?|"(?<![^ \t\n\[{,:-]")[^"]*"?|#(?<![^ \t\n]#)[^\n]*""")
"""What `_flow_depth_scan` skips: a quote after a space, a line start, a bracket, `,`, `:` or `-` (or
at the text's start) up to its end (a single quote also ends at the line's end), and a comment (`#`
after a space or a line start) up to the line's end."""
_AS_PARENTHESES = {code: None for code in range(128)} | str.maketrans("[{]}", "(())")
"""Brackets as parentheses, every other ASCII character left out."""
_NOT_PARENTHESES = re.compile(r"[^()]+")


def _too_deep(text: str) -> int | None:
    """The index where flow brackets ([ {) nest deeper than MAX_DEPTH, outside quotes and comments,
    or None; checked before parsing, which would recurse that deep. The character scan
    (`_flow_depth_scan`) runs only where a bound of the depth computed with string operations
    exceeds the limit."""
    if text.count("[") + text.count("{") <= MAX_DEPTH:  # cannot nest deeper: skip the scan
        return None
    bound = _flow_depth_bound(text)
    return None if bound <= MAX_DEPTH else _flow_depth_scan(text)


def _flow_depth_bound(text: str) -> int:
    """An upper bound of the depth `_flow_depth_scan` finds (MAX_DEPTH + 1 where it is larger): the
    brackets outside quotes and comments, each innermost pair `()` removed per round; the depth is at
    most the rounds plus the openers left (each unmatched opener encloses everything after it)."""
    brackets = _QUOTED_OR_COMMENT.sub("", text).translate(_AS_PARENTHESES)
    brackets = _NOT_PARENTHESES.sub("", brackets)  # other characters than ASCII
    rounds = 0
    while rounds <= MAX_DEPTH:
        fewer = brackets.replace("()", "")
        if len(fewer) == len(brackets):
            return rounds + brackets.count("(")
        brackets, rounds = fewer, rounds + 1
    return rounds


def _flow_depth_scan(text: str) -> int | None:
    """`_too_deep` character by character: the index where the flow depth first exceeds MAX_DEPTH."""
    depth, quote, comment = 0, "", False
    for match in _FLOW_SPECIAL.finditer(text):  # the other characters change no state
        index = match.start()
        char = text[index]
        if comment:
            comment = char != "\n"
        elif quote:
            if char == quote or char == "\n" and quote == "'":
                quote = ""
        elif char in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return index
        elif char in "]}":
            depth = max(0, depth - 1)
        elif char in "'\"" and (index == 0 or text[index - 1] in " \t\n[{,:-"):
            quote = char
        elif char == "#" and (index == 0 or text[index - 1] in " \t\n"):
            comment = True
    return None


_RESOLVERS = _Resolving.yaml_implicit_resolvers
_ANY_START = _RESOLVERS.get(None, [])
_CONSTRUCT = yaml.constructor.SafeConstructor.yaml_constructors
_CONSTRUCTOR = yaml.constructor.SafeConstructor()
_VALUE_TAGS = _SCALAR_TAGS - {_STR_TAG}


def _plain_tag(text: str) -> str:
    """The tag of plain scalar `text`: the first of `_implicit_resolvers` that matches, else `!!str`
    (PyYAML's `BaseResolver.resolve` for an untagged plain scalar, without path resolvers)."""
    for tag, regexp in _RESOLVERS.get(text[0] if text else "", []) + _ANY_START:
        if regexp.match(text):
            return tag
    return _STR_TAG


class _Unusual(Exception):
    """The text holds something the event reading leaves to the general one (an anchor, an alias, a
    tag, a merge key, a key that is not a scalar, a value that cannot be read, a duplicate key, a
    limit reached, a syntax error): every problem is reported by the general reading."""


def _read_events(text: str, file: str) -> Any:
    """The located value of a YAML text without anything `_Unusual`, read from libyaml's event stream:
    no node graph and no resolver calls back into Python, each plain text resolved and converted once
    per document, the locations of keys, texts and numbers kept as the events' positions until
    asked for (`SourceMap`), exactly as `_Reader` and `_Builder` read it; raises `_Unusual` for
    anything else."""
    parser = yaml.cyaml.CParser(text)
    try:
        next_event = parser.get_event
        tagged = "&" in text or "!" in text
        """Anchors (`&`) or tags (`!`) may occur: every event is checked for them."""
        values = 1  # the document's value
        plain: dict[str, Any] = {}
        """Value of each plain text read so far (its text for `!!str`)."""

        def plain_value(text: str) -> Any:
            tag = _plain_tag(text)
            if tag == _STR_TAG:
                value = text
            elif tag in _VALUE_TAGS:
                try:
                    value = _CONSTRUCT[tag](_CONSTRUCTOR, yaml.ScalarNode(tag, text))
                except Exception:  # reported by the general reading
                    raise _Unusual from None
            else:
                raise _Unusual
            plain[text] = value
            return value

        def mapping(start: Any, depth: int) -> SourceMap:
            nonlocal values
            if tagged and (start.anchor is not None or start.tag is not None):
                raise _Unusual
            result = SourceMap()
            result._loc, result._file = start.start_mark, file
            result._key_loc, result._value_loc = key_loc, value_loc = {}, {}
            result._positions = True
            depth += 1
            while True:
                event = next_event()
                kind = event.__class__
                if kind is not _SCALAR:
                    if kind is _MAPPING_END:
                        values += 2 * len(result)
                        if values > MAX_VALUES:
                            raise _Unusual
                        return result
                    raise _Unusual  # a key that is a collection, or an alias
                if depth > MAX_DEPTH or tagged and (event.anchor is not None or event.tag is not None):
                    raise _Unusual
                key = event.value
                if event.implicit[0]:
                    try:
                        value = plain[key]
                    except KeyError:
                        value = plain_value(key)
                    if value.__class__ is not bool:  # YAML 1.1 booleans (`on:`) stay names
                        if value is None:
                            raise _Unusual
                        key = value
                if key in result:
                    raise _Unusual
                key_loc[key] = event.start_mark
                event = next_event()
                kind = event.__class__
                if kind is _SCALAR:
                    if tagged and (event.anchor is not None or event.tag is not None):
                        raise _Unusual
                    value = event.value
                    if event.implicit[0]:
                        try:
                            value = plain[value]
                        except KeyError:
                            value = plain_value(value)
                    result[key] = value
                    value_loc[key] = event.start_mark
                    continue
                if kind is _MAPPING_START:
                    result[key] = value_loc[key] = mapping(event, depth)
                elif kind is _SEQUENCE_START:
                    result[key] = value_loc[key] = sequence(event, depth)
                else:
                    raise _Unusual  # an alias

        def sequence(start: Any, depth: int) -> SourceList:
            nonlocal values
            if tagged and (start.anchor is not None or start.tag is not None):
                raise _Unusual
            result = SourceList()
            result._loc, result._file = start.start_mark, file
            result._item_loc = item_loc = []
            result._positions = True
            depth += 1
            while True:
                event = next_event()
                kind = event.__class__
                if kind is _SCALAR:  # a value read as in `mapping`, inline: this runs once per value
                    if depth > MAX_DEPTH or tagged and (event.anchor is not None or event.tag is not None):
                        raise _Unusual
                    value = event.value
                    if event.implicit[0]:
                        try:
                            value = plain[value]
                        except KeyError:
                            value = plain_value(value)
                    result.append(value)
                    item_loc.append(event.start_mark)
                    continue
                if kind is _SEQUENCE_END:
                    values += len(result)
                    if values > MAX_VALUES:
                        raise _Unusual
                    return result
                if depth > MAX_DEPTH:
                    raise _Unusual
                if kind is _MAPPING_START:
                    value = mapping(event, depth)
                elif kind is _SEQUENCE_START:
                    value = sequence(event, depth)
                else:
                    raise _Unusual  # an alias
                result.append(value)
                item_loc.append(value)

        try:
            next_event()  # the stream's start
            if next_event().__class__ is _STREAM_END:
                return None
            event = next_event()  # the document's start was read: its value
            kind = event.__class__
            if kind is _MAPPING_START:
                result = mapping(event, 0)
            elif kind is _SEQUENCE_START:
                result = sequence(event, 0)
            elif kind is _SCALAR and not (tagged and (event.anchor is not None or event.tag is not None)):
                result = plain_value(event.value) if event.implicit[0] else event.value
            else:
                raise _Unusual  # an alias
            if next_event().__class__ is not _DOCUMENT_END or next_event().__class__ is not _STREAM_END:
                raise _Unusual  # more than one document
        except _Unusual:
            raise
        except Exception:  # a syntax error or a character YAML does not allow
            raise _Unusual from None
        return result
    finally:
        parser.dispose()
        mapping = sequence = None  # they call each other: no reference cycle left for the collector


_SCALAR, _MAPPING_START, _MAPPING_END = yaml.ScalarEvent, yaml.MappingStartEvent, yaml.MappingEndEvent
_SEQUENCE_START, _SEQUENCE_END = yaml.SequenceStartEvent, yaml.SequenceEndEvent
_DOCUMENT_END, _STREAM_END = yaml.DocumentEndEvent, yaml.StreamEndEvent


def load_yaml_text(text: str, file: str, problems: Problems) -> Any:
    """Parse YAML text within the module's limits; every problem is reported with its location
    (the result is None when the text could not be read)."""
    deep = _too_deep(text)
    if deep is not None:
        line, col = _position(text, deep)
        problems.add(Location(file, line, col), f"YAML nested more than {MAX_DEPTH} levels deep",
                     "flatten the structure or split the tree into included files")
        return None
    if _BASE_LOADER is not yaml.SafeLoader:
        try:
            return _read_events(text, file)
        except _Unusual:
            pass  # read again below, reporting every problem
    reader = None
    try:
        try:
            reader = _Reader(text)
            node = reader.get_single_node()
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            loc = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
            message = shorten(exc.problem or exc.context or "invalid YAML")
            problems.add(loc, f"YAML syntax: {message}", "check indentation, colons and brackets near here")
            return None
        except yaml.reader.ReaderError as exc:
            line, col = _position(text, _character_index(text, exc.position))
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


def _path_problem(path: str) -> str | None:
    """Why `path` cannot name a file, or None."""
    if "\0" in path:
        return "the path contains a NUL byte"
    try:
        raw = os.fsencode(path)
    except (UnicodeError, ValueError):
        return "the path cannot be encoded for the file system"
    if len(raw) > MAX_PATH_BYTES:
        return f"the path is {len(raw)} bytes long, more than {MAX_PATH_BYTES}"
    longest = max((len(part) for part in raw.split(b"/")), default=0)
    if longest > MAX_NAME_BYTES:
        return f"a name in the path is {longest} bytes long, more than {MAX_NAME_BYTES}"
    return None


_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def read_text_file(path: str, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of the regular file `path` (at most `max_bytes`), without blocking on FIFOs or
    devices; a ValueError (or OSError) says what is wrong with it."""
    wrong = _path_problem(path)
    if wrong:
        raise ValueError(wrong)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    flags |= getattr(os, "O_NOCTTY", 0)
    fd = os.open(path, flags)
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = next((name for test, name in _KINDS if test(info.st_mode)), "not a regular file")
            raise ValueError(f"it is {kind}, not a regular file")
        if info.st_size > max_bytes:
            raise ValueError(f"it is {info.st_size} bytes, more than the {max_bytes} bytes a file may have")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > max_bytes:
            raise ValueError(f"it grew beyond the {max_bytes} bytes a file may have while it was read")
    finally:
        os.close(fd)
    data = b"".join(chunks)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise UnicodeError(
            f"line {line}, column {col}: byte 0x{data[exc.start]:02x} is not UTF-8 text") from None


def load_yaml_file(path: str, problems: Problems, loc: Location | None = None) -> Any:
    """Read and parse a YAML file; a missing, unreadable or impossible file is a problem at `loc` (the
    referrer) or at the file itself."""
    shown = shorten(path)
    try:
        text = read_text_file(path)
    except FileNotFoundError:
        problems.add(
            loc or Location(shown),
            f"file not found: {shown}",
            "check the path (relative paths are resolved from the referring file's folder)" if loc
            else f"check the path (relative to the current folder, {os.getcwd()})",
        )
        return None
    except UnicodeError as exc:
        problems.add(loc or Location(shown), f"cannot read {shown}: {exc}", "save the file as UTF-8 text")
        return None
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        problems.add(loc or Location(shown), f"cannot read {shown}: {reason}",
                     "give the path of a regular, readable YAML file")
        return None
    return load_yaml_text(text, path, problems)
