"""The per-tick trace (trace.jsonl): time, nodes whose status changed, blackboard writes, events
(strategy decisions, monitor verdicts, FSM transitions, failures) and the active strategy."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np
from py_trees.common import Status

from executive.builder import BuiltTree

MAX_ARRAY_SIZE = 256


def to_json(value: Any, depth: int = 0) -> Any:
    """A JSON-safe copy: numpy -> lists/floats, dataclasses -> dicts, NaN/inf -> strings, others -> repr."""
    if depth > 8:
        return repr(value)
    if value is None or isinstance(value, bool | str | int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, np.generic):
        return to_json(value.item(), depth + 1)
    if isinstance(value, np.ndarray):
        if value.size > MAX_ARRAY_SIZE:  # e.g. an image: the trace records its shape, not its pixels
            return {"array_shape": list(value.shape), "dtype": str(value.dtype)}
        return to_json(value.tolist(), depth + 1)
    if isinstance(value, dict):
        return {str(k): to_json(v, depth + 1) for k, v in value.items()}
    if isinstance(value, list | tuple | set):
        return [to_json(v, depth + 1) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_json(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value)}
    if isinstance(value, Status):
        return value.name
    return repr(value)


class TraceRecorder:
    """Builds one trace entry per tick by diffing node statuses and draining blackboard and events."""

    def __init__(self, built: BuiltTree) -> None:
        self.built = built
        self._paths = list(built.nodes)
        self._nodes = list(built.nodes.values())
        self._last = [Status.INVALID] * len(self._nodes)
        """Each node's status at the last entry (in the order of `_nodes`)."""
        self._strategy: str | None = None
        self.entries_written = 0

    def record(self, tick: int, t_s: float) -> dict[str, Any]:
        changed = {}
        statuses = [node.status for node in self._nodes]
        if statuses != self._last:  # most ticks change no status: one list comparison tells
            for path, status, before in zip(self._paths, statuses, self._last, strict=True):
                if status is not before:
                    changed[path] = status.name
            self._last = statuses
        entry: dict[str, Any] = {"tick": tick, "t": round(t_s, 6), "status": changed}
        writes = self.built.blackboard.take_changes()
        if writes:
            entry["blackboard"] = to_json(writes)
        events = self.built.events.take()
        if events:
            entry["events"] = to_json(events)
            if any(e["kind"].startswith("strategy") for e in events) or changed:
                self._strategy = self.built.active_strategy()
        entry["strategy"] = self._strategy
        return entry

    @staticmethod
    def dumps(entry: dict[str, Any]) -> str:
        return json.dumps(entry, separators=(",", ":"))
