"""Clocks a run can tick on: the robot backend (simulated time) or a manual clock for dry runs and tests.

Anything with `now_s()` and `advance(duration_s)` works; a `RobotBackend` is one (advancing it runs the
controller and physics for that long).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable


@runtime_checkable
class RunClock(Protocol):
    def now_s(self) -> float: ...

    def advance(self, duration_s: float) -> None: ...


class ManualClock:
    """A clock that moves only when told to; time is kept as integer microseconds to avoid drift."""

    def __init__(self, start_s: float = 0.0) -> None:
        self._now_us = round(start_s * 1e6)

    def now_s(self) -> float:
        return self._now_us * 1e-6

    def advance(self, duration_s: float) -> None:
        if duration_s < 0:
            raise ValueError(f"cannot advance a clock backwards ({duration_s} s)")
        self._now_us += round(duration_s * 1e6)
