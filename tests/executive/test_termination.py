"""Ctrl-C / SIGTERM stop a run even when a library turns the signal's exception into an error of its own."""

from __future__ import annotations

import signal

import pytest

from executive import termination
from executive.builder import build_tree
from executive.clock import ManualClock
from executive.loader import load_tree
from executive.runner import Runner


class SwallowingClock(ManualClock):
    """Test double: the signal lands inside a call that reports it as its own error (as ctypes does)."""

    def __init__(self, signum: int) -> None:
        super().__init__()
        self.signum = signum

    def advance(self, dt_s: float) -> None:
        try:
            signal.raise_signal(self.signum)
        except BaseException as exc:  # noqa: BLE001
            raise ValueError(f"argument 1: {type(exc).__name__}") from exc


@pytest.mark.parametrize("signum, stop", [(signal.SIGTERM, termination.Terminated),
                                          (signal.SIGINT, KeyboardInterrupt)])
def test_a_swallowed_signal_still_stops_the_run(tmp_path, signum, stop):
    (tmp_path / "tree.yaml").write_text("name: t\nroot: {wait: 10}\n")
    clock = SwallowingClock(signum)
    built = build_tree(load_tree(str(tmp_path / "tree.yaml")), clock=clock)
    with termination.stop_on_signals(), pytest.raises(stop):
        Runner(built, clock, max_time_s=5.0).run()


def test_without_a_signal_an_error_is_reported_as_before(tmp_path):
    class FailingClock(ManualClock):
        def advance(self, dt_s: float) -> None:
            raise ValueError("a real error")

    (tmp_path / "tree.yaml").write_text("name: t\nroot: {wait: 10}\n")
    clock = FailingClock()
    built = build_tree(load_tree(str(tmp_path / "tree.yaml")), clock=clock)
    with termination.stop_on_signals():
        result = Runner(built, clock, max_time_s=5.0).run()
    assert result.status == "ERROR" and "a real error" in result.reason
