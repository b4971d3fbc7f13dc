"""Example: a timeout on the run clock halts a slow child; a wait measures run time too."""

import time
from pathlib import Path

import fake_skills  # noqa: F401

from executive.testing import Harness

TREE = Path(__file__).with_name("timeout.yaml")


def test_timeout_fires_after_half_a_second_of_run_time():
    h = Harness(TREE)  # 50 Hz: one tick = 0.02 s of run time
    wall_start = time.perf_counter()
    h.tick(25)  # t = 0 .. 0.48 s
    h.assert_status("timeout", "RUNNING")
    h.tick()  # t = 0.5 s: limit reached
    h.assert_status("timeout", "FAILURE")
    h.assert_status("timeout/fake_cut", "INVALID")
    h.assert_event("timeout", reason="timed out after 0.500 s (limit 0.5 s)")
    h.assert_status("sequence/wait", "RUNNING")
    h.tick(4)
    h.assert_status("sequence/wait", "RUNNING")
    h.tick()  # the wait started at 0.5 s and ends at 0.6 s
    h.assert_status("", "SUCCESS")
    assert h.clock.now_s() > 0.6 and time.perf_counter() - wall_start < 60  # run time, not wall time


def test_advancing_the_clock_without_ticking():
    h = Harness(TREE)
    h.tick()
    h.advance(1.0)
    h.tick()
    h.assert_status("timeout", "FAILURE")
