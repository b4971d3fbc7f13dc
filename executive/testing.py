"""Tick-by-tick testing of trees in plain pytest (like BehaviorTree.CPP's node mocking).

    from executive.testing import Harness

    h = Harness("trees/cutting.yaml", scripts={"**/slice": "RRF", "**/saw": "RS"})
    h.set("target", {"class": "carrot"})
    h.tick()                                  # exactly one tick, then the clock moves one tick period
    h.assert_status("**/slice", "RUNNING")
    assert h.active_strategy == "slice"

Path patterns: node paths are names joined by "/" (`sequence/strategy_selector/slice/approach`);
`*` matches within one name, `**` matches any number of names, and a pattern matches the end of a
path at a name boundary (so "approach" matches every node named approach). Scripted stand-ins
replace matching nodes (a leaf or a whole subtree) and return the given statuses in turn, repeating
the last: "RRS" or ["RUNNING", "RUNNING", "SUCCESS"]. A `ScriptedRobot` provides the robot state that
force and workspace conditions read; set its wrench and tool position per tick.
"""

from __future__ import annotations

import fnmatch
import functools
from collections.abc import Iterable
from typing import Any

import numpy as np
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from executive.builder import BuiltTree, build_tree
from executive.clock import ManualClock
from executive.language import NodeSpec
from executive.loader import TreeDoc, load_tree
from executive.trace import TraceRecorder
from skills.control.backend import RobotBackend, RobotState

__all__ = ["Harness", "ScriptedController", "ScriptedLeaf", "ScriptedRobot", "match_path", "parse_statuses"]

_LETTERS = {"R": Status.RUNNING, "S": Status.SUCCESS, "F": Status.FAILURE}


def parse_statuses(script: str | Iterable[str | Status]) -> list[Status]:
    """ "RRS" or ["RUNNING", "SUCCESS"] (or Status values) -> list of Status."""
    if isinstance(script, str):
        items: list[Any] = [_LETTERS.get(c) for c in script.replace(" ", "")]
        if not items or None in items:
            raise ValueError(f"status script {script!r}: use letters R (RUNNING), S (SUCCESS), F (FAILURE)")
        return items
    out = []
    for item in script:
        if isinstance(item, Status):
            out.append(item)
        elif isinstance(item, str) and item.upper() in Status.__members__ and item.upper() != "INVALID":
            out.append(Status[item.upper()])
        else:
            raise ValueError(f"unknown status {item!r}; use RUNNING, SUCCESS or FAILURE")
    if not out:
        raise ValueError("empty status script")
    return out


def _match_segments(pattern: tuple[str, ...], path: tuple[str, ...]) -> bool:
    if not pattern:
        return not path
    head, rest = pattern[0], pattern[1:]
    if head == "**":
        return any(_match_segments(rest, path[i:]) for i in range(len(path) + 1))
    return bool(path) and fnmatch.fnmatchcase(path[0], head) and _match_segments(rest, path[1:])


@functools.lru_cache(maxsize=4096)
def match_path(pattern: str, path: str) -> bool:
    """True if the node path matches the pattern: glob per name (`*`, `?`), `**` for any number of
    names; without a leading "/" the pattern may match any ending of the path at a name boundary."""
    segments = tuple(pattern.strip("/").split("/"))
    names = tuple(path.split("/"))
    if pattern.startswith("/"):
        return _match_segments(segments, names)
    return any(_match_segments(segments, names[i:]) for i in range(len(names)))


class ScriptedLeaf(Behaviour):
    """Stand-in for a node: returns scripted statuses in turn (the last one repeats).

    `ticks` counts updates, `starts` initialisations, `halts` interruptions while RUNNING.
    """

    def __init__(self, name: str, statuses: list[Status], reason: str = "") -> None:
        super().__init__(name)
        self.statuses = statuses
        self.reason = reason
        self.ticks = 0
        self.starts = 0
        self.halts = 0
        self._index = 0
        self.events = None
        self.path = name

    def initialise(self) -> None:
        self.starts += 1

    def update(self) -> Status:
        status = self.statuses[min(self._index, len(self.statuses) - 1)]
        self._index += 1
        self.ticks += 1
        if status == Status.FAILURE and self.events is not None:
            self.events.emit(
                "skill_failed", self.path, reason=self.reason or f"scripted failure of {self.name}"
            )
        return status

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.halts += 1


class ScriptedController:
    """Records what skills ask of the controller (references, holds) for assertions."""

    def __init__(self, mode: str = "cartesian") -> None:
        self.mode = mode
        self.references: list[Any] = []
        self.holds = 0
        self.releases = 0

    def set_reference(self, ref: Any) -> None:
        self.references.append(ref)

    def hold(self) -> None:
        self.holds += 1

    def release(self) -> None:
        self.releases += 1


class ScriptedRobot(RobotBackend):
    """A robot whose state the test sets (wrench, tool position); time comes from the harness clock."""

    dt_s = 0.001

    def __init__(self, clock: ManualClock | None = None) -> None:
        self.clock = clock or ManualClock()
        self._controller = ScriptedController()
        self.q = np.zeros(7)
        self.tool_position_m = np.array([0.5, 0.0, 0.3])
        self.tool_orientation_wxyz = np.array([0.0, 1.0, 0.0, 0.0])
        self.wrench_external = np.zeros(6)

    @property
    def controller(self) -> ScriptedController:
        return self._controller

    def set_force(self, force_N: Iterable[float]) -> None:
        self.wrench_external = np.concatenate([np.asarray(list(force_N), dtype=float), np.zeros(3)])[:6]

    def state(self) -> RobotState:
        return RobotState(
            self.clock.now_s(),
            self.q.copy(),
            np.zeros(7),
            np.zeros(7),
            self.tool_position_m.copy(),
            self.tool_orientation_wxyz.copy(),
            np.zeros(6),
            self.wrench_external.copy(),
        )

    def now_s(self) -> float:
        return self.clock.now_s()

    def advance(self, duration_s: float) -> None:
        self.clock.advance(duration_s)

    def timeseries(self) -> dict[str, np.ndarray]:
        return {}


class Harness:
    """Load a tree, script leaves, set inputs, tick exactly once at a time, and assert on the result."""

    def __init__(
        self,
        tree: str | TreeDoc,
        *,
        object_name: str | None = None,
        scripts: dict[str, str | Iterable[str]] | None = None,
        tick_hz: float | None = None,
        robot: Any = None,
        models: Any = None,
    ) -> None:
        self.doc = tree if isinstance(tree, TreeDoc) else load_tree(tree, object_name)
        self.clock = ManualClock()
        self.robot = robot if robot is not None else ScriptedRobot(self.clock)
        if robot is not None:
            self.clock = robot  # a real or custom backend is its own clock
        self.tick_hz = float(tick_hz or self.doc.tick_hz)
        self.scripts = {pattern: parse_statuses(s) for pattern, s in (scripts or {}).items()}
        self._used: set[str] = set()
        self.built: BuiltTree = build_tree(
            self.doc, clock=self.clock, robot=self.robot, models=models, replace=self._replace
        )
        unused = [p for p in self.scripts if p not in self._used]
        if unused:
            raise ValueError(
                f"script pattern(s) {unused} match no node; paths are:\n  " + "\n  ".join(self.paths())
            )
        self.recorder = TraceRecorder(self.built)
        self.trace: list[dict[str, Any]] = []
        self.ticks = 0
        self.tick_counts: dict[str, int] = dict.fromkeys(self.built.nodes, 0)

    def _replace(self, spec: NodeSpec, built: BuiltTree) -> Behaviour | None:
        for pattern, statuses in self.scripts.items():
            if match_path(pattern, spec.path):
                self._used.add(pattern)
                leaf = ScriptedLeaf(spec.name, statuses)
                leaf.events, leaf.path = built.events, spec.path
                return leaf
        return None

    # -- driving -----------------------------------------------------------------------------------------
    @property
    def blackboard(self):
        return self.built.blackboard

    def set(self, key: str, value: Any) -> None:
        """Set a blackboard input (before the next tick)."""
        self.built.blackboard.set(key, value)

    def advance(self, seconds: float) -> None:
        """Move the run clock forward without ticking."""
        self.clock.advance(seconds)

    def tick(self, times: int = 1, inputs: dict[str, Any] | None = None) -> Status:
        """Tick the root exactly once (`times` times), each followed by one tick period of clock time.

        `inputs` are blackboard values set before the (first) tick.
        """
        for key, value in (inputs or {}).items():
            self.set(key, value)
        for _ in range(times):
            for node in self.built.root.tick():
                path = getattr(node, "path", None)
                if path in self.tick_counts:
                    self.tick_counts[path] += 1
            self.ticks += 1
            self.trace.append(self.recorder.record(self.ticks, self.clock.now_s()))
            self.clock.advance(1.0 / self.tick_hz)
        return self.built.root.status

    def run(self, max_ticks: int = 10_000) -> Status:
        """Tick until the root is SUCCESS or FAILURE (at most `max_ticks`)."""
        for _ in range(max_ticks):
            if self.tick() in (Status.SUCCESS, Status.FAILURE):
                break
        return self.built.root.status

    # -- looking ----------------------------------------------------------------------------------------
    def paths(self) -> list[str]:
        return list(self.built.nodes)

    def find(self, pattern: str) -> list[str]:
        return [p for p in self.built.nodes if match_path(pattern, p)]

    def node(self, pattern: str) -> Behaviour:
        """The one node matching `pattern` (AssertionError listing candidates otherwise)."""
        found = self.find(pattern)
        if len(found) != 1:
            what = "no node" if not found else f"{len(found)} nodes ({', '.join(found)})"
            raise AssertionError(f"pattern {pattern!r} matches {what}\n{self.render()}")
        return self.built.nodes[found[0]]

    def status(self, pattern: str = "") -> Status:
        return self.built.root.status if not pattern else self.node(pattern).status

    def tick_count(self, pattern: str) -> int:
        """How many times the node was ticked so far."""
        return self.tick_counts[self.node(pattern).path]

    @property
    def active_strategy(self) -> str | None:
        return self.built.active_strategy()

    def attempts(self) -> list[dict[str, Any]]:
        return self.built.attempts()

    def events(self, kind: str | None = None) -> list[dict[str, Any]]:
        """All trace events so far (of one kind, if given)."""
        return [
            e for entry in self.trace for e in entry.get("events", ()) if kind is None or e["kind"] == kind
        ]

    def render(self) -> str:
        """The tree as text with each node's status and tick count."""
        lines = [f"tree {self.doc.name} after {self.ticks} tick(s), t = {self.clock.now_s():.3f} s:"]
        for path, node in self.built.nodes.items():
            depth = path.count("/")
            spec = self.built.specs[path]
            scripted = " [scripted]" if isinstance(node, ScriptedLeaf) else ""
            lines.append(
                f"  {'  ' * depth}{node.name} ({spec.type}){scripted}: {node.status.name}, "
                f"ticks {self.tick_counts[path]}"
            )
        return "\n".join(lines)

    # -- asserting --------------------------------------------------------------------------------------
    def assert_status(self, pattern: str, expected: str | Status) -> None:
        expected_status = expected if isinstance(expected, Status) else Status[expected.upper()]
        actual = self.status(pattern)
        if actual != expected_status:
            raise AssertionError(
                f"{pattern or 'root'}: expected {expected_status.name}, got {actual.name}\n{self.render()}"
            )

    def assert_tick_count(self, pattern: str, expected: int) -> None:
        actual = self.tick_count(pattern)
        if actual != expected:
            raise AssertionError(f"{pattern}: expected {expected} tick(s), got {actual}\n{self.render()}")

    def assert_strategy(self, expected: str | None) -> None:
        if self.active_strategy != expected:
            raise AssertionError(
                f"active strategy: expected {expected!r}, got {self.active_strategy!r}\n{self.render()}"
            )

    def assert_event(self, kind: str, **fields: Any) -> dict[str, Any]:
        """The first trace event of `kind` whose fields include `fields`; AssertionError if none."""
        for event in self.events(kind):
            if all(event.get(k) == v for k, v in fields.items()):
                return event
        raise AssertionError(
            f"no {kind!r} event with {fields}; events so far:\n  "
            + "\n  ".join(map(str, self.events()))
            + f"\n{self.render()}"
        )
