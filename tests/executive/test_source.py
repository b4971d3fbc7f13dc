"""The located YAML reading: its values, every location and every problem are those of the reference
reading (`source_reference.py`, the reading before its fast paths), on the benchmark's 2000-node
tree, on every shipped and test tree, on hostile texts and on fuzzer mutations; the pure-Python
parser (the fallback without libyaml) gives the same values and problems as libyaml's."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import pytest
import yaml
from source_reference import reference_load_yaml_text

import executive.source as source
from executive.bench.executive import LOADING_NODES, _shape, yaml_text
from executive.errors import Location, Problems
from executive.source import SourceList, SourceMap, load_yaml_text
from tests.fuzz.fuzzer import cases, laughs
from tests.fuzz.test_fuzz import CORPUS

ROOT = Path(__file__).resolve().parents[2]
TREE_FILES = sorted(path for folder in ("trees", "tests/trees", "tests/broken_trees")
                    for path in (ROOT / folder).rglob("*.yaml"))

HOSTILE = {
    "duplicate_key": "a: 1\nb: 2\na: 3\n",
    "duplicate_after_merge": "base: &b {x: 1, y: 2}\nm:\n  <<: *b\n  x: 3\n",
    "merge_list": "a: &a {x: 1}\nb: &b {y: 2}\nc: {<<: [*a, *b], z: 3}\n",
    "merge_nested": "a: &a {x: 1}\nb: &b {<<: *a, y: 2}\nc: {<<: *b}\n",
    "merge_scalar": "a: &a 1\nb: {<<: *a}\n",
    "merge_list_of_scalar": "a: &a 1\nb: {<<: [*a]}\n",
    "merge_explicit_tag": "a: &a {x: 1}\nb: {!!merge <<: *a, y: 2}\n",
    "value_key": "a: {!!value =: 1, b: 2}\n",
    "value_text": "a: =\nb: [=, <<]\n",
    "yes_on_keys": "yes: 1\non: 2\nno: [off, true]\n",
    "number_keys": "1: a\n2.5: b\n0x1F: c\n~: d\n",
    "null_and_bool_keys": "null: 1\n!!bool true: 2\n",
    "mapping_key": "? {a: 1}\n: 2\nb: 3\n",
    "sequence_key": "? [a]\n: 2\n",
    "tags_bad": "a: !!int x\nb: !!float y\nc: !!bool maybe\nd: !!null 1\ne: !!seq {a: 1}\nf: !!map [1]\n",
    "tags_good": "a: !!int '3'\nb: !!float '1.5'\nc: !!str 12\nd: !!bool 'yes'\ne: !!null ''\nf: !!seq [1]\n",
    "tags_foreign": "a: !!python/object:os.system ls\nb: !custom 1\nc: !!binary aGVsbG8=\nd: !!set {a}\n",
    "tag_on_key": "!!int 1: a\n!!seq x: b\n",
    "numbers": "a: [1e6, 1.5E-3, -2e+3, .inf, -.inf, .nan, 0o17, 0x1F, 1_000, 1:20, 1.0e+9, 9e999]\n",
    "nan_twice": "a: [.nan, .nan, .NaN]\nb: .nan\n",
    "big_ints": "a: 1" + "0" * 400 + "\nb: 1" + "0" * 5000 + "\n",
    "dates_as_text": "a: 2001-12-14\nb: 2001-12-14t21:59:43.10-05:00\n",
    "quoted": "a: '1'\nb: \"true\"\nc: 'null'\nd: \"1e6\"\n",
    "aliases": "a: &a {x: [1, 2], y: z}\nb: *a\nc: [*a, *a]\nd: &s text\ne: *s\n",
    "recursive_alias": "a: &a [*a]\n",
    "laughs_7": laughs(7),
    "deep_block": "".join("  " * i + "a:\n" for i in range(210)) + "  " * 210 + "b: 1\n",
    "deep_flow": "a: " + "[" * 250 + "]" * 250 + "\n",
    "deep_alias": "a: &a " + "[" * 150 + "1" + "]" * 150 + "\nb: " + "[" * 60 + "*a" + "]" * 60 + "\n",
    "deep_key": "".join("  " * i + "a:\n" for i in range(199)) + "  " * 199 + "k: v\n",
    "at_depth_limit": "".join("- " * 200) + "x\n",
    "over_depth_limit": "".join("- " * 201) + "x\n",
    "empty_values": "a:\nb: ~\nc: ''\nd: []\ne: {}\n",
    "syntax_error": "a: [1, 2\nb: 3\n",
    "bad_indentation": "a:\n  b: 1\n c: 2\n",
    "undefined_alias": "a: *nothing\n",
    "duplicate_anchor": "a: &x 1\nb: &x 2\n",
    "two_documents": "a: 1\n---\nb: 2\n",
    "control_character": "a: b\x07c\n",
    "control_after_text": "é: ü\nb: c\x01\n",
    "tab_indent": "a:\n\tb: 1\n",
    "unicode": "ключ: значение\n名前: 値\nemoji: 😀\n",
    "empty": "",
    "comment_only": "# nothing\n",
    "scalar_document": "just text\n",
    "sequence_document": "- a\n- {b: 1}\n- [c, d]\n",
    "long_key": "x" * 5000 + ": 1\n" + "x" * 5000 + ": 2\n",
}
for _name, _text, _object, _expected in CORPUS:
    HOSTILE.setdefault(f"fuzz_{_name}", _text)


def _bench_text(kind: str) -> str:
    return yaml_text(_shape(LOADING_NODES), kind)


def _loc(loc: Location) -> tuple:
    assert type(loc) is Location, loc
    return loc.file, loc.line, loc.col, loc.via


def dump(value: Any) -> Any:
    """Everything the loader gives: each value with its type, each location (of every mapping,
    sequence, key, value and item), and nothing else in the location tables."""
    if isinstance(value, SourceMap):
        assert list(value.key_loc) == list(value.value_loc) == list(value), value
        return ("map", _loc(value.loc), [(type(k).__name__, repr(k), _loc(value.key_loc[k]),
                                          _loc(value.value_loc[k]), dump(v)) for k, v in value.items()])
    if isinstance(value, SourceList):
        assert len(value.item_loc) == len(value), value
        items = zip(value.item_loc, value, strict=True)
        return ("list", _loc(value.loc), [(_loc(at), dump(v)) for at, v in items])
    assert not isinstance(value, dict | list), value
    if isinstance(value, float) and math.isnan(value):
        return ("float", "nan")
    return (type(value).__name__, repr(value))


def _both(text: str, file: str = "t.yaml") -> tuple[tuple, tuple]:
    """(dump, problems) of the loader and of the reference on `text`."""
    new_problems, old_problems = Problems(), Problems()
    new = load_yaml_text(text, file, new_problems)
    old = reference_load_yaml_text(text, file, old_problems)
    return ((dump(new), [str(p) for p in new_problems.items]),
            (dump(old), [str(p) for p in old_problems.items]))


@pytest.mark.parametrize("kind", ["condition", "constant"])
def test_the_2000_node_bench_tree_reads_as_the_reference_reads_it(kind):
    new, old = _both(_bench_text(kind), "bench.yaml")
    assert new[1] == old[1] == []
    assert new[0] == old[0]
    assert len(str(new[0])) > 100_000  # the whole tree was compared


@pytest.mark.parametrize("path", TREE_FILES, ids=[str(p.relative_to(ROOT)) for p in TREE_FILES])
def test_every_tree_file_reads_as_the_reference_reads_it(path):
    new, old = _both(path.read_text(encoding="utf-8"), str(path))
    assert new == old


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_texts_give_the_reference_values_and_problems(name):
    new, old = _both(HOSTILE[name])
    assert new == old


def test_fuzzer_mutations_give_the_reference_values_and_problems():
    differing = [index for index, text, _ in cases(100, seed=12) if (pair := _both(text))[0] != pair[1]]
    assert differing == []


def test_the_comparison_sees_a_wrong_location(monkeypatch):
    """The comparison can fail: a builder whose text values sit one column off is caught."""
    real = source.Location

    def shifted(file: str, line: int = 1, col: int = 1, via: tuple = ()) -> Location:
        return real(file, line, col + 1, via)

    text = "a: {b: text, c: [x, 1]}\n"
    assert _both(text)[0] == _both(text)[1]
    monkeypatch.setattr(source, "Location", shifted)
    new, old = _both(text)
    assert new[0] != old[0]


def _use_pure_python(monkeypatch) -> type:
    """The loader on PyYAML's pure-Python parser, as where libyaml is missing."""
    reader = type("PureReader", (source._Resolving, yaml.SafeLoader), {})
    monkeypatch.setattr(source, "_Reader", reader)
    monkeypatch.setattr(source, "_BASE_LOADER", yaml.SafeLoader)
    return reader


def _read(load: Callable[[str, str, Problems], Any], text: str) -> tuple:
    problems = Problems()
    return dump(load(text, "t.yaml", problems)), [str(p) for p in problems.items]


def test_the_pure_python_parser_is_used(monkeypatch):
    reader = _use_pure_python(monkeypatch)
    assert type(source._Reader("a: 1")) is reader
    assert not isinstance(source._Reader("a: 1"), yaml.CSafeLoader)
    assert _read(load_yaml_text, "a: [1, x]\n")[0] == _read(reference_load_yaml_text, "a: [1, x]\n")[0]


READ_PROBLEMS = [name for name in sorted(HOSTILE) if name not in (
    "syntax_error", "bad_indentation", "undefined_alias", "fuzz_undefined_alias", "duplicate_anchor",
    "two_documents", "tab_indent", "long_key",
)]
"""Texts whose problems come from reading the values, not from the parser (whose wording differs
between libyaml and PyYAML's pure-Python parser)."""


@pytest.mark.parametrize("name", READ_PROBLEMS)
def test_the_pure_python_parser_gives_the_values_and_problems_of_libyaml(name, monkeypatch):
    text = HOSTILE[name]
    fast = _read(load_yaml_text, text)
    reference = _read(partial(reference_load_yaml_text, base=yaml.SafeLoader), text)
    _use_pure_python(monkeypatch)
    assert _read(load_yaml_text, text) == reference == fast


@pytest.mark.parametrize("path", [p for p in TREE_FILES if "broken" not in str(p)] + ["bench"],
                         ids=lambda p: p if isinstance(p, str) else str(p.relative_to(ROOT)))
def test_the_pure_python_parser_reads_every_tree_as_libyaml(path, monkeypatch):
    text = _bench_text("condition") if path == "bench" else path.read_text(encoding="utf-8")
    fast = _read(load_yaml_text, text)
    _use_pure_python(monkeypatch)
    assert _read(load_yaml_text, text) == fast


def _events(text: str) -> Any:
    """The event reading of `text` (`source._read_events`), or `_Unusual` when it leaves the text to
    the general reading."""
    try:
        return source._read_events(text, "t.yaml")
    except source._Unusual:
        return source._Unusual


@pytest.mark.parametrize("path", [p for p in TREE_FILES if "broken" not in str(p)] + ["bench"],
                         ids=lambda p: p if isinstance(p, str) else str(p.relative_to(ROOT)))
def test_the_event_reading_reads_every_tree_as_the_reference(path):
    """The fast reading is the one used on the trees (none of them needs the general reading)."""
    text = _bench_text("condition") if path == "bench" else path.read_text(encoding="utf-8")
    problems = Problems()
    reference = reference_load_yaml_text(text, "t.yaml", problems)
    value = _events(text)
    assert value is not source._Unusual
    assert problems.items == []
    assert dump(value) == dump(reference)


def test_the_event_reading_leaves_every_problem_to_the_general_reading():
    """On every hostile text, tree and fuzzer mutation, the event reading either gives the reference's
    value (where the reference reports nothing) or leaves the text to the general reading; it never
    gives a value where the reference reports a problem (a flow nesting too deep is found before)."""
    texts = [*HOSTILE.values(), *(p.read_text(encoding="utf-8") for p in TREE_FILES),
             *(text for _, text, _ in cases(150, seed=7))]
    read = left = 0
    for text in texts:
        problems = Problems()
        reference = reference_load_yaml_text(text, "t.yaml", problems)
        value = _events(text)
        if value is source._Unusual:
            left += 1
            continue
        read += 1
        assert [str(p) for p in problems.items] == [] or source._too_deep(text) is not None, text
        assert dump(value) == dump(reference), text
    assert read > 50 and left > 50  # both readings were exercised


@pytest.mark.parametrize("text", [
    "a: &x 1\n", "a: *x\n", "a: !!str 1\n", "a: ! 1\n", "<<: {a: 1}\n", "a: 1\na: 2\n", "1: a\n1.0: b\n",
    "~: 1\n", "? [a]\n: 1\n", "a: 1\n---\nb: 2\n", "a: [1\n", "a: b\x07\n", "a: !!int 1\n", "- <<\n",
    "a: 1" + "0" * 5000 + "\n", "".join("- " * 201) + "x\n", "[" + "a, " * 50_000 + "]\n",
])
def test_the_event_reading_leaves_the_unusual_to_the_general_reading(text):
    assert _events(text) is source._Unusual


def test_the_event_reading_keeps_yaml_1_2_numbers_and_names():
    value = _events("on: [yes, 1e6, 0x1F, .nan, 2001-12-14, =, '1', null, '']\n1: x\n2.5: y\n")
    assert list(value) == ["on", 1, 2.5]
    items = value["on"]
    assert items[:3] == [True, 1e6, 31] and math.isnan(items[3])
    assert items[4:] == ["2001-12-14", "=", "1", None, ""]


def test_the_depth_bound_skips_the_scan_only_where_the_scan_finds_nothing():
    """`_too_deep` (a bound, then the character scan where the bound exceeds the limit) gives the
    scan's answer on texts of brackets, quotes, comments and line ends, deep and shallow."""
    import random

    rng = random.Random(12)
    found = 0
    texts = [_bench_text("condition"), *HOSTILE.values()]
    for _ in range(4000):
        text = "".join(rng.choice("[]{}'\"#\n \t,:-abé😀") for _ in range(rng.choice([5, 50, 400, 2000])))
        opening = rng.choice(["", "[" * rng.randint(150, 260), "{" * rng.randint(150, 260)])
        texts.append(opening + text if rng.random() < 0.5 else text + opening)
    for text in texts:
        expected = source._flow_depth_scan(text)
        if text.count("[") + text.count("{") <= source.MAX_DEPTH:
            assert expected is None
        assert source._too_deep(text) == expected, text
        found += expected is not None
    assert 200 < found < len(texts) - 200


_WORDS = ["a", "yes", "No", "on", "~", "null", "1", "-2", "0x1F", "0o17", "1_000", "1:20", "1e6",
          "1.5E-3", ".inf", "-.Inf", ".nan", "2001-12-14", "=", "<<", "true", "é", "x y", "3.0", "+1",
          ".5", "1e", "0b101", "012"]


def _random_value(rng: Any, depth: int) -> Any:
    """A random YAML value: words that resolve to every scalar tag, numbers, nested collections."""
    draw = rng.random()
    if depth > 4 or draw < 0.5:
        return rng.choice([*_WORDS, 12, -3.5, None, True])
    if draw < 0.75:
        return [_random_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    return {f"{rng.choice(_WORDS)}{rng.randint(0, 3)}" if rng.random() < 0.8 else rng.choice(_WORDS):
            _random_value(rng, depth + 1) for _ in range(rng.randint(0, 4))}


def test_random_documents_read_as_the_reference_reads_them():
    """Random documents in block, flow and mixed style, with plain words written as they are, give
    the reference's values, locations and problems; most are read from the event stream."""
    import random

    rng = random.Random(5)
    read = 0
    for _ in range(300):
        text = yaml.dump(_random_value(rng, 0), default_flow_style=rng.choice([True, False, None]),
                         allow_unicode=True, sort_keys=False)
        words = "".join(f"k{j}: {rng.choice(_WORDS)}\n" for j in range(rng.randint(1, 6)))
        text = words + "x:\n" + "".join(f"  {line}\n" for line in text.splitlines())
        new, old = _both(text)
        assert new == old, text
        read += _events(text) is not source._Unusual
    assert read > 200
