"""A few signal trials (the full 20 + 20 + 5 run: `python -m tests.fuzz.signals`)."""

from __future__ import annotations

import pytest

from tests.fuzz.signals import trials


@pytest.mark.slow
def test_signals_leave_the_previous_or_a_complete_new_output_and_no_temporaries():
    found = trials(term=2, interrupt=2, kill=1, seed=1, log=lambda line: None)
    assert not found.problems, found.problems
    assert sum(sum(v.values()) for v in found.results.values()) == 5
