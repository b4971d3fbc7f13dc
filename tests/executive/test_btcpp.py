"""`hybridtree show --format btcpp`: BehaviorTree.CPP 4 XML that Groot2 can open (every node's model
declared with named ports, every port written declared, children as each node category allows)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import fake_skills  # noqa: F401  (registers the fake_* skills the test trees use)
import pytest

from executive.btcpp import BUILTIN_PORTS, render_btcpp
from executive.cli import main
from executive.loader import load_tree

ROOT = Path(__file__).resolve().parents[2]
TREES = [ROOT / "trees" / "cutting.yaml", ROOT / "trees" / "reach.yaml",
         ROOT / "tests" / "trees" / "nodes.yaml", ROOT / "tests" / "trees" / "fsm_walk.yaml",
         ROOT / "tests" / "trees" / "strategy_fallback.yaml"]
CATEGORIES = ("Action", "Condition", "Control", "Decorator", "SubTree")


def _check_groot_rules(xml: str) -> tuple[ET.Element, int]:
    root = ET.fromstring(xml)
    assert root.tag == "root" and root.get("BTCPP_format") == "4"
    trees = root.findall("BehaviorTree")
    assert [t.get("ID") for t in trees] == [root.get("main_tree_to_execute")]
    models = {}
    for model in root.find("TreeNodesModel"):
        assert model.tag in CATEGORIES and model.get("ID"), ET.tostring(model)
        ports = [p.get("name") for p in model]
        assert all(ports) and len(ports) == len(set(ports)), model.get("ID")
        assert all(p.tag in ("input_port", "output_port", "inout_port") for p in model)
        models[model.get("ID")] = (model.tag, set(ports))
    count = 0
    for element in trees[0].iter():
        if element is trees[0]:
            continue
        count += 1
        if element.tag in BUILTIN_PORTS:
            allowed, category = set(BUILTIN_PORTS[element.tag]), None
        else:
            assert element.tag in models, f"node {element.tag!r} has no model in TreeNodesModel"
            category, allowed = models[element.tag]
        assert set(element.attrib) - {"name"} <= allowed, (element.tag, element.attrib)
        children = len(element)
        if category in ("Action", "Condition"):
            assert children == 0, element.tag
        if category == "Decorator":
            assert children == 1, element.tag
    return root, count


@pytest.mark.parametrize("tree", TREES, ids=lambda p: p.name)
def test_the_export_follows_the_rules_groot2_needs(tree):
    doc = load_tree(tree)
    _, count = _check_groot_rules(render_btcpp(doc))
    states = [st for s in doc.root.walk() if s.type == "fsm" for st in s.values["states"].values()]
    # every node, plus a wrapper per FSM state and an element per final state
    assert count == len(list(doc.root.walk())) + len(states)


def test_builtin_semantics_map_to_behaviortree_cpp_nodes_and_references_to_ports():
    root, _ = _check_groot_rules(render_btcpp(load_tree(TREES[0], "carrot")))
    tree = root.find("BehaviorTree")
    assert tree[0].tag == "Sequence"  # memory: resumes at the running child, as BT.CPP's Sequence
    approach = tree.find(".//approach[@name='above_cut']")
    assert approach.get("to") == "{target.cut_point}" and approach.get("offset") == "-0.11;0;0.13"
    assert tree.find(".//detect").get("out") == "target"  # an output port is always written
    monitor = tree.find(".//monitor[@name='saw']")
    assert "force_above params.force_limit_N" in monitor.get("abort_if")
    assert monitor.get("succeed_if") == "cut_through"


def test_show_writes_the_export(tmp_path, capsys):
    out = tmp_path / "cutting.xml"
    assert main(["show", str(TREES[0]), "--format", "btcpp", "--out", str(out)]) == 0
    _check_groot_rules(out.read_text())
