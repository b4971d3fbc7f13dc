"""Loading pauses Python's cycle collector: a collector that was off stays off, one that was on is
on again, and the reference cycles each loading leaves are collected as loading goes (a loop of
loads does not pile them up)."""

from __future__ import annotations

import gc
from pathlib import Path

from executive.loader import load_tree

ROOT = Path(__file__).resolve().parents[2]
TREE = ROOT / "trees" / "cutting.yaml"


def _garbage_of_one_loading() -> int:
    """The objects in reference cycles that one loading leaves, found with the collector off."""
    gc.collect()
    gc.disable()
    try:
        load_tree(TREE)
        assert not gc.isenabled()
        return gc.collect()
    finally:
        gc.enable()


def test_loading_in_a_loop_leaves_no_garbage_behind():
    one = _garbage_of_one_loading()
    assert one > 0  # loading does leave cycles: the check below can fail
    for _ in range(10):
        load_tree(TREE)
    assert gc.isenabled()
    assert gc.get_freeze_count() == 0
    assert gc.collect() <= one
