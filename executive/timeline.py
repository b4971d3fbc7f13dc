"""A run's timeline as one picture: every node's status over time, the events, and beneath on the same
time axis the measured contact force and the controller's stiffness (`hybridtree replay RUN --plot`).

Reads only the run folder (trace.jsonl, and timeseries.npz when present), so any finished run, from
any machine, can be drawn.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from executive.replay import describe_event, read_trace

__all__ = ["STATUS_COLOURS", "status_intervals", "write_timeline"]

STATUS_COLOURS = {"RUNNING": "#4c8bd6", "SUCCESS": "#3aa655", "FAILURE": "#d64c4c", "INVALID": "#d9d9d9"}
"""Colour per node status (INVALID: not running, e.g. halted or not yet started)."""

_LISTED_EVENTS = 12
_EVENT_COLOURS = {"strategy_decision": "#7a4cd6", "strategy_attempt": "#d68a4c", "strategy_result": "#d6b84c",
                  "monitor": "#d64c9a", "fsm_transition": "#4cd6c8"}


Interval = tuple[float, float, str]


def status_intervals(entries: list[dict[str, Any]], end_s: float) -> dict[str, list[Interval]]:
    """Per node path (in the order nodes first change), its (start, end, status) intervals."""
    current: dict[str, tuple[float, str]] = {}
    intervals: dict[str, list[Interval]] = {}
    for entry in entries:
        t = float(entry["t"])
        for path, status in entry.get("status", {}).items():
            if path in current:
                start, previous = current[path]
                if t > start:
                    intervals[path].append((start, t, previous))
            intervals.setdefault(path, [])
            current[path] = (t, status)
    for path, (start, status) in current.items():
        intervals[path].append((start, max(end_s, start), status))
    return intervals


def write_timeline(run_dir: str, out_png: str, *, max_nodes: int = 40) -> str:
    """Draw the run in `run_dir` into `out_png`; returns the path written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    entries = read_trace(run_dir)
    if not entries:
        raise ValueError(f"{run_dir}: the trace is empty")
    ts_path = os.path.join(run_dir, "timeseries.npz") if os.path.isdir(run_dir) else None
    series = dict(np.load(ts_path)) if ts_path and os.path.exists(ts_path) else None
    end_s = float(entries[-1]["t"]) + 0.01
    if series is not None and len(series["t"]):
        end_s = max(end_s, float(series["t"][-1]))
    intervals = status_intervals(entries, end_s)
    paths = list(intervals)[:max_nodes]
    rows = 3 if series is not None else 1
    heights = [max(3.0, 0.28 * len(paths))] + [1.6] * (rows - 1)
    n_listed = min(_LISTED_EVENTS + 1, sum(1 for e in entries for ev in e.get("events", ())
                                           if ev["kind"] in _EVENT_COLOURS))
    text_in = 0.14 * n_listed
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(12, sum(heights) + 1.0 + text_in),
                             gridspec_kw={"height_ratios": heights}, squeeze=False)
    ax = axes[0][0]
    for row, path in enumerate(paths):
        for start, end, status in intervals[path]:
            ax.barh(row, end - start, left=start, height=0.7, color=STATUS_COLOURS.get(status, "#999999"))
    ax.set_yticks(range(len(paths)), [("  " * p.count("/")) + p.rsplit("/", 1)[-1] for p in paths],
                  fontsize=8)
    ax.invert_yaxis()
    notes = []
    for entry in entries:
        for event in entry.get("events", ()):
            colour = _EVENT_COLOURS.get(event["kind"])
            if colour is None:
                continue
            for a in (row[0] for row in axes):
                a.axvline(float(entry["t"]), color=colour, lw=0.8, ls="--", alpha=0.8)
            notes.append((float(entry["t"]), describe_event(event)))
    for i, (t, _) in enumerate(notes):
        ax.annotate(str(i + 1), (t, -0.6), fontsize=7, ha="center", color="#333333", annotation_clip=False)
    handles = [Patch(color=c, label=s) for s, c in STATUS_COLOURS.items()]
    handles += [Patch(color=c, label=k) for k, c in _EVENT_COLOURS.items()]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    listed = [f"{i + 1}. t = {t:.2f} s  {text}" for i, (t, text) in enumerate(notes[:_LISTED_EVENTS])]
    if len(notes) > _LISTED_EVENTS:
        listed.append(f"... {len(notes) - _LISTED_EVENTS} more (hybridtree replay lists them all)")
    fig.text(0.01, 0.005, "\n".join(text[:150] for text in listed), fontsize=7, va="bottom",
             family="monospace")
    ax.set_title(f"{os.path.basename(os.path.abspath(run_dir))}: node status over time")
    if series is not None:
        t = series["t"]
        force = np.linalg.norm(series["F_contact"], axis=1)
        axes[1][0].plot(t, force, color="#333333", lw=0.8)
        axes[1][0].set_ylabel("|F contact| [N]")
        K = series["K"]
        for i, axis in enumerate("xyz"):
            axes[2][0].plot(t, K[:, i, i], lw=0.9, label=f"K_{axis}{axis}")
        axes[2][0].set_ylabel("stiffness [N/m]")
        axes[2][0].legend(fontsize=7, loc="upper right")
    axes[-1][0].set_xlabel("run time [s]")
    axes[-1][0].set_xlim(0.0, end_s)
    fig.tight_layout(rect=(0.0, text_in / (sum(heights) + 1.0 + text_in), 1.0, 1.0))
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    return out_png
