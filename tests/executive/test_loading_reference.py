"""A loaded tree is the one a loading without the loader's shortcuts gives: every node, value,
condition, parameter, blackboard value and location (and every problem) of every shipped tree with
every object file, of the test trees and of the 2000-node benchmark tree is the same when the YAML
is read by the reference reading (`source_reference.py`: every location made at once, no event
reading) and every condition is parsed on its own (no reuse of an earlier parse of its content)."""

from __future__ import annotations

import dataclasses
import enum
import math
from pathlib import Path
from typing import Any

import pytest
from source_reference import reference_load_yaml_text

import executive.conditions as conditions
import executive.source as source
from executive.bench.executive import LOADING_NODES, _shape, yaml_text
from executive.errors import Location, ValidationError
from executive.loader import load_tree

ROOT = Path(__file__).resolve().parents[2]
TREES = sorted((ROOT / "trees").glob("*.yaml"))
OBJECTS = [None, *sorted(path.stem for path in (ROOT / "trees" / "objects").glob("*.yaml"))]
TEST_TREES = sorted((ROOT / "tests" / "trees").glob("*.yaml")) + sorted(
    (ROOT / "tests" / "broken_trees").glob("*.yaml"))


def state(value: Any, seen: dict[int, Any] | None = None) -> Any:
    """Everything `value` holds, recursively: types, dataclass fields, object attributes, locations
    (with the subtree uses that reached them); an object met twice is named by its first place."""
    seen = {} if seen is None else seen
    if value is None or isinstance(value, bool | int | str | bytes):
        return type(value).__name__, repr(value)
    if isinstance(value, float):
        return "float", "nan" if math.isnan(value) else repr(value)
    if isinstance(value, type):
        return "class", value.__module__, value.__qualname__
    if isinstance(value, enum.Enum) or callable(value) and not hasattr(value, "__dict__"):
        return "named", repr(value)
    if type(value) is Location:
        return "loc", value.file, value.line, value.col, state(value.via, seen)
    if id(value) in seen:
        return "seen", seen[id(value)][0]
    seen[id(value)] = (len(seen), value)  # kept alive, so that no other object takes its id
    name = type(value).__name__
    if isinstance(value, dict):
        return name, [(state(k, seen), state(v, seen)) for k, v in value.items()]
    if isinstance(value, list | tuple):
        return name, [state(v, seen) for v in value]
    if isinstance(value, set | frozenset):
        return name, sorted(repr(state(v, seen)) for v in value)
    if dataclasses.is_dataclass(value):
        return name, [(f.name, state(getattr(value, f.name), seen)) for f in dataclasses.fields(value)]
    if hasattr(value, "tolist"):
        return name, value.tolist()
    attributes = dict(getattr(value, "__dict__", {}))
    for cls in type(value).__mro__:
        attributes.update((slot, getattr(value, slot)) for slot in getattr(cls, "__slots__", ())
                          if hasattr(value, slot))
    return name, sorted((k, state(v, seen)) for k, v in attributes.items()) or repr(value)


def _loaded(path: Path, object_name: str | None) -> Any:
    try:
        return state(load_tree(path, object_name))
    except ValidationError as exc:
        return "problems", str(exc)


def _both(path: Path, object_name: str | None, monkeypatch: pytest.MonkeyPatch) -> tuple[Any, Any]:
    """(the loader's tree, the tree without its shortcuts) of `path` with `object_name`."""
    loaded = _loaded(path, object_name)
    with monkeypatch.context() as patch:
        patch.setattr(source, "load_yaml_text", reference_load_yaml_text)
        patch.setattr(conditions._Template, "of", classmethod(lambda *args: None))
        reference = _loaded(path, object_name)
    return loaded, reference


@pytest.mark.parametrize("path", TREES, ids=[path.name for path in TREES])
def test_every_shipped_tree_with_every_object_loads_as_without_shortcuts(path, monkeypatch):
    docs = 0
    for object_name in OBJECTS:
        loaded, reference = _both(path, object_name, monkeypatch)
        assert loaded == reference, object_name
        docs += loaded[0] == "TreeDoc"
    assert docs >= 2  # the tree alone and at least one object gave a tree to compare


@pytest.mark.parametrize("path", TEST_TREES, ids=[path.name for path in TEST_TREES])
def test_every_test_tree_loads_as_without_shortcuts(path, monkeypatch):
    loaded, reference = _both(path, "fragile" if "broken" not in path.parts[-2] else None, monkeypatch)
    assert loaded == reference


def test_the_2000_node_bench_tree_loads_as_without_shortcuts(tmp_path, monkeypatch):
    path = tmp_path / "bench.yaml"
    path.write_text(yaml_text(_shape(LOADING_NODES), "condition"), encoding="utf-8")
    loaded, reference = _both(path, None, monkeypatch)
    assert loaded[0] == "TreeDoc"
    assert loaded == reference
    assert len(str(loaded)) > 1_000_000  # the whole tree was compared


def test_the_comparison_sees_a_location_one_column_off(tmp_path, monkeypatch):
    """The comparison can fail: a reading whose condition locations sit one column off is caught."""
    path = tmp_path / "bench.yaml"
    path.write_text(yaml_text(_shape(20), "condition"), encoding="utf-8")
    loaded = _loaded(path, None)

    def shifted(text: str, file: str, problems: Any) -> Any:
        data = source.load_yaml_text.__wrapped__(text, file, problems)
        children = data["root"]["sequence"]["children"][0]["selector"]["children"]
        check = children[0]["condition"]["check"]
        check.loc = Location(file, check.loc.line, check.loc.col + 1)
        return data

    shifted.__wrapped__ = source.load_yaml_text
    with monkeypatch.context() as patch:
        patch.setattr(source, "load_yaml_text", shifted)
        assert _loaded(path, None) != loaded
