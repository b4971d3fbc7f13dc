"""Validation reports every problem of a tree and its object file in one pass: structural problems
(node types, parameters) do not hide the whole-tree checks (record fields, numbers, object file)."""

from __future__ import annotations

import pytest

from executive.errors import ValidationError
from executive.loader import load_tree

TREE = """\
name: mixed
scene: cutting_vegetable
params: {force_limit_N: 80.0}
root:
  sequence:
    - detect: {target: any, out: target}
    - selctor:
        - succeed
    - approach: {to: target.cut_point, offset: [0, 0, 0.05], stiffness_N_m: -5}
    - wait: {seconds: fast}
    - approach: {to: target.cut_pont}
    - monitor:
        abort_if: [{force_above: params.force_limit_N}]
        child: {saw: {target: target}}
"""
OBJECT = """\
params: {force_limit_N: high, torque: 3}
blackboard: 5
strategy_order: {cutx: [saw]}
colour: red
"""


def _problems(tmp_path) -> list[tuple[str, int, int, str]]:
    (tmp_path / "objects").mkdir()
    tree = tmp_path / "mixed.yaml"
    tree.write_text(TREE)
    (tmp_path / "objects" / "carrot.yaml").write_text(OBJECT)
    with pytest.raises(ValidationError) as caught:
        load_tree(tree, "carrot")
    return [(p.loc.file, p.loc.line, p.loc.col, p.message) for p in caught.value.problems]


def test_every_problem_is_reported_at_once(tmp_path):
    found = _problems(tmp_path)
    expected = [
        ("mixed.yaml", 7, 7, "unknown node type 'selctor'"),
        ("mixed.yaml", 9, 77, "'stiffness_N_m' of 'approach' = -5 N/m is below the minimum"),
        ("mixed.yaml", 10, 23, "'seconds' of 'wait' must be a number"),
        ("mixed.yaml", 11, 22, "has no field 'cut_pont'"),
        ("carrot.yaml", 1, 25, "'params.force_limit_N' must be a number, got 'high'"),
        ("carrot.yaml", 1, 31, "object parameter 'torque' is not declared"),
        ("carrot.yaml", 2, 13, "'blackboard' must be a mapping"),
        ("carrot.yaml", 3, 18, "no strategy_selector named 'cutx'"),
        ("carrot.yaml", 4, 1, "unknown object-file field 'colour'"),
    ]
    for file, line, col, text in expected:
        assert any(f.endswith("/" + file) and (l, c) == (line, col) and text in m for f, l, c, m in found), (
            f"{file}:{line}:{col} {text!r} not in {found}")
    assert len(found) == len(expected), found


def test_problems_are_sorted_by_file_and_line(tmp_path):
    found = _problems(tmp_path)
    keys = [(p[0], p[1], p[2]) for p in found]
    assert keys == sorted(keys)


def test_a_node_that_cannot_be_parsed_does_not_report_its_keys_as_unwritten(tmp_path):
    """A misspelt `detect` may be what writes `target`: its reads are not reported as unwritten."""
    tree = tmp_path / "t.yaml"
    tree.write_text("root:\n  sequence:\n    - detcet: {target: any, out: target}\n"
                    "    - approach: {to: target.cut_point}\n    - approach: {to: other.cut_point}\n")
    with pytest.raises(ValidationError) as caught:
        load_tree(tree)
    messages = [p.message for p in caught.value.problems]
    assert any("unknown node type 'detcet'" in m for m in messages)
    assert any("'other.cut_point' is read here but no node writes it" in m for m in messages)
    assert not any("'target.cut_point'" in m for m in messages), messages
