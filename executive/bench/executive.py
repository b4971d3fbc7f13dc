"""Benchmark: the executive's tick overhead per node, YAML-built tree vs hand-built py_trees tree.

For 10, 100 and 1000 nodes it builds the same shape twice in one process: (a) from YAML through the
loader and builder, ticked by the runner's per-tick work (tree tick + trace entry with status diff,
blackboard changes and events); (b) by hand from py_trees classes, ticked with `tick_once()`. The
shape: a root sequence of reactive selectors, each holding blackboard-condition leaves that fail and
a last leaf that succeeds, so every leaf is ticked every tick. The hand-built leaves are py_trees'
`CheckBlackboardVariableValue` on a py_trees blackboard, the YAML leaves are `compare` conditions.
Reported: microseconds per node per tick (best of several repeats) and the ratio YAML / hand-built;
then the cost of loading (reading with marks, parsing, validating) a 2000-node tree of that shape.
"""

from __future__ import annotations

import argparse
import operator
import os
import tempfile

import py_trees
from py_trees.common import ComparisonExpression

from executive.bench.timing import best_time
from executive.builder import build_tree
from executive.clock import ManualClock
from executive.loader import load_tree
from executive.trace import TraceRecorder

LOADING_NODES = 2000
LOADING_TARGET_MS = 0.1
"""Target of tree loading per node for a 2000-node tree."""


def _shape(n_nodes: int) -> list[int]:
    """Leaves per selector so that 1 + groups * (1 + leaves) is about n_nodes (groups of up to 9 leaves)."""
    leaves_per_group = 9 if n_nodes >= 100 else 3
    groups = max(1, round((n_nodes - 1) / (leaves_per_group + 1)))
    return [leaves_per_group] * groups


def yaml_text(groups: list[int], leaves_kind: str) -> str:
    lines = [
        "name: bench",
        "blackboard: {x: 1.0}",
        "root:",
        "  sequence:",
        "    memory: false",
        "    children:",
    ]
    fail = (
        "condition: {check: {compare: {key: x, op: '>', value: 2.0}}, name: c%d}"
        if leaves_kind == "condition"
        else "fail: {name: c%d}"
    )
    succeed = (
        "condition: {check: {compare: {key: x, op: '<', value: 2.0}}, name: ok}"
        if leaves_kind == "condition"
        else "succeed: {name: ok}"
    )
    for g, leaves in enumerate(groups):
        lines += [
            "      - selector:",
            f"          name: s{g}",
            "          memory: false",
            "          children:",
        ]
        lines += [f"            - {fail % i}" for i in range(leaves - 1)]
        lines.append(f"            - {succeed}")
    return "\n".join(lines) + "\n"


def hand_built_constant(groups: list[int]) -> py_trees.behaviour.Behaviour:
    selectors = []
    for g, leaves in enumerate(groups):
        children = [py_trees.behaviours.Failure(f"c{i}") for i in range(leaves - 1)] + [
            py_trees.behaviours.Success("ok")
        ]
        selectors.append(py_trees.composites.Selector(f"s{g}", memory=False, children=children))
    return py_trees.composites.Sequence("sequence", memory=False, children=selectors)


def hand_built(groups: list[int]) -> py_trees.behaviour.Behaviour:
    py_trees.blackboard.Blackboard.enable_activity_stream(False)
    writer = py_trees.blackboard.Client(name="bench_writer")
    writer.register_key("x", access=py_trees.common.Access.WRITE)
    writer.x = 1.0
    selectors = []
    for g, leaves in enumerate(groups):
        children = [
            py_trees.behaviours.CheckBlackboardVariableValue(
                f"c{i}", ComparisonExpression("x", 2.0, operator.gt)
            )
            for i in range(leaves - 1)
        ]
        children.append(
            py_trees.behaviours.CheckBlackboardVariableValue(
                "ok", ComparisonExpression("x", 2.0, operator.lt)
            )
        )
        selectors.append(py_trees.composites.Selector(f"s{g}", memory=False, children=children))
    return py_trees.composites.Sequence("sequence", memory=False, children=selectors)


def measure(n_nodes: int, ticks: int, repeats: int, leaves_kind: str = "condition") -> dict[str, float]:
    groups = _shape(n_nodes)
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "bench.yaml")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(yaml_text(groups, leaves_kind))
        doc = load_tree(path)
    clock = ManualClock()
    built = build_tree(doc, clock=clock)
    recorder = TraceRecorder(built)
    count = len(built.nodes)
    state = {"tick": 0}

    def yaml_tick() -> None:
        built.root.tick_once()
        state["tick"] += 1
        recorder.record(state["tick"], clock.now_s())

    hand = hand_built(groups) if leaves_kind == "condition" else hand_built_constant(groups)
    hand_count = sum(1 for _ in hand.iterate())
    assert hand_count == count, (hand_count, count)
    yaml_tick(), hand.tick_once()  # warm up; both trees reach SUCCESS every tick
    assert built.root.status == hand.status == py_trees.common.Status.SUCCESS
    yaml_s = hand_s = float("inf")
    for _ in range(repeats):  # interleaved, so load changes on the machine hit both alike
        yaml_s = min(yaml_s, best_time(yaml_tick, number=ticks, repeat=1))
        hand_s = min(hand_s, best_time(hand.tick_once, number=ticks, repeat=1))
    return {
        "nodes": count,
        "yaml_us_per_node": yaml_s / count * 1e6,
        "hand_us_per_node": hand_s / count * 1e6,
        "ratio": yaml_s / hand_s,
    }


def loading_ms_per_node(n_nodes: int, repeats: int = 3) -> tuple[int, float]:
    """(nodes, best milliseconds per node) of `load_tree` (read, parse, validate) on the bench shape."""
    groups = _shape(n_nodes)
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "bench.yaml")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(yaml_text(groups, "condition"))
        load_tree(path)  # first load: imports and caches
        seconds = best_time(lambda: load_tree(path), repeat=repeats)
    count = 1 + sum(1 + leaves for leaves in groups)
    return count, seconds / count * 1e3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hybridtree bench executive", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[10, 100, 1000], help="approximate node counts"
    )
    parser.add_argument("--ticks", type=int, default=0, help="ticks per repeat (default: ~20000 node-ticks)")
    parser.add_argument("--repeats", type=int, default=15, help="repeats; the best is reported")
    parser.add_argument("--loading-only", action="store_true", help="measure only the tree loading")
    args = parser.parse_args(argv)
    if args.loading_only:
        _print_loading()
        return 0
    print(
        "executive tick overhead per node: YAML-built (runner tick + trace) vs hand-built py_trees, "
        "same shape"
    )
    print(f"{'leaves':>10} {'nodes':>6} {'yaml us/node':>13} {'hand us/node':>13} {'ratio':>7}")
    for leaves_kind, label in (("condition", "condition"), ("constant", "constant")):
        for size in args.sizes:
            ticks = args.ticks or max(20, 10000 // size)
            row = measure(size, ticks, args.repeats, leaves_kind)
            print(
                f"{label:>10} {row['nodes']:>6} {row['yaml_us_per_node']:>13.3f} "
                f"{row['hand_us_per_node']:>13.3f} {row['ratio']:>6.2f}x"
            )
    print(
        "condition: YAML `compare` leaves vs py_trees CheckBlackboardVariableValue; "
        "constant: succeed/fail leaves vs py_trees Success/Failure"
    )
    print("target: ratio <= 1.2x")
    _print_loading()
    return 0


def _print_loading() -> None:
    nodes, ms = loading_ms_per_node(LOADING_NODES)
    print(f"tree loading (load_tree: YAML with marks, parsing, validation), {nodes} nodes: {ms:.3f} ms "
          f"per node (target <= {LOADING_TARGET_MS:.1f} ms)")
