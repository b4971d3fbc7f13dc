"""`hybridtree show`: a tree as indented text (types, names, key parameters, the strategy table) or as
a Graphviz DOT diagram."""

from __future__ import annotations

from typing import Any

from executive.blackboard import Ref
from executive.conditions import Condition
from executive.decision import CategoricalTest, NumericTest, Ranking
from executive.language import NodeSpec
from executive.loader import TreeDoc


def _value(value: Any) -> str:
    if isinstance(value, Ref):
        return value.key
    if isinstance(value, Condition):
        return value.describe()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return str(value)


def key_params(spec: NodeSpec) -> str:
    """`name=value` for the parameters worth seeing (not children, not defaults of skills)."""
    return " ".join(key_param_items(spec))


def key_param_items(spec: NodeSpec, conditions: bool = True) -> list[str]:
    """`key_params`, one item per parameter (conditions: include a monitor's abort_if / succeed_if)."""
    parts = []
    defaults = {p.name: p.default for p in spec.skill.params} if spec.skill else {}
    for key, value in spec.values.items():
        if key in ("child", "children", "strategies", "states", "decide") or isinstance(value, NodeSpec):
            continue
        if spec.skill is not None and key in defaults and value == defaults[key]:
            continue
        if key in ("abort_if", "succeed_if") and (not value or not conditions):
            continue
        if key in ("abort_if", "succeed_if"):
            parts.append(f"{key}=[" + "; ".join(c.describe() for c in value) + "]")
        elif key == "initial":
            parts.append(f"initial={value}")
        else:
            parts.append(f"{key}={_value(value)}")
    return parts


def decision_lines(node: Any, indent: str = "") -> list[str]:
    """The decision tree as rules, one line per branch."""
    if node is None:
        return [f"{indent}-> (no strategy: the selector fails)"]
    if isinstance(node, Ranking):
        return [f"{indent}-> {', '.join(node.strategies)}"]
    lines = []
    if isinstance(node, CategoricalTest):
        for value, sub in node.cases.items():
            lines.append(f"{indent}if {node.key} == {value}:")
            lines += decision_lines(sub, indent + "    ")
        lines.append(f"{indent}otherwise:")
        lines += decision_lines(node.default, indent + "    ")
    elif isinstance(node, NumericTest):
        threshold = _value(node.threshold)
        lines.append(f"{indent}if {node.key} < {threshold}:")
        lines += decision_lines(node.below, indent + "    ")
        lines.append(f"{indent}if {node.key} >= {threshold}:")
        lines += decision_lines(node.above, indent + "    ")
        if node.default is not None:
            lines.append(f"{indent}if {node.key} is missing:")
            lines += decision_lines(node.default, indent + "    ")
    return lines


def strategy_table_lines(doc: TreeDoc, spec: NodeSpec) -> list[str]:
    """A strategy selector's decision table (and the object file's order, if it replaces it)."""
    order = doc.strategy_order.get(spec.name)
    head = "strategy table" + (f" (object file order: {', '.join(order)})" if order else "") + ":"
    return [head, *("  " + line for line in decision_lines(spec.values["decide"]))]


def render_text(doc: TreeDoc) -> str:
    header = [f"tree {doc.name} ({doc.file})"]
    settings = [f"tick_hz={doc.tick_hz:g}", f"max_time_s={doc.max_time_s:g}"]
    if doc.scene:
        settings.insert(0, f"scene={doc.scene}")
    if doc.controller:
        settings.append("controller=" + ", ".join(f"{k}: {_value(v)}" for k, v in doc.controller.items()))
    if doc.object_name:
        settings.append(f"object={doc.object_name}")
    header.append("  " + "  ".join(settings))
    if doc.params:
        header.append("  params: " + ", ".join(f"{k}={_value(v)}" for k, v in doc.params.items()))
    if doc.inputs:
        header.append("  inputs: " + ", ".join(doc.inputs))
    lines = header + [""]

    def walk(spec: NodeSpec, prefix: str, last: bool, top: bool) -> None:
        branch = "" if top else ("└─ " if last else "├─ ")
        label = spec.name if spec.name == spec.type else f"{spec.name} [{spec.type}]"
        params = key_params(spec)
        lines.append(f"{prefix}{branch}{label}" + (f"  {params}" if params else ""))
        child_prefix = prefix + ("" if top else ("   " if last else "│  "))
        if spec.type == "strategy_selector":
            lines.extend(f"{child_prefix}│  {line}" for line in strategy_table_lines(doc, spec))
        if spec.type == "fsm":
            for state in spec.values["states"].values():
                if state.final:
                    lines.append(f"{child_prefix}│  state {state.name}: final {state.final}")
                    continue
                moves = "; ".join(
                    " ".join(
                        filter(
                            None,
                            [
                                f"on {t.on}" if t.on else "",
                                f"if {t.condition.describe()}" if t.condition else "",
                            ],
                        )
                    )
                    + f" -> {t.to}"
                    for t in state.transitions
                )
                lines.append(f"{child_prefix}│  state {state.name}: {moves}")
        for i, child in enumerate(spec.children):
            walk(child, child_prefix, i == len(spec.children) - 1, False)

    walk(doc.root, "", True, True)
    return "\n".join(lines) + "\n"


_SHAPES = {
    "sequence": "box",
    "selector": "octagon",
    "parallel": "parallelogram",
    "strategy_selector": "doubleoctagon",
    "monitor": "hexagon",
    "fsm": "component",
    "condition": "ellipse",
}


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def _dot_label(lines: list[str], width: int = 44) -> str:
    """Lines for a DOT label, each wrapped at word boundaries (never cut), escaped and left-aligned."""
    import textwrap

    out = []
    for line in lines:
        indent = len(line) - len(line.lstrip())
        out += textwrap.wrap(line, width, subsequent_indent=" " * (indent + 2), break_long_words=False,
                             break_on_hyphens=False) or [""]
    return "".join(_dot_escape(line) + "\\l" for line in out)


def _param_lines(spec: NodeSpec) -> list[str]:
    """One line per shown parameter (`key_params`), every condition of a monitor on its own line."""
    lines = []
    for key in ("abort_if", "succeed_if"):
        for condition in spec.values.get(key) or ():
            lines.append(f"{key}: {condition.describe()}")
    return lines + key_param_items(spec, conditions=False)


def render_dot(doc: TreeDoc) -> str:
    lines = [
        f'digraph "{_dot_escape(doc.name)}" {{',
        "  rankdir=TB;",
        '  node [fontname="Helvetica", fontsize=10];',
        '  edge [fontname="Helvetica", fontsize=9];',
    ]
    ids: dict[str, str] = {}
    for i, spec in enumerate(doc.root.walk()):
        ids[spec.path] = f"n{i}"
        text = [spec.name if spec.name == spec.type else f"{spec.name} [{spec.type}]"]
        text += _param_lines(spec)
        if spec.type == "strategy_selector":
            text += strategy_table_lines(doc, spec)
        label = _dot_label(text)
        shape = _SHAPES.get(spec.type, "box" if spec.children else "ellipse")
        style = ', style=filled, fillcolor="#e8f0ff"' if spec.skill is not None else ""
        lines.append(f'  n{i} [label="{label}", shape={shape}{style}];')
    for spec in doc.root.walk():
        for child in spec.children:
            edge_label = ""
            if spec.type == "strategy_selector":
                edge_label = f' [label="{_dot_escape(child.name)}"]'
            lines.append(f"  {ids[spec.path]} -> {ids[child.path]}{edge_label};")
        if spec.type == "fsm":
            states = spec.values["states"]
            for state in states.values():
                if state.final is not None:
                    ids[f"{spec.path}/{state.name}"] = node_id = f"{ids[spec.path]}_{state.name}"
                    lines.append(
                        f'  {node_id} [label="{state.name}\\n(final {state.final})", shape=doublecircle];'
                    )
            for state in states.values():
                for t in state.transitions:
                    src = f"{spec.path}/{state.name}"
                    dst = f"{spec.path}/{t.to}"
                    if src in ids and dst in ids:
                        words = [t.on or "", f"if {t.condition.describe()}" if t.condition else ""]
                        label = _dot_escape(" ".join(w for w in words if w))
                        lines.append(
                            f'  {ids[src]} -> {ids[dst]} [style=dashed, label="{label}", constraint=false];'
                        )
    lines.append("}")
    return "\n".join(lines) + "\n"
