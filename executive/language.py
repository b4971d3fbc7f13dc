"""The tree language: parsing YAML nodes into checked `NodeSpec`s.

A node is a one-key mapping `{TYPE: BODY}`. TYPE is a built-in node type (`executive.node_types`)
or the name of a registered skill (`skills.base.register_skill`). BODY is a mapping of the type's
fields; a few types accept a shorthand (a list of children for composites, a number for `wait`,
a file for `include`). Every node may carry `name:`; names are unique among siblings and make the node's path
(`sequence/strategy_selector/slice/approach`) used by the trace, `show` and the test harness.

Parsing never raises on bad input: problems are collected with their file:line:col and a hint.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from executive.conditions import Condition, parse_condition
from executive.decision import feature_reads, parse_decision, rankings
from executive.errors import Location, Problems, did_you_mean
from executive.node_types import NODE_TYPES, NodeType
from executive.parameters import INVALID as _INVALID
from executive.parameters import Collected, Owner, ParamParser
from executive.parameters import owner as owner_of
from executive.parameters import show as _show
from executive.source import SourceList, SourceMap, location_of, report_unknown_keys
from skills.base import Skill, registered_skills
from skills.params import Param

__all__ = [
    "NODE_TYPES",
    "NodeSpec",
    "NodeType",
    "StateSpec",
    "Transition",
    "TreeParser",
]


_NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$"
_NAME = re.compile(_NAME_PATTERN)
_NAME_FIELD = ("name",)
"""The field every node type has besides its declared ones."""
_USES_BODY_LOCATION = frozenset(("include", "use", "fsm", "parallel", "monitor"))
"""The built-in types whose parse asks for the body's location besides reporting a field's problem."""


@dataclass
class Transition:
    """One FSM transition: taken when `on` (success/failure of the state's node) and/or `condition` hold."""

    to: str
    on: str | None
    condition: Condition | None
    loc: Location


@dataclass
class StateSpec:
    name: str
    loc: Location
    node: NodeSpec | None = None
    transitions: list[Transition] = field(default_factory=list)
    final: str | None = None
    """"success" or "failure" for a final state."""


@dataclass
class NodeSpec:
    """A checked node: its type, unique name among siblings, location, field values and children."""

    type: str
    name: str
    loc: Location
    values: dict[str, Any] = field(default_factory=dict)
    children: list[NodeSpec] = field(default_factory=list)
    skill: type[Skill] | None = None
    path: str = ""
    writes: list[str] = field(default_factory=list)
    reads: list[tuple[str, Location]] = field(default_factory=list)
    explicit_name: bool = False
    number_reads: list[tuple[str, Location, Any]] = field(default_factory=list)
    """Keys among `reads` that must hold numbers (with the parameter whose bounds they keep)."""
    checked_reads: list[tuple[str, Location, Any]] = field(default_factory=list)
    """Keys among `reads` whose value a parameter's `check` constrains."""
    record_fields: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """The declared first-level fields of the mappings written to keys in `writes` (`Skill.record_fields`)."""
    param_locs: dict[str, Location] = field(default_factory=dict)
    """Where each skill parameter given in the YAML is (for `Skill.check` after parsing)."""
    valid: bool = True
    """False for a node with problems (already reported): kept, with what could be parsed, so the
    checks of the whole tree still run in the same pass; such a tree is never built."""
    unparsed_texts: frozenset[str] = frozenset()
    """Of a node that could not be parsed at all: every text in its YAML (a key it may write)."""

    def walk(self):
        """This node and every node below it, parents before their children, in order."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))


IncludeResolver = Callable[[str, Location, str], "NodeSpec | None"]
UseResolver = Callable[[dict, Location, str], "NodeSpec | None"]
"""(the `use` node's fields, their location, its explicit name or '') -> the instance's root node."""


_STATEFUL = ("{c} holds only after several checks (it keeps state, e.g. a dwell time), but {what} needs "
             "it to hold at its first check after (re)starting, so it could never hold")
_CHECKED_ONCE = {"guard": "if", "condition": "check"}
"""The node types whose condition is checked once after each start, and its field."""
_STATEFUL_HINT = "check it in a monitor's abort_if / succeed_if or an FSM state's `if:` transition"


class TreeParser:
    """Parses node YAML into NodeSpecs, collecting problems. `include` is delegated to `resolve_include`."""

    def __init__(
        self,
        problems: Problems,
        resolve_include: IncludeResolver | None = None,
        stored_models: Callable[[], list[str]] | None = None,
        resolve_use: UseResolver | None = None,
    ) -> None:
        self.problems = problems
        self.resolve_include = resolve_include
        self.resolve_use = resolve_use
        self.params = ParamParser(problems, stored_models, self._structure)
        """Parses every declared field (built-in, skill, condition) against its `Param`."""
        self.skills = registered_skills()
        self.depth = 0
        """How deep the node being parsed is (`MAX_DEPTH`)."""
        self._names: set[str] = set()
        """Node names already found to be words (`_name`): names recur across a tree."""

    # -- nodes -------------------------------------------------------------------------------------------
    MAX_DEPTH = 100
    """Deeper trees are rejected (and would exhaust Python's recursion limit when ticked)."""

    def child(self, data: Any, loc: Location, default_name: str | None = None) -> NodeSpec:
        """A node; one that could not be parsed at all (reported) becomes an invalid placeholder."""
        node = self.node(data, loc, default_name)
        if node is None:
            node = NodeSpec("invalid", default_name or "invalid", location_of(data, loc), valid=False,
                            unparsed_texts=frozenset(_texts(data)))
        return node

    def node(self, data: Any, loc: Location, default_name: str | None = None) -> NodeSpec | None:
        """The node (`valid` False when it had problems), or None if it could not be parsed at all."""
        if self.depth >= self.MAX_DEPTH:
            self.problems.add(
                location_of(data, loc),
                f"tree nested deeper than {self.MAX_DEPTH} levels",
                "flatten it or split it into included subtrees",
            )
            return None
        self.depth += 1
        try:
            return self._node(data, loc, default_name)
        finally:
            self.depth -= 1

    def _node(self, data: Any, loc: Location, default_name: str | None = None) -> NodeSpec | None:
        if isinstance(data, SourceMap) and len(data) == 1:  # as written in a file: located within
            ((type_name, body),) = data.items()
            type_loc = data.where_key(type_name)
            # None: the body is a mapping or list located itself, its location made where it is used
            body_loc = None if _located_itself(body) else data.where(type_name)
        else:
            loc = location_of(data, loc)
            if isinstance(data, str) and (data in NODE_TYPES or data in self.skills):
                data = {data: None}  # a bare type name, e.g. `- succeed`
            if not isinstance(data, dict) or len(data) != 1:
                keys = list(data) if isinstance(data, dict) else None
                hint = (
                    "a node is a one-key mapping {TYPE: {fields}}; this one has keys "
                    + ", ".join(map(str, keys))
                    if keys
                    else "write e.g. `sequence: {children: [...]}` or `approach: {to: target.cut_point}`"
                )
                self.problems.add(loc, f"expected a node (one-key mapping TYPE: BODY), got {_show(data)}",
                                  hint)
                return None
            ((type_name, body),) = data.items()
            type_loc = body_loc = loc
        node_type = NODE_TYPES.get(type_name)
        if node_type is not None:
            return self._builtin(node_type, body, type_loc, body_loc, default_name)
        skill = self.skills.get(type_name)
        if skill is not None:
            return self._skill(skill, body, type_loc, body_loc, default_name)
        self.problems.add(
            type_loc,
            f"unknown node type '{type_name}'",
            did_you_mean(type_name, [*NODE_TYPES, *self.skills], listed_by="hybridtree nodes"),
        )
        return None

    def _body_mapping(self, node_type: NodeType, body: Any, body_loc: Location | None) -> dict | None:
        if body is None:
            return SourceMap()
        if isinstance(body, dict):
            if "check" not in body and node_type.name == "condition":
                return {"check": body}  # `condition: {exists: target}`
            if node_type.shorthand == "child" and len(body) == 1:
                (key,) = body
                if key in NODE_TYPES or key in self.skills:
                    return {"child": body}  # `inverter: {fake_cut: {...}}`
            return body
        if node_type.shorthand is not None:
            return {node_type.shorthand: body}
        self.problems.add(
            location_of(body, body_loc),
            f"'{node_type.name}' needs a mapping of fields, got {_show(body)}",
            "fields: " + ", ".join(f.name for f in node_type.fields)
            if node_type.fields
            else f"write `{node_type.name}: {{}}`",
        )
        return None

    def _name(self, body: dict, loc: Location | None, default: str) -> str:
        """The node's name (`loc`: where the body is, None: the body's own location)."""
        name = body.get("name", default)
        if name.__class__ is str and name in self._names:
            return name
        if not isinstance(name, str) or not _NAME.match(name):
            self.problems.add(
                _where(body, "name", body.loc if loc is None else loc),
                f"node name must be a word (letters, digits, _ - .), got {_show(name)}",
                "e.g. name: approach_board",
            )
            return default
        if name.__class__ is str:
            self._names.add(name)
        return name

    def _builtin(
        self,
        node_type: NodeType,
        body: Any,
        type_loc: Location,
        body_loc: Location | None,
        default_name: str | None,
    ) -> NodeSpec | None:
        """A built-in node; `body_loc` None: the body is located itself (`_located_itself`)."""
        fields = self._body_mapping(node_type, body, body_loc)
        if fields is None:
            return None
        if not fields:
            body_loc = type_loc
        elif fields is not body or body_loc is not None:
            body_loc = location_of(fields, location_of(body, body_loc))
        # else None: the body's own location, made where it is used (`ParamParser.fields`)
        type_name = node_type.name
        spec = NodeSpec(type_name, self._name(fields, body_loc, default_name or type_name), type_loc)
        spec.explicit_name = "name" in fields
        if body_loc is None and type_name in _USES_BODY_LOCATION:
            body_loc = fields.loc
        if type_name == "include":
            return self._include(fields, spec, body_loc)
        if type_name == "use":
            return self._use(fields, spec, body_loc)
        values = self.params.fields(owner_of("node", type_name), node_type.fields, fields, body_loc,
                                    type_loc, spec, extra=_NAME_FIELD)
        ok = values is not None
        if ok:
            spec.values = values  # made for this node alone
        if type_name == "fsm" and not self._initial_state_check(fields, body_loc):
            ok = False
        if not ok:
            spec.valid = False
            return spec
        return self._finish_builtin(spec, body_loc)

    def _structure(self, owner: Owner, f: Param, value: Any, where: Location, spec: Collected) -> Any:
        """The tree language's structures (child nodes, decision, strategies, states); INVALID on problems."""
        kind = f.type
        if kind == "node":
            child = self.child(value, where)
            spec.children.append(child)
            return child
        if kind == "nodes":
            if not isinstance(value, list):
                self.problems.add(
                    where,
                    f"'{f.name}' must be a list of nodes, got {_show(value)}",
                    "start each child with `- `",
                )
                return _INVALID
            if not value:
                self.problems.add(where, f"'{owner.name}' has no children", "add at least one child node")
                return _INVALID
            located = hasattr(value, "where")
            children = [  # a mapping from a file is located itself: its place in the list is not asked for
                self.child(item, value.where(i) if located and not _located_itself(item) else where)
                for i, item in enumerate(value)
            ]
            spec.children.extend(children)
            return children
        if kind == "decision":
            decision = parse_decision(value, where, self.problems)
            return _INVALID if decision is None else decision
        if kind == "strategies":
            return self._strategies(value, where, spec)
        return self._states(value, where, spec)

    # -- built-in specifics ------------------------------------------------------------------------------
    def _finish_builtin(self, spec: NodeSpec, loc: Location) -> NodeSpec | None:
        v = spec.values
        node_type = spec.type
        if node_type == "parallel":
            if v["policy"] == "selected":
                if not v["selected"]:
                    self.problems.add(loc, "parallel policy 'selected' needs `selected: [child names]`")
                    return _invalid(spec)
            elif v["selected"]:
                self.problems.add(
                    loc, "`selected` is only used with policy: selected", "remove it or set policy"
                )
                return _invalid(spec)
            if v["synchronise"] and v["policy"] == "one":
                self.problems.add(loc, "synchronise only applies to the policies all and selected")
                return _invalid(spec)
        elif node_type == "monitor" and not v["abort_if"] and not v["succeed_if"]:
            self.problems.add(
                loc,
                "monitor has neither abort_if nor succeed_if conditions",
                "add e.g. abort_if: [{force_above: 60}]",
            )
            return _invalid(spec)
        elif node_type == "set":
            spec.writes.append(v["key"])
        elif node_type == "strategy_selector":
            decision_strategy_check(spec, self.problems)
        once = _CHECKED_ONCE.get(node_type)  # checked once after each start (guard, condition leaf)
        if once is not None:
            condition = v.get(once)
            if condition is not None and condition.keeps_state:
                message = _STATEFUL.format(what=f"a {node_type}", c=condition.describe())
                self.problems.add(condition.loc, message, _STATEFUL_HINT)
                return _invalid(spec)
        if len(spec.children) > 1:
            self._unique_child_names(spec)
        if node_type == "parallel" and v["policy"] == "selected":
            names = {c.name for c in spec.children}
            for name in v["selected"]:
                if name not in names:
                    self.problems.add(
                        loc,
                        f"parallel selects '{name}', which is not one of its children",
                        did_you_mean(name, names),
                    )
        return spec

    def _unique_child_names(self, spec: NodeSpec) -> None:
        """Default names get _2, _3 suffixes; two explicit equal names among siblings are a problem."""
        seen: dict[str, NodeSpec] = {}
        for child in spec.children:
            if child.name in seen:
                if child.explicit_name:
                    self.problems.add(
                        child.loc,
                        f"duplicate node name '{child.name}' among the children of "
                        f"'{spec.name}' (first at line {seen[child.name].loc.line})",
                        "give each sibling a distinct `name:`",
                    )
                    continue
                n = 2
                while f"{child.name}_{n}" in seen:
                    n += 1
                child.name = f"{child.name}_{n}"
            seen[child.name] = child

    def _include(self, fields: dict, spec: NodeSpec, loc: Location) -> NodeSpec | None:
        known = report_unknown_keys(fields, ("file", "name"), loc, self.problems, context=" for 'include'")
        file = fields.get("file")
        if not isinstance(file, str) or not file:
            self.problems.add(
                loc, f"include needs a file name, got {_show(file)}", "write `include: other.yaml`"
            )
            return None
        if self.resolve_include is None or not known:
            return None
        included = self.resolve_include(
            file, _where(fields, "file", loc), spec.name if "name" in fields else ""
        )
        return included

    def _use(self, fields: dict, spec: NodeSpec, loc: Location) -> NodeSpec | None:
        """`use: {tree: NAME, args: {...}}`: an instance of a subtree defined in this file."""
        known = report_unknown_keys(fields, ("tree", "args", "name"), loc, self.problems,
                                    context=" for 'use'")
        tree = fields.get("tree")
        if not isinstance(tree, str) or not tree:
            self.problems.add(_where(fields, "tree", loc), f"use needs a subtree name, got {_show(tree)}",
                              "write `use: {tree: NAME, args: {...}}` with NAME under `subtrees:`")
            return None
        if self.resolve_use is None or not known:
            return None
        return self.resolve_use(fields, spec.loc, spec.name if "name" in fields else "")

    def _strategies(self, value: Any, where: Location, spec: NodeSpec) -> Any:
        if not isinstance(value, dict) or not value:
            self.problems.add(
                where,
                f"strategies must map strategy names to subtrees, got {_show(value)}",
                "e.g. strategies: {fast: {sequence: [...]}, careful: {...}}",
            )
            return _INVALID
        names = []
        for name, sub in value.items():
            sub_loc = value.where(name) if isinstance(value, SourceMap) else where
            if not isinstance(name, str) or not _NAME.match(name):
                self.problems.add(sub_loc, f"strategy name must be a word, got {_show(name)}")
                continue
            child = self.child(sub, sub_loc, default_name=name)
            child.name = name  # the strategy's subtree is addressed by the strategy name
            spec.children.append(child)
            names.append(name)
        return names if len(names) == len(value) else _INVALID

    def _states(self, value: Any, where: Location, spec: NodeSpec) -> Any:
        """The FSM's states; every problem of every state and transition is reported in one pass."""
        if not isinstance(value, dict) or not value:
            self.problems.add(
                where,
                f"states must map state names to states, got {_show(value)}",
                "e.g. states: {reach: {do: {approach: {...}}, transitions: [{on: success, to: done}]}}",
            )
            return _INVALID
        states: dict[str, StateSpec] = {}
        ok = True
        for name, body in value.items():
            loc = value.where(name) if isinstance(value, SourceMap) else where
            states[str(name)], state_ok = self._state(str(name), body, loc, spec)
            ok = ok and state_ok
        for state in states.values():
            for transition in state.transitions:
                if transition.to not in states:
                    self.problems.add(
                        transition.loc,
                        f"transition to unknown state '{transition.to}'",
                        did_you_mean(transition.to, states),
                    )
                    ok = False
        return states if ok else _INVALID

    def _initial_state_check(self, fields: dict, loc: Location) -> bool:
        """The FSM's `initial` names one of its states (checked even when a state is invalid)."""
        initial, states = fields.get("initial"), fields.get("states")
        if not isinstance(initial, str) or not isinstance(states, dict) or initial in map(str, states):
            return True
        self.problems.add(
            _where(fields, "initial", loc),
            f"initial state '{initial}' is not defined",
            did_you_mean(initial, map(str, states)),
        )
        return False

    def _state(self, name: str, body: Any, loc: Location, spec: NodeSpec) -> tuple[StateSpec, bool]:
        """A state and whether it is valid; an invalid one keeps its valid transitions (to check them)."""
        state = StateSpec(name, loc)
        ok = True
        if not _NAME.match(name):
            self.problems.add(loc, f"state name must be a word, got {_show(name)}")
            ok = False
        if not isinstance(body, dict):
            self.problems.add(
                loc,
                f"state '{name}' must be a mapping with `do` and `transitions`, or "
                f"`final: success|failure`, got {_show(body)}",
            )
            return state, False
        allowed = ("do", "transitions", "final")
        if not report_unknown_keys(body, allowed, loc, self.problems, context=f" in state '{name}'"):
            ok = False
        if "final" in body:
            if body["final"] not in ("success", "failure"):
                self.problems.add(
                    _where(body, "final", loc),
                    f"final must be success or failure, got {_show(body['final'])}",
                )
                ok = False
            if "do" in body or "transitions" in body:
                self.problems.add(
                    loc,
                    f"final state '{name}' cannot have `do` or `transitions`",
                    "a final state ends the FSM",
                )
                ok = False
            state.final = body["final"]
            return state, ok
        if "do" not in body:
            self.problems.add(
                loc,
                f"state '{name}' has no `do` node",
                "add `do: {SKILL: {params}}` or make it `final: success`",
            )
            ok = False
        else:
            state.node = self.child(body["do"], _where(body, "do", loc), default_name=name)
            spec.children.append(state.node)
        transitions = body.get("transitions", [])
        if not isinstance(transitions, list) or not transitions:
            self.problems.add(
                _where(body, "transitions", loc),
                f"state '{name}' needs a list of transitions",
                "e.g. transitions: [{on: success, to: next_state}]",
            )
            return state, False
        for i, item in enumerate(transitions):
            transition, transition_ok = self._transition(
                item, transitions.where(i) if hasattr(transitions, "where") else loc
            )
            ok = ok and transition_ok
            if transition is None:
                continue
            state.transitions.append(transition)
            if transition.condition is not None:
                spec.reads.extend(transition.condition.reads())
                spec.number_reads.extend(transition.condition.number_reads())
                spec.checked_reads.extend(transition.condition.checked_reads())
        return state, ok

    def _transition(self, item: Any, loc: Location) -> tuple[Transition | None, bool]:
        """A transition (None without a state name in `to`) and whether it is valid."""
        if not isinstance(item, dict) or "to" not in item:
            self.problems.add(
                loc,
                f"a transition is a mapping with `to` and `on` and/or `if`, got {_show(item)}",
                "e.g. {on: success, to: grate} or {if: {force_above: 30}, to: retreat}",
            )
            return None, False
        ok = report_unknown_keys(item, ("to", "on", "if"), loc, self.problems, context=" in a transition")
        on = item.get("on")
        if on is not None and on not in ("success", "failure"):
            self.problems.add(
                _where(item, "on", loc),
                f"`on` must be success or failure, got {_show(on)}",
                "use `if:` for conditions",
            )
            ok = False
        if on is None and "if" not in item:
            self.problems.add(loc, "a transition needs `on: success|failure` and/or `if: CONDITION`")
            ok = False
        condition = (
            parse_condition(item["if"], _where(item, "if", loc), self.problems, self.params)
            if "if" in item else None
        )
        if "if" in item and condition is None:
            ok = False
        elif condition is not None and on is not None and condition.keeps_state:
            self.problems.add(_where(item, "if", loc),
                              _STATEFUL.format(what="an `on:` + `if:` transition", c=condition.describe()),
                              _STATEFUL_HINT + " (drop `on:` to check it every tick of the state)")
            ok = False
        if not isinstance(item["to"], str):
            self.problems.add(_where(item, "to", loc), f"`to` must name a state, got {_show(item['to'])}")
            return None, False
        return Transition(item["to"], on, condition, _where(item, "to", loc)), ok

    # -- skills ------------------------------------------------------------------------------------------
    def _skill(
        self, skill: type[Skill], body: Any, type_loc: Location, body_loc: Location | None,
        default_name: str | None
    ) -> NodeSpec | None:
        """A skill leaf; `body_loc` None: the body is located itself (`_located_itself`)."""
        if body is None:
            body = SourceMap()
        if not isinstance(body, dict):
            self.problems.add(
                location_of(body, body_loc),
                f"skill '{skill.name}' needs a mapping of parameters, got {_show(body)}",
                "parameters: " + ", ".join(p.name for p in skill.params)
                if skill.params
                else f"write `{skill.name}: {{}}`",
            )
            return None
        body_loc = location_of(body, body_loc)
        spec = NodeSpec(
            skill.name, self._name(body, body_loc, default_name or skill.name), type_loc, skill=skill
        )
        spec.explicit_name = "name" in body
        values = self.params.fields(owner_of("skill", skill.name), skill.params, body, body_loc, type_loc,
                                    spec, extra=("name",))
        names = {p.name for p in skill.params}
        spec.param_locs = {name: _where(body, name, body_loc) for name in body if name in names}
        spec.values.update(values or {})
        ok = values is not None
        for name in skill.writes:
            value = spec.values.get(name)
            if isinstance(value, str) and value not in spec.writes:
                spec.writes.append(value)
            if isinstance(value, str) and name in skill.record_fields:
                spec.record_fields[value] = tuple(skill.record_fields[name])
        spec.valid = ok
        return spec


def _invalid(spec: NodeSpec) -> NodeSpec:
    spec.valid = False
    return spec


def _texts(value: Any):
    """Every text (key or value) in a YAML structure."""
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from _texts(key)
            yield from _texts(item)
    elif isinstance(value, list):
        for item in value:
            yield from _texts(item)


def _located_itself(value: Any) -> bool:
    """A mapping or list with its own location (`location_of` gives it whatever the default)."""
    return (value.__class__ is SourceMap or value.__class__ is SourceList) and hasattr(value, "_loc")


def _where(mapping: Any, key: str, default: Location) -> Location:
    return mapping.where(key) if isinstance(mapping, SourceMap) and key in mapping else default


def _where_key(mapping: Any, key: str, default: Location) -> Location:
    return mapping.where_key(key) if isinstance(mapping, SourceMap) else default


def decision_strategy_check(spec: NodeSpec, problems: Problems) -> None:
    """Every strategy a decision names must be defined under `strategies`."""
    defined = set(spec.values["strategies"])
    for ranking in rankings(spec.values["decide"]):
        for name, loc in zip(
            ranking.strategies, ranking.name_locs or [ranking.loc] * len(ranking.strategies), strict=False
        ):
            if name not in defined:
                problems.add(
                    loc,
                    f"decision names strategy '{name}', which is not defined under strategies",
                    did_you_mean(name, defined),
                )
    spec.reads.extend(feature_reads(spec.values["decide"]))
