"""Export a tree as BehaviorTree.CPP 4 XML, with a TreeNodesModel, so that Groot2 can open it.

Node types whose semantics BehaviorTree.CPP has built in are written as its nodes (`Sequence`,
`ReactiveSequence`, `Fallback`, `ReactiveFallback`, `Parallel`, `Inverter`, `RetryUntilSuccessful`,
`Repeat`, `Timeout`, `Sleep`, `SetBlackboard`, `AlwaysSuccess`, `AlwaysFailure`); every other node
(skills, monitors, guards, condition leaves, strategy selectors, FSMs, their states (`fsm_state`, the
state's node as its child) and final states (`fsm_final`)) is written
under its own ID and declared in the `TreeNodesModel` with its ports (name, default, description),
as Groot2 requires. Port values are text: blackboard references as `{key}`, lists as `a;b;c`
(BehaviorTree.CPP's convention), conditions and decision trees as their one-line descriptions. The
export is for viewing and editing the structure; hybridtree itself runs the YAML.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable
from typing import Any

from executive.conditions import Condition
from executive.language import NodeSpec, StateSpec
from executive.loader import TreeDoc
from executive.node_types import NODE_TYPES
from executive.show import decision_lines
from skills.params import REQUIRED, Param, Ref

__all__ = ["BUILTIN_PORTS", "render_btcpp"]

BUILTIN_PORTS: dict[str, tuple[str, ...]] = {
    "Sequence": (), "ReactiveSequence": (), "Fallback": (), "ReactiveFallback": (),
    "Parallel": ("success_count", "failure_count"), "Inverter": (), "RetryUntilSuccessful": ("num_attempts",),
    "Repeat": ("num_cycles",), "Timeout": ("msec",), "Sleep": ("msec",),
    "SetBlackboard": ("value", "output_key"), "AlwaysSuccess": (), "AlwaysFailure": (),
}
"""BehaviorTree.CPP's built-in nodes this export uses, with their ports (Groot2 knows them)."""

_CATEGORY = {"composite": "Control", "decorator": "Decorator", "leaf": "Action", "special": "Control"}
_STRUCTURE = ("node", "nodes", "strategies", "states")


def _text(value: Any) -> str:
    if isinstance(value, Ref):
        return "{" + value.key + "}"
    if isinstance(value, Condition):
        return value.describe()
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return ";".join(_text(v) for v in value)
    if isinstance(value, dict):
        return ", ".join(f"{k}: {_text(v)}" for k, v in value.items())
    return "" if value is None else str(value)


class _Models:
    """The custom node models met while writing the tree (ID -> (category, ports))."""

    def __init__(self) -> None:
        self.models: dict[str, tuple[str, list[tuple[str, str, Param | None]]]] = {}

    def declare(self, node_id: str, category: str, ports: Iterable[tuple[str, str, Param | None]]) -> None:
        self.models.setdefault(node_id, (category, list(ports)))

    def element(self) -> ET.Element:
        root = ET.Element("TreeNodesModel")
        for node_id, (category, ports) in sorted(self.models.items()):
            model = ET.SubElement(root, category, ID=node_id)
            for name, direction, param in ports:
                port = ET.SubElement(model, f"{direction}_port", name=name)
                if param is not None:
                    if param.default is not REQUIRED and param.default is not None:
                        port.set("default", _text(param.default))
                    port.text = " ".join(x for x in (param.doc, f"[{param.unit}]" if param.unit else "") if x)
        return root


def _builtin(spec: NodeSpec) -> tuple[str, dict[str, str]] | None:
    """BehaviorTree.CPP's node for `spec` and its port values, where its semantics are the same."""
    v = spec.values
    match spec.type:
        case "sequence":
            return ("Sequence" if v["memory"] else "ReactiveSequence"), {}
        case "selector":
            return ("Fallback" if v["memory"] else "ReactiveFallback"), {}
        case "parallel" if v["policy"] in ("all", "one") and not v["synchronise"]:
            return "Parallel", {"success_count": "-1" if v["policy"] == "all" else "1", "failure_count": "1"}
        case "inverter":
            return "Inverter", {}
        case "retry":
            return "RetryUntilSuccessful", {"num_attempts": str(v["attempts"])}
        case "repeat":
            return "Repeat", {"num_cycles": str(v["times"])}
        case "timeout":
            return "Timeout", {"msec": str(round(1000 * v["seconds"]))}
        case "wait":
            return "Sleep", {"msec": str(round(1000 * v["seconds"]))}
        case "set" if not isinstance(v["value"], dict | list):
            return "SetBlackboard", {"output_key": v["key"], "value": _text(v["value"])}
        case "succeed":
            return "AlwaysSuccess", {}
        case "fail":
            return "AlwaysFailure", {}
    return None


def _element(spec: NodeSpec, models: _Models) -> ET.Element:
    builtin = _builtin(spec)
    if builtin is not None:
        tag, ports = builtin
        element = ET.Element(tag, name=spec.name, **ports)
    else:
        element = _custom(spec, models)
    for child in _children(spec, models):
        element.append(child if isinstance(child, ET.Element) else _element(child, models))
    return element


def _custom(spec: NodeSpec, models: _Models) -> ET.Element:
    if spec.skill is not None:
        params, category = spec.skill.params, "Action"
    else:
        node_type = NODE_TYPES[spec.type]
        params = tuple(p for p in node_type.fields if p.type not in _STRUCTURE)
        category = _CATEGORY[node_type.category]
    ports = [(p.name, "output" if p.type == "key" else "input", p) for p in params]
    models.declare(spec.type, category, ports)
    element = ET.Element(spec.type, name=spec.name)
    for p in params:
        value = spec.values.get(p.name)
        if p.type == "decision":
            element.set(p.name, " | ".join(line.strip() for line in decision_lines(value)))
        elif p.type == "conditions":
            element.set(p.name, "; ".join(c.describe() for c in value or ()))
        elif value is not None and (p.type == "key" or not (spec.skill is not None and value == p.default)):
            element.set(p.name, _text(value))
    return element


def _children(spec: NodeSpec, models: _Models) -> list[NodeSpec | ET.Element]:
    if spec.type != "fsm":
        return list(spec.children)
    states: dict[str, StateSpec] = spec.values["states"]
    out: list[NodeSpec | ET.Element] = []
    for name, state in states.items():
        if state.final is not None:
            models.declare("fsm_final", "Action", [("status", "input", None)])
            out.append(ET.Element("fsm_final", name=name, status=state.final))
            continue
        transitions = "; ".join(
            f"{t.on or ''}{' if ' + t.condition.describe() if t.condition else ''} -> {t.to}".strip()
            for t in state.transitions
        )
        models.declare("fsm_state", "Decorator", [("transitions", "input", None)])
        element = ET.Element("fsm_state", name=name, transitions=transitions)
        element.append(_element(state.node, models))
        out.append(element)
    return out


def render_btcpp(doc: TreeDoc) -> str:
    """The tree as BehaviorTree.CPP 4 XML (one BehaviorTree and its TreeNodesModel)."""
    models = _Models()
    root = ET.Element("root", BTCPP_format="4", main_tree_to_execute=doc.name)
    tree = ET.SubElement(root, "BehaviorTree", ID=doc.name)
    tree.append(_element(doc.root, models))
    root.append(models.element())
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
