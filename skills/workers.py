"""Independent calls run in worker processes, their results returned in the order of the calls.

Training commands fit many small models (the groups and their leave-one-out folds) that do not
depend on each other; `ordered_results` runs them on `workers` processes and yields each result in
call order, so what a command prints and writes does not depend on the number of workers. Every
call computes exactly what it computes in this process (the same code on the same data, BLAS on one
thread), so the results are the same to the bit.

The workers are forked where the platform can (Linux): they start in milliseconds with the modules
and the data already loaded (a fresh interpreter takes seconds to import numpy, scipy and numba);
nothing but the fits runs before them, so they inherit no renderer or simulation state.
SIGINT and SIGTERM stop the command in the parent, which then ends the workers (they ignore SIGINT
themselves and never write files).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any

Call = tuple[Callable[..., Any], tuple]
"""A module-level function (so a worker can import it) and its arguments."""


def core_count() -> int:
    """Cores this process may run on (the default number of workers)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - platforms without sched_getaffinity
        return max(1, os.cpu_count() or 1)


def workers_option(text: str) -> int:
    """argparse type of `--workers N`: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"--workers must be a whole number of at least 1, got '{text}' "
                                         f"(hint: 1 fits everything in this process)")
    return value


def ordered_results(calls: Sequence[Call], workers: int) -> Iterator[Any]:
    """The result of each call, in call order, computed on `workers` processes (1: in this one)."""
    if workers <= 1 or len(calls) <= 1:
        for function, args in calls:
            yield function(*args)
        return
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    pool = context.Pool(min(workers, len(calls)), initializer=_start_worker)
    try:
        yield from pool.imap(_call, calls, chunksize=1)
        pool.close()
    finally:
        pool.terminate()  # after close(): the workers have finished; otherwise they are stopped
        pool.join()


def _start_worker() -> None:
    """A worker leaves Ctrl-C to the parent (which ends it) and runs BLAS on one thread."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return
    threadpool_limits(limits=1)


def _call(call: Call) -> Any:
    function, args = call
    return function(*args)
