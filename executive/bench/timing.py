"""The timer the benchmarks share: best mean time per call, so that load on the machine inflates no number."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_time(fn: Callable[[], object], *, number: int = 1, repeat: int = 5) -> float:
    """Best mean seconds per call over `repeat` runs of `number` calls."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def best_times(*fns: Callable[[], object], number: int | tuple[int, ...] = 1, repeat: int = 5) -> list[float]:
    """`best_time` of each of `fns` with their runs interleaved (first, second, ..., first, ...), so
    that a change of the machine's load during the measurement reaches all of them alike and their
    ratios stay fair; `number` is the calls per run, one value for all or one per function."""
    numbers = (number,) * len(fns) if isinstance(number, int) else tuple(number)
    if len(numbers) != len(fns):
        raise ValueError(f"give one number of calls per function: {len(fns)} functions, "
                         f"{len(numbers)} numbers")
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for k, (fn, n) in enumerate(zip(fns, numbers, strict=True)):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            best[k] = min(best[k], (time.perf_counter() - t0) / n)
    return best
