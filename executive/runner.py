"""The tick loop: tick the tree, record the trace, advance the clock, until the root finishes.

The runner knows only a clock (`now_s()`, `advance(duration_s)`): the robot backend in simulation or
on hardware (advancing runs the 1 kHz control loop), or a `ManualClock`. The tree rate (default
100 Hz) is independent of the control rate. Time is the clock's, never wall time (wall time is only
measured for the report).
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from py_trees.common import Status

from executive import termination
from executive.builder import BuiltTree
from executive.trace import TraceRecorder


@dataclass
class RunResult:
    status: str
    """SUCCESS / FAILURE (root finished), TIMEOUT (max_time_s reached, tree halted), ERROR (exception)."""
    sim_time_s: float
    wall_time_s: float
    ticks: int
    reason: str = ""
    error: str | None = None


@dataclass
class Progress:
    t_s: float
    active: str
    strategy: str | None


class Runner:
    """Runs a built tree on a clock at `tick_hz`, writing one trace entry per tick to `trace_sink`."""

    def __init__(
        self,
        built: BuiltTree,
        clock: Any,
        *,
        tick_hz: float | None = None,
        max_time_s: float | None = None,
        trace_sink: Callable[[dict[str, Any]], None] | None = None,
        progress: Callable[[Progress], None] | None = None,
        progress_every_s: float = 1.0,
    ) -> None:
        self.built, self.clock = built, clock
        self.tick_hz = float(tick_hz or built.doc.tick_hz)
        if self.tick_hz <= 0:
            raise ValueError(f"tick_hz must be positive, got {self.tick_hz}")
        self.max_time_s = float(max_time_s if max_time_s is not None else built.doc.max_time_s)
        self.trace_sink, self.progress, self.progress_every_s = trace_sink, progress, progress_every_s
        self.recorder = TraceRecorder(built)

    def _emit(self, tick: int) -> dict[str, Any]:
        entry = self.recorder.record(tick, self.clock.now_s())
        if self.trace_sink is not None:
            self.trace_sink(entry)
        return entry

    def _halt(self, cause: str) -> None:
        """Halt the whole tree; halted leaves record `cause`."""
        events = self.built.events
        events.halt_cause = cause
        try:
            self.built.root.stop(Status.INVALID)
        finally:
            events.halt_cause = ""

    def active_node(self) -> str:
        tip = self.built.root.tip()
        return "-" if tip is None else getattr(tip, "path", tip.name)

    def run(self) -> RunResult:
        root, clock = self.built.root, self.clock
        dt_s = 1.0 / self.tick_hz
        start_s, wall_start = clock.now_s(), time.perf_counter()
        next_progress = wall_start
        tick, reason, status = 0, "", "RUNNING"
        try:
            while True:
                root.tick_once()
                tick += 1
                entry = self._emit(tick)
                for event in entry.get("events", ()):
                    if event.get("reason"):
                        reason = str(event["reason"])
                if root.status in (Status.SUCCESS, Status.FAILURE):
                    status = root.status.name
                    break
                remaining = self.max_time_s - (clock.now_s() - start_s)
                # the run limit holds in simulated time whatever the tick rate: never step past it
                clock.advance(dt_s if remaining >= dt_s - 1e-9 else max(remaining, 0.0))
                if self.progress is not None and time.perf_counter() >= next_progress:
                    next_progress = time.perf_counter() + self.progress_every_s
                    self.progress(
                        Progress(clock.now_s() - start_s, self.active_node(), self.built.active_strategy())
                    )
                if clock.now_s() - start_s >= self.max_time_s - 1e-9:
                    status, reason = "TIMEOUT", f"max_time_s = {self.max_time_s:g} s of run time reached"
                    self._halt(reason)
                    self._emit(tick)
                    break
        except Exception as exc:  # noqa: BLE001 (a run reports the error instead of losing the output)
            try:
                self._halt(f"the run stopped on {type(exc).__name__}")
            except Exception:  # noqa: BLE001
                pass
            termination.raise_if_requested(exc)  # a signal that a library turned into an error: stop
            return RunResult(
                "ERROR",
                clock.now_s() - start_s,
                time.perf_counter() - wall_start,
                tick,
                f"{type(exc).__name__}: {exc}",
                traceback.format_exc(),
            )
        if status == "SUCCESS":
            reason = ""
        return RunResult(status, clock.now_s() - start_s, time.perf_counter() - wall_start, tick, reason)
