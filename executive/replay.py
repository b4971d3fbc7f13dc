"""Reading a run's trace.jsonl back: the event timeline and every node's status at a given time.

The trace stores only status changes per tick, so the statuses at time t are the accumulation of
all changes up to the last tick at or before t.
"""

from __future__ import annotations

import json
import os
from typing import Any


def read_trace(path: str) -> list[dict[str, Any]]:
    """Entries of a trace.jsonl (or of RUN_DIR/trace.jsonl); ValueError naming the bad line."""
    if os.path.isdir(path):
        path = os.path.join(path, "trace.jsonl")
    if os.path.exists(path) and not os.path.isfile(path):
        raise ValueError(f"{path}: not a regular file (hint: give a run folder or its trace.jsonl)")
    entries = []
    with open(path, encoding="utf-8", errors="replace") as handle:
        for number, line in enumerate(handle, start=1):
            if not line.strip():
                continue
            try:
                entry = json.loads(line)
            except (json.JSONDecodeError, RecursionError) as exc:
                reason = exc.msg if isinstance(exc, json.JSONDecodeError) else "nested too deeply"
                raise ValueError(f"{path}:{number}: not a JSON trace entry ({reason})") from None
            wrong = _entry_problem(entry)
            if wrong:
                raise ValueError(f"{path}:{number}: not a trace entry: {wrong} "
                                 "(hint: give a trace.jsonl written by `hybridtree run`)")
            entries.append(entry)
    return entries


def _entry_problem(entry: Any) -> str | None:
    """What keeps `entry` from being a trace entry (a mapping with tick, t, status, events), or None."""
    if not isinstance(entry, dict):
        return f"a JSON {type(entry).__name__}, not an object"
    if not isinstance(entry.get("tick"), int) or isinstance(entry.get("tick"), bool):
        return "no integer 'tick'"
    t = entry.get("t")
    if isinstance(t, bool) or not isinstance(t, int | float) or t != t:
        return "no number 't'"
    if not isinstance(entry.get("status", {}), dict) or not all(
            isinstance(v, str) for v in entry.get("status", {}).values()):
        return "'status' is not a mapping of node paths to statuses"
    events = entry.get("events", [])
    if not isinstance(events, list) or not all(isinstance(e, dict) and isinstance(e.get("kind"), str)
                                               for e in events):
        return "'events' is not a list of events with a 'kind'"
    if "strategy" in entry and entry["strategy"] is not None and not isinstance(entry["strategy"], str):
        return "'strategy' is not a name"
    return None


def statuses_at(
    entries: list[dict[str, Any]], t_s: float | None = None
) -> tuple[dict[str, str], dict | None]:
    """Every node's status after the last tick at or before `t_s` (None: the end), and that entry."""
    statuses: dict[str, str] = {}
    last = None
    for entry in entries:
        if t_s is not None and entry["t"] > t_s + 1e-9:
            break
        statuses.update(entry.get("status", {}))
        last = entry
    return statuses, last


def describe_event(event: dict[str, Any]) -> str:
    """One readable line for a trace event."""
    kind, node = event["kind"], event["node"]
    details = {k: v for k, v in event.items() if k not in ("kind", "node")}
    if kind == "strategy_decision":
        text = f"ranked {', '.join(details.get('ranked', [])) or 'nothing'}"
        if details.get("reasons"):
            text += " (" + "; ".join(details["reasons"]) + ")"
    elif kind == "strategy_attempt":
        text = f"attempt {details.get('attempt')}: {details.get('strategy')}"
        if details.get("after"):
            text += f" after {details['after'].removesuffix(' failed')} failed"
    elif kind == "strategy_result":
        text = f"{details.get('strategy')} {details.get('status')}" + (
            f": {details['why']}" if details.get("why") else ""
        )
    elif kind == "monitor":
        text = f"{details.get('verdict')}: {details.get('reason')}"
    elif kind == "fsm_transition":
        text = f"{details.get('from', '-')} -> {details.get('to')} ({details.get('why')})"
    elif kind == "halted":
        text = details.get("cause") or "no cause recorded"
    else:
        text = details.get("reason") or ", ".join(f"{k}={v}" for k, v in details.items())
    return f"{node}: {kind}: {text}"


def timeline(
    entries: list[dict[str, Any]], kinds: set[str] | None = None, until_s: float | None = None
) -> list[str]:
    """One line per event (of `kinds`, if given) up to time `until_s` (None: the end); for a time past
    the end of the run the last line says so."""
    lines = []
    for entry in entries:
        if until_s is not None and entry["t"] > until_s + 1e-9:
            break
        for event in entry.get("events", ()):
            if kinds is None or event["kind"] in kinds:
                lines.append(f"t = {entry['t']:8.3f} s  tick {entry['tick']:6d}  {describe_event(event)}")
    if until_s is not None and entries and until_s > entries[-1]["t"] + 1e-9:
        lines.append(f"t = {until_s:g} s is past the end of the run (last tick {entries[-1]['tick']} at "
                     f"t = {entries[-1]['t']:.3f} s): every event is shown, and the statuses at the end")
    return lines


def render_statuses(statuses: dict[str, str]) -> list[str]:
    return [
        f"{'  ' * path.count('/')}{path.rsplit('/', 1)[-1]}: {status}" for path, status in statuses.items()
    ]
