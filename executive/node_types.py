"""The catalogue of built-in node types: name, category, what each does and its declared fields.

Declared once, as `skills.params.Param`s like skill and condition parameters, and used by the parser
(`executive.parameters`, `executive.language`), the README reference table and `hybridtree nodes`.
"""

from __future__ import annotations

from dataclasses import dataclass

from skills.params import REQUIRED, Param


@dataclass(frozen=True)
class NodeType:
    """A built-in node type: its name, category, what it does and its fields."""

    name: str
    category: str
    doc: str
    fields: tuple[Param, ...] = ()
    shorthand: str | None = None
    """Field that a non-mapping body fills (e.g. `sequence: [a, b]` fills `children`)."""


_CHILDREN = Param("children", "nodes", doc="child nodes, ticked in order")
_CHILD = Param("child", "node", doc="the decorated child node")
_MEMORY = Param(
    "memory",
    "bool",
    True,
    "true: resume at the running child; false: reactive, re-check earlier children every tick",
)

NODE_TYPES: dict[str, NodeType] = {
    t.name: t
    for t in (
        NodeType(
            "sequence",
            "composite",
            "Ticks children in order; SUCCESS when all succeed, FAILURE as soon as "
            "one fails, RUNNING while one runs.",
            (_CHILDREN, _MEMORY),
            "children",
        ),
        NodeType(
            "selector",
            "composite",
            "Fallback: ticks children in order; SUCCESS as soon as one succeeds, FAILURE when all fail.",
            (_CHILDREN, _MEMORY),
            "children",
        ),
        NodeType(
            "parallel",
            "composite",
            "Ticks every child every tick; FAILURE if any fails, SUCCESS by policy.",
            (
                _CHILDREN,
                Param(
                    "policy",
                    "str",
                    "all",
                    "success policy: all children, one child, or the selected ones",
                    choices=("all", "one", "selected"),
                ),
                Param("selected", "strs", None, "names of the children that must succeed (policy: selected)"),
                Param(
                    "synchronise",
                    "bool",
                    False,
                    "all/selected: do not re-tick children that already succeeded",
                ),
            ),
            "children",
        ),
        NodeType(
            "retry",
            "decorator",
            "Restarts the child after FAILURE, up to `attempts` attempts in total; "
            "FAILURE after the last failed attempt.",
            (_CHILD, Param("attempts", "int", REQUIRED, "total attempts (>= 1)", min=1)),
        ),
        NodeType(
            "repeat",
            "decorator",
            "Restarts the child after SUCCESS until it succeeded `times` times "
            "(-1: forever; 0: SUCCESS at once, the child never runs); FAILURE as soon as it fails.",
            (_CHILD, Param("times", "int", REQUIRED, "successes needed (-1 = repeat forever)", min=-1)),
        ),
        NodeType("inverter", "decorator", "Swaps SUCCESS and FAILURE of the child.", (_CHILD,), "child"),
        NodeType(
            "timeout",
            "decorator",
            "FAILURE (halting the child) if the child still runs after `seconds` "
            "of run-clock (simulated) time.",
            (_CHILD, Param("seconds", "float", REQUIRED, "limit in s of run time", min=0.0)),
        ),
        NodeType(
            "guard",
            "decorator",
            "Ticks the child only while the condition holds; halts it and returns "
            "FAILURE when the condition is false at the start of a tick.",
            (Param("if", "condition", REQUIRED, "condition checked every tick before the child"), _CHILD),
        ),
        NodeType(
            "monitor",
            "decorator",
            "Condition monitor around a subtree: before every tick of the child, "
            "`abort_if` conditions (any holds -> halt child, FAILURE with the condition as reason) and "
            "`succeed_if` conditions (any holds -> halt child, SUCCESS) are checked.",
            (
                _CHILD,
                Param("abort_if", "conditions", (), "conditions that abort the child (FAILURE)"),
                Param("succeed_if", "conditions", (), "conditions that end the child successfully"),
            ),
        ),
        NodeType(
            "wait",
            "leaf",
            "RUNNING until `seconds` of run time have passed since it started, then SUCCESS.",
            (Param("seconds", "float", REQUIRED, "duration in s of run time", min=0.0),),
            "seconds",
        ),
        NodeType(
            "condition",
            "leaf",
            "SUCCESS if the condition holds, FAILURE otherwise (one tick).",
            (Param("check", "condition", REQUIRED, "the condition"),),
            "check",
        ),
        NodeType(
            "set",
            "leaf",
            "Writes a value to a blackboard key; SUCCESS.",
            (
                Param("key", "key", REQUIRED, "blackboard key written"),
                Param("value", "any", REQUIRED, "value stored (any YAML value)"),
            ),
        ),
        NodeType("succeed", "leaf", "Always SUCCESS.", ()),
        NodeType("fail", "leaf", "Always FAILURE.", ()),
        NodeType("running", "leaf", "Always RUNNING.", ()),
        NodeType(
            "include",
            "special",
            "Inserts the root node of another tree file (path relative to this file).",
            (Param("file", "str", REQUIRED, "tree file to include"),),
            "file",
        ),
        NodeType(
            "use",
            "special",
            "Inserts an instance of a subtree defined under `subtrees:` in this file, with its "
            "arguments put in (see Subtrees).",
            (
                Param("tree", "str", REQUIRED, "name of the subtree"),
                Param("args", "mapping", None, "argument values by name"),
            ),
            "tree",
        ),
        NodeType(
            "strategy_selector",
            "special",
            "Task-oriented decision tree -> ranked strategies; runs the "
            "best one, and after a FAILURE the next ranked one; FAILURE only when all ranked strategies "
            "failed. Decisions, reasons and attempts go to the trace and report.",
            (
                Param("decide", "decision", REQUIRED, "decision tree over blackboard features (see below)"),
                Param("strategies", "strategies", REQUIRED, "named strategy subtrees"),
            ),
        ),
        NodeType(
            "fsm",
            "special",
            "Finite-state machine: each state runs a node (usually one skill leaf); "
            "transitions fire on conditions or on the state's node result; a final state ends the FSM.",
            (
                Param("initial", "str", REQUIRED, "name of the first state"),
                Param("states", "states", REQUIRED, "named states (see below)"),
            ),
        ),
    )
}

CHILD_FIELDS = {"child", "children"}
