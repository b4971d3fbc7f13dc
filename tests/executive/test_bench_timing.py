"""The benchmarks' timer: interleaved runs, one best time per function."""

import pytest

from executive.bench.timing import best_times


def test_best_times_interleaves_the_runs_and_counts_the_calls():
    calls = []
    times = best_times(lambda: calls.append("a"), lambda: calls.append("b"), number=(2, 1), repeat=3)
    assert calls == ["a", "a", "b"] * 3
    assert len(times) == 2 and all(t >= 0.0 for t in times)


def test_best_times_wants_one_number_per_function():
    with pytest.raises(ValueError, match="one number of calls per function: 2 functions, 3 numbers"):
        best_times(lambda: None, lambda: None, number=(1, 2, 3))
