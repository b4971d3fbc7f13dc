"""Loading pauses Python's cycle collector and hands what it made to the collector's oldest
generation: nothing stays frozen, garbage cycles are still collected, objects frozen by someone else
stay frozen, and a collector that was off stays off."""

from __future__ import annotations

import gc
import weakref
from pathlib import Path

from executive.loader import load_tree

ROOT = Path(__file__).resolve().parents[2]
TREE = ROOT / "trees" / "reach.yaml"


class _Cycle:
    """A test double: an object in a reference cycle, observed through a weak reference."""

    def __init__(self) -> None:
        self.me = self


def test_loading_leaves_nothing_frozen_and_cycles_collectable():
    gc.collect()
    assert gc.get_freeze_count() == 0
    cycle = _Cycle()
    alive = weakref.ref(cycle)
    del cycle  # garbage made just before the loading: it joins the oldest generation
    doc = load_tree(TREE)
    assert doc.root is not None
    assert gc.get_freeze_count() == 0
    assert gc.isenabled()
    assert alive() is not None  # not collected yet: no pass ran at the end of the loading
    gc.collect()
    assert alive() is None


def test_objects_frozen_before_stay_frozen():
    gc.collect()
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        assert frozen > 0
        load_tree(TREE)
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


def test_a_collector_turned_off_stays_off():
    gc.disable()
    try:
        load_tree(TREE)
        assert not gc.isenabled()
        assert gc.get_freeze_count() == 0
    finally:
        gc.enable()
