"""`hybridtree show` text and diagrams, and custom condition kinds from the registry."""

from __future__ import annotations

import shutil
from pathlib import Path

import fake_skills  # noqa: F401
import pytest

from executive.cli import main
from executive.conditions import Condition, register_condition
from executive.testing import Harness
from skills.params import Param

TREES = Path(__file__).resolve().parents[1] / "trees"


def test_show_text_has_types_names_params_and_strategy_table(capsys):
    assert main(["show", str(TREES / "strategy_fallback.yaml")]) == 0
    out = capsys.readouterr().out
    assert "cut [strategy_selector]" in out
    assert "if target.class == carrot:" in out and "-> saw, chop" in out
    assert "if target.width_m < 0.05:" in out
    assert "fake_move  to=target.cut_point offset=[0, 0, 0.05]" in out


def test_show_fsm_and_object_order(capsys, tmp_path):
    assert main(["show", str(TREES / "fsm_walk.yaml")]) == 0
    out = capsys.readouterr().out
    assert "state press: if force_above 15 N -> pass; on failure -> aborted" in out
    assert "state done: final success" in out


def test_show_dot_is_a_digraph_with_every_node(tmp_path, capsys):
    out_file = tmp_path / "tree.dot"
    assert main(["show", str(TREES / "fsm_walk.yaml"), "--format", "dot", "--out", str(out_file)]) == 0
    dot = out_file.read_text()
    assert dot.startswith('digraph "fsm_walk" {') and dot.rstrip().endswith("}")
    assert dot.count("->") == 3 + 6  # 3 tree edges + 6 transitions
    assert 'label="done\\n(final success)", shape=doublecircle' in dot


def test_show_svg_uses_graphviz_or_says_how_to_get_it(tmp_path, capsys):
    out_file = tmp_path / "tree.svg"
    code = main(["show", str(TREES / "nodes.yaml"), "--format", "svg", "--out", str(out_file)])
    if shutil.which("dot"):
        assert code == 0 and out_file.read_text().lstrip().startswith("<?xml")
    else:
        assert code == 3 and not out_file.exists()
        assert "apt-get install graphviz" in capsys.readouterr().err
        assert (tmp_path / "tree.dot").exists()


def test_object_strategy_order_replaces_the_decision(tmp_path):
    (tmp_path / "objects").mkdir()
    (tmp_path / "tree.yaml").write_text((TREES / "strategy_fallback.yaml").read_text())
    (tmp_path / "objects" / "carrot.yaml").write_text("strategy_order: {cut: [chop, saw]}\n")
    h = Harness(tmp_path / "tree.yaml", object_name="carrot", scripts={"chop": "R"})
    h.set("target", {"class": "carrot"})
    h.tick()
    h.assert_strategy("chop")
    assert h.assert_event("strategy_decision")["reasons"] == ["strategy order given by the object file"]


@register_condition
class FakeCutThrough(Condition):
    """Test double of a task condition written as a bare word: holds when the blackboard says so."""

    kind = "fake_cut_through"
    doc = "test double"
    syntax = "fake_cut_through"
    params = (Param("depth", "read", default="cut_depth_m", doc="key holding the cut depth"),)
    bare = True

    def __init__(self, depth: str = "cut_depth_m") -> None:
        self.depth_key = depth

    def holds(self, ctx):
        return bool(ctx.blackboard.get(self.depth_key, 0.0) > 0.02)


def test_registered_condition_kinds_work_in_trees(tmp_path):
    tree = tmp_path / "tree.yaml"
    tree.write_text("inputs: [cut_depth_m]\nroot:\n  monitor:\n    succeed_if: [fake_cut_through]\n"
                    "    child: running\n")
    h = Harness(tree)
    h.set("cut_depth_m", 0.01)
    h.tick()
    h.assert_status("monitor", "RUNNING")
    h.set("cut_depth_m", 0.03)
    h.tick()
    h.assert_status("monitor", "SUCCESS")


def test_bare_word_for_a_condition_with_a_body_is_an_error(tmp_path, capsys):
    tree = tmp_path / "tree.yaml"
    tree.write_text("root:\n  monitor:\n    abort_if: [force_above]\n    child: running\n")
    assert main(["validate", str(tree)]) == 1
    assert f"{tree}:3:16: error: condition 'force_above' needs a value" in capsys.readouterr().err


@pytest.mark.parametrize("pattern", ["nope", "main/zzz*"])
def test_script_pattern_matching_nothing_lists_paths(pattern):
    with pytest.raises(ValueError, match="match no node; paths are"):
        Harness(TREES / "nodes.yaml", scripts={pattern: "S"})


def test_the_diagram_keeps_every_label_whole_with_monitor_conditions_and_the_decision_table():
    from executive.loader import load_tree
    from executive.show import render_dot

    dot = render_dot(load_tree(Path(__file__).resolve().parents[2] / "trees" / "cutting.yaml"))
    text = dot.replace("\\l", " ").replace("  ", " ")
    assert "offset_along=target.cutting_direction" in text  # wrapped at words, never cut
    for condition in ("abort_if: force_above params.force_limit_N", "left_workspace workspace",
                      "succeed_if: cut_through"):
        assert condition in text
    assert "strategy table:" in text
    assert "if target.class == carrot: -> saw, chop, slice" in " ".join(text.split())
