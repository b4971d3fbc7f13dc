"""Comparison protocols (`hybridtree compare --protocol tree|paper`): how the compared runs end and
over which window their metrics are computed.

tree (default): each run ends as its tree says (a skill stops when it recognises its goal) and is
    measured over the whole run: the numbers are the run's report.json metrics.
paper: paper 000 Sec. 4.2's comparison, in which every mode runs the same reproduced action and the
    interaction force includes what happens after the goal. Every run gets the run parameter
    `protocol: paper` (`skills.protocol`); a skill that supports it holds its action to its own fixed
    end and records, in the report's `action`, when the action started (`start_s`), when the goal
    was recognised (`goal_s`) and the task's window rule (`hold_s`, `hold_sensitivity_s`).

The window rule, fixed before any run and taken from the task's record, never from the results: for
one object and seed (one pose), every mode's window starts when its own action started and lasts

    L = max over the modes that reached their goal of (goal_s - start_s) + hold_s,

i.e. it ends `hold_s` after the latest goal among the compared modes; when no mode reached its goal,
L is the shortest held action. L is the same for every mode of one object and seed. A mode whose
held action ended before its window (a monitor aborted it) is measured up to its end and marked
`clipped`. A run goes on past its window (the skill holds its action after its goal for at least
the longest hold of `hold_sensitivity_s`), and a run's past does not depend on its future, so the
metrics over the window are exactly those of the same run stopped at the window's end.

Within the window the metrics split into two phases, before the goal and after it: at the
simulator's time of the goal when the task names it (`Task.goal_time_metric`: when the goal was
physically reached), else at `goal_onset_s` (when the observations the goal was recognised from
began), else at `goal_s`. The comparison also reports the changes against the baseline for every
hold of `hold_sensitivity_s` (the sensitivity of the result to the window's length).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from executive.metrics import compute_metrics
from skills.protocol import PAPER, PROTOCOL_PARAM, PROTOCOLS, TREE

__all__ = ["PAPER", "PROTOCOLS", "TREE", "apply_window", "run_params", "slice_timeseries",
           "window_length_s"]

PHASE_METRICS = ("force_mean_N", "force_max_N", "energy_J")
"""The metrics of each phase (and of the sensitivity table)."""


def run_params(protocol: str) -> tuple[tuple[str, Any], ...]:
    """The run parameters a protocol gives every run (`RunJob.params`)."""
    return () if protocol == TREE else ((PROTOCOL_PARAM, protocol),)


def _goal_s(record: Mapping[str, Any]) -> float | None:
    goal = record.get("goal_s")
    return None if goal is None else float(goal) - float(record["start_s"])


def _held_s(record: Mapping[str, Any]) -> float | None:
    end = record.get("end_s")
    return None if end is None else float(end) - float(record["start_s"])


def window_length_s(records: list[Mapping[str, Any] | None], hold_s: float) -> float | None:
    """L of the module doc for the action records of one object and seed (one per mode; None: the
    run recorded no action); None when no run recorded one."""
    known = [r for r in records if r is not None]
    if not known:
        return None
    goals = [g for g in (_goal_s(r) for r in known) if g is not None]
    if goals:
        return max(goals) + hold_s
    held = [h for h in (_held_s(r) for r in known) if h is not None]
    return min(held) if held else None


def slice_timeseries(ts: Mapping[str, np.ndarray], start_s: float, end_s: float) -> dict[str, np.ndarray]:
    """The samples with start_s <= t <= end_s of every per-sample channel of `ts`."""
    t = np.asarray(ts["t"], dtype=float)
    keep = (t >= start_s - 1e-9) & (t <= end_s + 1e-9)
    return {k: np.asarray(v)[keep] for k, v in ts.items()
            if np.ndim(v) >= 1 and len(v) == len(t)}


def _phase(ts: Mapping[str, np.ndarray], start_s: float, end_s: float) -> dict[str, float | None]:
    metrics = compute_metrics(slice_timeseries(ts, start_s, end_s))
    return {"duration_s": end_s - start_s, **{k: metrics[k] for k in PHASE_METRICS}}


def phase_split(record: Mapping[str, Any], task_metrics: Mapping[str, Any]) -> tuple[float | None, str]:
    """Where the phases split (absolute time) and from what: the simulator's time of the goal when a
    registered task names it (`Task.goal_time_metric`) and the run reached its goal, else the onset
    of the observations the goal was recognised from, else the goal's recognition."""
    from skills.tasks import registered_tasks

    if record.get("goal_s") is None:
        return None, "none"
    for task in registered_tasks().values():
        value = task_metrics.get(task.goal_time_metric) if task.goal_time_metric else None
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value), "simulator"
    if record.get("goal_onset_s") is not None:
        return float(record["goal_onset_s"]), "onset"
    return float(record["goal_s"]), "goal"


def apply_window(entry: dict[str, Any], ts: Mapping[str, np.ndarray], length_s: float) -> dict[str, Any]:
    """One run's entry measured over its window of `length_s` (a new entry: metrics over the window,
    task metrics kept, `window` and `phases` added)."""
    record = entry["action"]
    start = float(record["start_s"])
    held = _held_s(record)
    clipped = held is not None and held < length_s - 1e-9
    end = start + (min(length_s, held) if clipped else length_s)
    metrics = compute_metrics(slice_timeseries(ts, start, end))
    metrics["task"] = (entry.get("metrics") or {}).get("task") or {}
    goal = _goal_s(record)
    split, source = phase_split(record, metrics["task"])
    goal_abs = None if split is None or split > end else split
    phases = {
        "before_goal": _phase(ts, start, end if goal_abs is None else goal_abs),
        "after_goal": None if goal_abs is None else _phase(ts, goal_abs, end),
    }
    return {
        **entry,
        "metrics": metrics,
        "window": {"start_s": start, "end_s": end, "length_s": length_s, "goal_s": goal,
                   "phase_split_s": None if goal_abs is None else goal_abs - start,
                   "phase_split_from": source,
                   "clipped": clipped, "goal": record.get("goal", "goal"),
                   "after_goal": record.get("after_goal", "after the goal")},
        "phases": phases,
    }


def load_timeseries(root: str, entry: Mapping[str, Any]) -> dict[str, np.ndarray] | None:
    path = os.path.join(root, entry["folder"], "timeseries.npz")
    if not os.path.exists(path):
        return None
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def paper_windows(runs: list[dict[str, Any]], root: str, holds_s: list[float | None]
                  ) -> tuple[list[list[dict[str, Any]]], list[str]]:
    """Every run measured over its (object, seed)'s common window (module doc), once per hold of
    `holds_s` (None: the records' own rule `hold_s`). Returns, per hold, the new entries (in the order
    of `runs`), and notes on runs that could not be windowed (they keep their whole-run metrics).
    Each run's timeseries is read once."""
    groups: dict[tuple[str, int], list[int]] = {}
    for index, entry in enumerate(runs):
        groups.setdefault((entry["object"], entry["seed"]), []).append(index)
    lengths: dict[int, list[float | None]] = {}
    for indices in groups.values():
        records = [runs[i].get("action") for i in indices]
        own = next((float(r["hold_s"]) for r in records if r is not None), None)
        per_hold = []
        for hold in holds_s:
            rule = own if hold is None else hold
            per_hold.append(None if rule is None else window_length_s(records, rule))
        for i in indices:
            lengths[i] = per_hold
    out = [list(runs) for _ in holds_s]
    notes: list[str] = []
    for i, entry in enumerate(runs):
        where = f"{entry['object']} {entry['mode']} seed {entry['seed']}"
        if entry.get("action") is None or lengths[i][0] is None:
            notes.append(f"{where}: no action record (the run's skills do not support the paper "
                         "protocol, or it ended before its action): measured over the whole run")
            continue
        ts = load_timeseries(root, entry)
        if ts is None:
            notes.append(f"{where}: no timeseries: measured over the whole run")
            continue
        for k, length in enumerate(lengths[i]):
            if length is not None:
                out[k][i] = apply_window(entry, ts, length)
    return out, notes


def sensitivity_holds(runs: list[Mapping[str, Any]]) -> list[float]:
    """The holds of every run's record's `hold_sensitivity_s`, each once, sorted."""
    return sorted({float(h) for r in runs if r.get("action")
                   for h in r["action"].get("hold_sensitivity_s", [])})
