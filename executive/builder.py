"""Compiling a validated `TreeDoc` into a py_trees tree bound to a run's context.

The result, `BuiltTree`, holds the root behaviour, every behaviour by path, the blackboard, the event
buffer and the SkillContext. `replace` lets the test harness swap leaves for scripted stand-ins.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import ParallelPolicy

from executive.blackboard import Blackboard
from executive.events import Events
from executive.language import NodeSpec
from executive.loader import TreeDoc
from executive.nodes.decorators import Guard, Monitor, RunClockTimeout
from executive.nodes.fsm import FiniteStateMachine
from executive.nodes.leaves import ConditionLeaf, SetValue, SkillLeaf, Wait
from executive.nodes.strategy import StrategySelector
from skills.base import SkillContext

Replacement = Callable[[NodeSpec, "BuiltTree"], Behaviour | None]


@dataclass
class BuiltTree:
    doc: TreeDoc
    root: Behaviour
    ctx: SkillContext
    events: Events
    nodes: dict[str, Behaviour]
    specs: dict[str, NodeSpec]

    @property
    def blackboard(self) -> Blackboard:
        return self.ctx.blackboard

    def selectors(self) -> list[StrategySelector]:
        return [n for n in self.nodes.values() if isinstance(n, StrategySelector)]

    def active_strategy(self) -> str | None:
        """The strategy of the innermost running selector (else of the last one that ran), or None."""
        selectors = self.selectors()
        running = [s for s in selectors if s.status == py_trees.common.Status.RUNNING]
        if running:
            return running[-1].active
        ran = [s for s in selectors if s.attempts or s.active]
        return ran[-1].active if ran else None

    def attempts(self) -> list[dict[str, Any]]:
        """Every strategy attempt of every selector, in the order they started."""
        return sorted((a for s in self.selectors() for a in s.attempts), key=lambda a: a["t"])


def build_tree(
    doc: TreeDoc,
    *,
    clock: Any,
    robot: Any = None,
    camera: Any = None,
    models: Callable[[str], Any] | None = None,
    replace: Replacement | None = None,
) -> BuiltTree:
    """Build the py_trees tree for `doc` with a fresh blackboard seeded from the tree/object files."""
    blackboard = Blackboard({**doc.blackboard, "params": dict(doc.params)})
    blackboard.take_changes()
    ctx = SkillContext(
        clock=clock, blackboard=blackboard, robot=robot, camera=camera, models=models,
        params=dict(doc.params), scene=doc.scene,
    )
    built = BuiltTree(doc, None, ctx, Events(), {}, {})  # type: ignore[arg-type]
    built.root = _build(doc.root, built, replace)
    order = [spec.path for spec in doc.root.walk() if spec.path in built.nodes]
    built.nodes = {path: built.nodes[path] for path in order}  # pre-order: parents before children
    return built


def _build(spec: NodeSpec, built: BuiltTree, replace: Replacement | None) -> Behaviour:
    node = replace(spec, built) if replace is not None else None
    if node is None:
        node = _make(spec, built, replace)
    node.path = spec.path
    built.nodes[spec.path] = node
    built.specs[spec.path] = spec
    return node


def _make(spec: NodeSpec, built: BuiltTree, replace: Replacement | None) -> Behaviour:
    ctx, events, v, name, path = built.ctx, built.events, spec.values, spec.name, spec.path
    children = [_build(child, built, replace) for child in spec.children]
    kind = spec.type
    if spec.skill is not None:
        return SkillLeaf(name, spec.skill, v, ctx, events, path)
    if kind == "sequence":
        return py_trees.composites.Sequence(name, memory=v["memory"], children=children)
    if kind == "selector":
        return py_trees.composites.Selector(name, memory=v["memory"], children=children)
    if kind == "parallel":
        if v["policy"] == "all":
            policy = ParallelPolicy.SuccessOnAll(synchronise=v["synchronise"])
        elif v["policy"] == "one":
            policy = ParallelPolicy.SuccessOnOne()
        else:
            chosen = [c for c in children if c.name in v["selected"]]
            policy = ParallelPolicy.SuccessOnSelected(chosen, synchronise=v["synchronise"])
        return py_trees.composites.Parallel(name, policy=policy, children=children)
    if kind == "retry":
        return py_trees.decorators.Retry(name, children[0], num_failures=v["attempts"])
    if kind == "repeat":
        if v["times"] == 0:  # succeeding zero times is done before it starts
            return py_trees.behaviours.Success(name)
        return py_trees.decorators.Repeat(name, children[0], num_success=v["times"])
    if kind == "inverter":
        return py_trees.decorators.Inverter(name, children[0])
    if kind == "timeout":
        return RunClockTimeout(name, children[0], v["seconds"], ctx, events, path)
    if kind == "guard":
        return Guard(name, children[0], v["if"], ctx, events, path)
    if kind == "monitor":
        return Monitor(name, children[0], list(v["abort_if"]), list(v["succeed_if"]), ctx, events, path)
    if kind == "wait":
        return Wait(name, v["seconds"], ctx)
    if kind == "condition":
        return ConditionLeaf(name, v["check"], ctx, events, path)
    if kind == "set":
        return SetValue(name, v["key"], v["value"], ctx)
    if kind == "succeed":
        return py_trees.behaviours.Success(name)
    if kind == "fail":
        return py_trees.behaviours.Failure(name)
    if kind == "running":
        return py_trees.behaviours.Running(name)
    if kind == "strategy_selector":
        strategies = dict(zip(v["strategies"], children, strict=True))
        return StrategySelector(
            name, strategies, v["decide"], built.doc.strategy_order.get(name), ctx, events, path,
            max_attempts=built.doc.max_strategy_attempts,
        )
    if kind == "fsm":
        nodes = {
            state.name: child
            for state, child in zip(
                [s for s in v["states"].values() if s.node is not None], children, strict=True
            )
        }
        return FiniteStateMachine(name, v["states"], nodes, v["initial"], ctx, events, path)
    raise AssertionError(f"node type {kind!r} has no builder")
