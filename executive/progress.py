"""Live progress on the terminal: a run's simulated time, decisions and verdicts, and per-item progress
with the time left for commands that do many things (compare, train, bench).

On a terminal a tqdm bar is redrawn in place and event lines are printed above it; elsewhere (a pipe,
a log file, CI) plain lines are printed instead. Progress only reads what the run reports (trace
entries, the runner's periodic `Progress`), so it never changes a run.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any, TextIO

from tqdm import tqdm

from executive.replay import describe_event

QUIET_EVENTS = {"halted"}
"""Event kinds not shown live (every halt follows a verdict or decision that is shown)."""


def _is_terminal(stream: TextIO) -> bool:
    return bool(getattr(stream, "isatty", lambda: False)())


def _clock(seconds: float) -> str:
    seconds = max(0, round(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"


def detection_text(key: str, value: Any) -> str:
    """`target: carrot (0.97) at [0.5, 0.02, 0.01]` for a blackboard write holding a detection record
    (a mapping with `class` and `confidence`); '' for other values."""
    if not isinstance(value, dict) or "class" not in value or "confidence" not in value:
        return ""
    where = value.get("centre_m") or value.get("cut_point")
    at = f" at {[round(float(v), 3) for v in where]}" if isinstance(where, list) else ""
    return f"{key}: {value['class']} ({float(value['confidence']):.2f}){at}"


@dataclass
class RunProgress:
    """A run's live progress: simulated time against `max_time_s`, the real-time factor, the active
    node and strategy, and one line per detection, decision, verdict, fallback and failure.

    `entry` is a trace sink (one call per tick); `tick` is the runner's periodic progress callback."""

    max_time_s: float
    stream: TextIO = field(default_factory=lambda: sys.stderr)
    terminal: bool | None = None
    t_s: float = 0.0
    active: str = "-"
    strategy: str | None = None

    def __post_init__(self) -> None:
        if self.terminal is None:
            self.terminal = _is_terminal(self.stream)
        self._wall_start = time.perf_counter()
        self._bar = (tqdm(total=round(self.max_time_s, 3), file=self.stream, unit="s", dynamic_ncols=True,
                          bar_format="{l_bar}{bar}| {n:.2f}/{total:g} s simulated {postfix}", leave=False)
                     if self.terminal else None)

    def say(self, line: str) -> None:
        if self._bar is not None:
            self._bar.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def realtime_factor(self) -> float:
        wall = time.perf_counter() - self._wall_start
        return self.t_s / wall if wall > 0 else 0.0

    def entry(self, entry: dict[str, Any]) -> None:
        """One trace entry: print what happened in the tick, move the bar to its time."""
        self.t_s = float(entry.get("t", self.t_s))
        stamp = f"  t = {self.t_s:7.2f} s  "
        for key, value in (entry.get("blackboard") or {}).items():
            if text := detection_text(key, value):
                self.say(stamp + "detected " + text)
        for event in entry.get("events", ()):
            if event.get("kind") not in QUIET_EVENTS:
                self.say(stamp + _event_text(event))
        if entry.get("strategy"):
            self.strategy = entry["strategy"]
        if self._bar is not None:
            self._bar.n = min(round(self.t_s, 3), self._bar.total)
            self._bar.set_postfix_str(self._status(), refresh=False)
            self._bar.update(0)

    def tick(self, progress: Any) -> None:
        """The runner's periodic report (`executive.runner.Progress`): the active node and strategy."""
        self.active, self.strategy = progress.active, progress.strategy or self.strategy
        if self._bar is None:
            self.say(f"  t = {progress.t_s:7.2f} / {self.max_time_s:g} s  {self._status()}")

    def _status(self) -> str:
        strategy = f"  strategy {self.strategy}" if self.strategy else ""
        return f"{self.realtime_factor():.1f}x real time  {self.active}{strategy}"

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _event_text(event: dict[str, Any]) -> str:
    """A live line for an event: decisions, fallbacks with their cause, verdicts and failures."""
    kind = event.get("kind")
    if kind == "strategy_attempt" and event.get("after"):
        return (f"fallback: {event['node']} tries {event.get('strategy')} (attempt {event.get('attempt')}) "
                f"after {event['after']}")
    if kind == "strategy_decision":
        return "decision: " + describe_event(event)
    return describe_event(event)


def final_line(report: dict[str, Any]) -> str:
    """`FAILURE (all ranked strategies failed: saw; saw: abort: force ...)`: a run's status and reason,
    with the cause of the last failed attempt when the reason does not already say it."""
    reason = report.get("reason") or ""
    failed = [a for a in report.get("attempts", []) if a.get("status") != "SUCCESS" and a.get("reason")]
    if report.get("status") != "SUCCESS" and failed and failed[-1]["reason"] not in reason:
        last = failed[-1]
        reason = f"{reason}; " if reason else ""
        reason += f"{last['strategy']} {last['status']}: {last['reason']}"
    return f"{report['status']}" + (f" ({reason})" if reason else "")


@dataclass
class ItemProgress:
    """Progress over `total` items with the time left: a bar on a terminal, else a line per item
    ending in `[3/12, 1:05 left]`."""

    total: int
    what: str = ""
    stream: TextIO = field(default_factory=lambda: sys.stderr)
    terminal: bool | None = None
    done: int = 0

    def __post_init__(self) -> None:
        if self.terminal is None:
            self.terminal = _is_terminal(self.stream)
        self._start = time.perf_counter()
        self._bar = (tqdm(total=self.total, desc=self.what, file=self.stream, dynamic_ncols=True, leave=False)
                     if self.terminal else None)

    def left_s(self) -> float | None:
        """The time left, from the mean time per item so far (None before the first item)."""
        if not self.done:
            return None
        return (time.perf_counter() - self._start) / self.done * (self.total - self.done)

    def step(self, line: str = "") -> None:
        """One item done; `line` says what it was."""
        self.done += 1
        if self._bar is not None:
            if line:
                self._bar.write(line, file=self.stream)
            self._bar.update(1)
            return
        left = self.left_s()
        when = "done" if self.done >= self.total else f"{_clock(left or 0.0)} left"
        print(f"{line}  [{self.done}/{self.total}, {when}]".lstrip(), file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


__all__ = ["ItemProgress", "RunProgress", "detection_text", "final_line"]
