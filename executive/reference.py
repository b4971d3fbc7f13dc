"""The language reference generated from the declarations themselves (node types, conditions, skills),
so the README table, `hybridtree nodes` and validation can never disagree."""

from __future__ import annotations

from executive.conditions import condition_types
from executive.language import NODE_TYPES
from skills.base import registered_skills
from skills.params import PARAM_TYPES, REQUIRED, Param


def _default(value) -> str:
    if value is REQUIRED:
        return "required"
    if value is None or value == ():
        return "-"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str) and not value:
        return '""'
    return str(value)


def node_table_markdown() -> str:
    rows = ["| node type | kind | what it does | fields (type, default) |", "|---|---|---|---|"]
    for node_type in NODE_TYPES.values():
        fields = "<br>".join(
            f"`{f.name}` ({PARAM_TYPES[f.type]}, {_default(f.default)})"
            + (f": one of {', '.join(map(str, f.choices))}" if f.choices else "")
            + (f": {f.doc}" if f.doc and not f.choices else "")
            for f in node_type.fields
        )
        shorthand = (
            f"<br>shorthand: `{node_type.name}: VALUE` sets `{node_type.shorthand}`"
            if node_type.shorthand
            else ""
        )
        rows.append(
            f"| `{node_type.name}` | {node_type.category} | {node_type.doc} | {fields or '-'}{shorthand} |"
        )
    return "\n".join(rows)


def condition_table_markdown() -> str:
    rows = ["| condition | meaning | syntax |", "|---|---|---|"]
    for cls in condition_types().values():
        rows.append(f"| `{cls.kind}` | {cls.doc} | `{cls.syntax}` |")
    return "\n".join(rows)


def skill_table_markdown() -> str:
    """Every registered skill with its parameters (type [unit], default, range or choices, doc)."""
    rows = ["| skill | what it does | parameters (type [unit], default) |", "|---|---|---|"]
    for name, skill in sorted(registered_skills().items()):
        params = "<br>".join(f"`{p.name}` {_param_cell(p)}" for p in skill.params)
        rows.append(f"| `{name}` | {_cell(skill.doc)} | {params or '-'} |")
    return "\n".join(rows)


def _param_cell(p: Param) -> str:
    return _cell(f"({_param_summary(p)})" + (f": {p.doc}" if p.doc else ""))


def _cell(text: str) -> str:
    """Text for one Markdown table cell (no `|`, no line breaks)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _param_line(p: Param) -> str:
    return f"    {p.name}: {_param_summary(p)}  {p.doc}"


def _param_summary(p: Param) -> str:
    """`vec3 [m], required (or a blackboard key)`: type, unit, default, bounds, choices."""
    unit = f" [{p.unit}]" if p.unit else ""
    bounds = ""
    if p.min is not None or p.max is not None:
        bounds = f" range [{'' if p.min is None else p.min}, {'' if p.max is None else p.max}]"
    words = ", ".join(map(str, p.choices or ()))
    choices = f" one of {words}" if p.choices and p.type != "model" else ""
    kind = f"{p.type} or {words}" if p.choices and p.type == "model" else p.type
    ref = " (or a blackboard key)" if p.ref else ""
    return f"{kind}{unit}, {_default(p.default)}{bounds}{choices}{ref}"


def skills_text() -> str:
    lines = []
    for name, skill in sorted(registered_skills().items()):
        lines.append(f"{name}: {skill.doc}")
        lines += [_param_line(p) for p in skill.params]
    return "\n".join(lines) if lines else "(no skills registered)"


def reference_text() -> str:
    lines = ["NODE TYPES"]
    for node_type in NODE_TYPES.values():
        lines.append(f"{node_type.name} ({node_type.category}): {node_type.doc}")
        for f in node_type.fields:
            lines.append(f"    {f.name}: {PARAM_TYPES[f.type]}, {_default(f.default)}  {f.doc}")
    lines += ["", "CONDITIONS"]
    for cls in condition_types().values():
        lines += [f"{cls.kind}: {cls.doc}", f"    syntax: {cls.syntax}"]
        lines += [_param_line(p) for p in cls.params]
    lines += ["", "SKILLS", skills_text()]
    return "\n".join(lines) + "\n"
