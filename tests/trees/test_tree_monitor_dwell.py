"""Example: a stateful condition (cut_through's dwell timer) starts afresh whenever its monitor starts,
so a second run of the same loaded tree, or a retried strategy, never inherits an earlier run's state."""

from pathlib import Path

import fake_skills  # noqa: F401
import numpy as np

from executive.loader import load_tree
from executive.testing import Harness

TREE = Path(__file__).with_name("monitor_dwell.yaml")
BOARD = {"centre_m": [0.5, 0.0, 0.02]}


def _on_board(h: Harness) -> None:
    h.robot.tool_position_m = np.array([0.5, 0.0, 0.02])
    h.robot.set_force([0.0, 0.0, 10.0])


def _ticks_until_success(h: Harness) -> int:
    for n in range(1, 100):
        if h.tick().name == "SUCCESS":
            return n
    raise AssertionError("the monitor never succeeded")


def test_dwell_is_counted_afresh_in_every_run_of_the_same_document():
    doc = load_tree(TREE)
    counts = []
    for _ in range(2):
        h = Harness(doc)
        h.set("target", BOARD)
        h.tick(3)  # blade above the board: nothing holds yet
        h.assert_status("cut", "RUNNING")
        _on_board(h)
        counts.append(_ticks_until_success(h))
        h.assert_event("monitor", verdict="succeed")
    # 0.05 s of dwell at 100 Hz: the first tick on the board starts the timer, the sixth passes it
    assert counts == [6, 6]
