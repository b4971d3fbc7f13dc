"""Reusable subtrees: `subtrees:` definitions with declared arguments, `use:` nodes, and problems
inside a use reported at both the use and the definition."""

from __future__ import annotations

from pathlib import Path

import fake_skills  # noqa: F401  (registers the fake_* skills)
import pytest

from executive.errors import ValidationError
from executive.loader import load_tree
from executive.testing import Harness

ROOT = Path(__file__).resolve().parents[2]

GUARDED = """\
inputs: [target]
subtrees:
  guarded:
    args:
      step: {type: node, doc: the leaf to guard}
      limit: {type: number, default: 60}
      detection: {type: key}
    root:
      monitor:
        abort_if: [{force_above: $limit}]
        succeed_if: [{exists: $detection.done}]
        child:
          sequence:
            - wait: 0.02
            - $step
root:
  sequence:
    - use: {tree: guarded, args: {step: {fake_cut: {}}, detection: target}}
    - use: {tree: guarded, name: second, args: {step: succeed, limit: 5, detection: target}}
"""


def _write(tmp_path, text: str) -> Path:
    path = tmp_path / "tree.yaml"
    path.write_text(text)
    return path


def _problems(path: Path) -> list[str]:
    with pytest.raises(ValidationError) as caught:
        load_tree(path)
    return [str(p) for p in caught.value.problems]


def test_a_use_is_the_definition_with_its_arguments(tmp_path):
    doc = load_tree(_write(tmp_path, GUARDED))
    paths = [n.path for n in doc.root.walk()]
    assert paths == ["sequence", "sequence/monitor", "sequence/monitor/sequence",
                     "sequence/monitor/sequence/wait", "sequence/monitor/sequence/fake_cut",
                     "sequence/second", "sequence/second/sequence", "sequence/second/sequence/wait",
                     "sequence/second/sequence/succeed"]
    first, second = doc.root.children
    limits = [[c.describe() for c in use.values["abort_if"]] for use in (first, second)]
    assert limits[0] != limits[1]
    assert [k for k, _ in first.reads if k.startswith("target")] == ["target.done"]


def test_a_used_subtree_ticks_like_the_inline_tree(tmp_path):
    h = Harness(_write(tmp_path, GUARDED), scripts={"fake_cut": "RS"})
    h.tick(3)  # the wait ends in the third tick, and the step starts
    h.assert_status("sequence/monitor/sequence/fake_cut", "RUNNING")
    h.set("target", {"done": True})
    h.tick()
    h.assert_status("sequence/monitor", "SUCCESS")


def test_a_problem_inside_a_definition_is_reported_at_the_definition_and_every_use(tmp_path):
    text = GUARDED.replace("- wait: 0.02", "- wait: {seconds: fast}")
    found = _problems(_write(tmp_path, text))
    lines = text.splitlines()
    wait = next(i for i, line in enumerate(lines) if "fast" in line) + 1
    col = lines[wait - 1].index("fast") + 1
    uses = [i + 1 for i, line in enumerate(lines) if "- use:" in line]
    at = {line.split(": error: ")[0].split(":", 1)[1]: line for line in found}
    assert "'seconds' of 'wait' must be a number" in at[f"{wait}:{col}"]
    assert "(in subtree 'guarded')" in at[f"{wait}:{col}"]
    for use in uses:
        line = at[f"{use}:7"]
        assert line.endswith("(hint: write a plain number; units are fixed by the parameter name/doc)")
        assert "in subtree 'guarded' (defined at line 3:3)" in line and f"(at line {wait}:{col})" in line
    assert len(found) == 3, found


def test_a_bad_argument_is_reported_at_the_use(tmp_path):
    text = GUARDED.replace("step: {fake_cut: {}}", "step: {fake_cutt: {}}").replace("limit: 5", "limt: 5")
    found = _problems(_write(tmp_path, text))
    assert any(":18:" in line and "unknown node type 'fake_cutt'" in line for line in found), found
    assert any(":19:" in line and "unknown argument 'limt' of subtree 'guarded'" in line
               and "did you mean 'limit'" in line for line in found), found


@pytest.mark.parametrize(("change", "message"), [
    (("tree: guarded, name", "tree: guardd, name"), "no subtree named 'guardd' in this file"),
    ((", detection: target}}\n", "}}\n"), "is missing argument 'detection'"),
    (("limit: 5", "limit: high"), "argument 'limit' of subtree 'guarded' must be a number"),
    (("$limit}", "$limits}"), "'$limits' is not an argument of subtree 'guarded'"),
    (("- $step", "- succeed"), "argument 'step' of subtree 'guarded' is never used"),
    (("- $step", "- use: {tree: guarded, args: {step: succeed, detection: target}}"), "subtree cycle"),
])
def test_subtree_mistakes(tmp_path, change, message):
    found = _problems(_write(tmp_path, GUARDED.replace(*change)))
    assert any(message in line for line in found), found


def test_cutting_tree_defines_its_guarded_cut_once():
    text = (ROOT / "trees" / "cutting.yaml").read_text()
    assert text.count("monitor:") == 1 and text.count("abort_if:") == 1
    assert text.count("use: {tree: guarded_cut") == 3
    doc = load_tree(ROOT / "trees" / "cutting.yaml", "carrot")
    paths = {n.path for n in doc.root.walk()}
    for strategy in ("slice", "saw", "chop"):
        assert {f"cutting/cut/{strategy}", f"cutting/cut/{strategy}/sequence/above_cut",
                f"cutting/cut/{strategy}/sequence/{strategy}"} <= paths
