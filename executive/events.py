"""Events that nodes report while they tick (strategy decisions, monitor verdicts, FSM transitions,
skill failures). The trace drains them once per tick; strategy selectors ask for the latest reason."""

from __future__ import annotations

from typing import Any


class Events:
    """Per-tick event buffer shared by all nodes of one tree."""

    def __init__(self) -> None:
        self.pending: list[dict[str, Any]] = []
        self.halt_cause = ""
        """Why the whole tree is being halted (set by the runner around the halt; "" otherwise)."""

    def emit(self, kind: str, node: str, **data: Any) -> None:
        self.pending.append({"kind": kind, "node": node, **data})

    def take(self) -> list[dict[str, Any]]:
        events, self.pending = self.pending, []
        return events

    def last_reason_under(self, path: str) -> str:
        """The most recent reason reported by a node at or below `path` in this tick ("" if none)."""
        prefix = path + "/"
        for event in reversed(self.pending):
            node = event["node"]
            if event.get("reason") and (node == path or node.startswith(prefix)):
                return str(event["reason"])
        return ""

    def cause_of_halt(self) -> str:
        """Why a node is being halted now: the run's cause, else the latest reason of this tick (the
        verdict, timeout or guard that stopped its subtree), else its parent's own decision."""
        return self.halt_cause or self.last_reason() or "stopped by its parent node"

    def last_reason(self) -> str:
        """The most recent reason reported by any node in this tick ("" if none)."""
        return next((str(e["reason"]) for e in reversed(self.pending) if e.get("reason")), "")
