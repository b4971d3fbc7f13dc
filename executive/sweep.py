"""Where the runs of a comparison execute: in this process, in worker processes, or on a Ray cluster.

Every run is a `RunJob`: the tree file, object, mode and seed, where its folder goes, and the run
options. A job loads its own copy of the tree (parsed conditions may keep state between ticks) and
runs on a fresh simulation session, so where it runs cannot change its result: a run depends only on
its job (the simulation is deterministic given its seed).

- `SequentialExecutor`: one run after the other in this process.
- `ProcessExecutor(workers)`: worker processes on this machine (started fresh, not forked, so no
  renderer or thread state is inherited); each writes its run folder directly.
- `RayExecutor(address)`: tasks on a Ray cluster (`pip install -e '.[ray]'`); a task runs into a
  folder on its worker and sends the folder's files back, so workers need no shared file system,
  only the project installed.
Results come back as (job index, report) in completion order; the comparison sorts them.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from skills.tasks import TASKS, TaskEntry

__all__ = ["ProcessExecutor", "RayExecutor", "RunJob", "SequentialExecutor", "make_executor", "run_job"]

RunFunction = Callable[..., dict[str, Any]]


@dataclass(frozen=True)
class RunJob:
    """One run of a comparison (see the module doc)."""

    tree: str
    object_name: str | None
    mode: str
    seed: int
    out_dir: str
    max_time_s: float | None = None
    tick_hz: float | None = None
    fallback: bool = False
    video: Any = None
    """`executive.video.VideoOptions` to record the run (RUN/video.mp4), or None."""
    params: tuple[tuple[str, Any], ...] = ()
    """Run parameters merged over the tree's `params` (e.g. the comparison protocol)."""
    tasks: tuple[TaskEntry, ...] = field(default_factory=lambda: tuple(TASKS))
    """The task registry when the job was made (tasks registered at run time reach the workers)."""
    sys_path: tuple[str, ...] = field(default_factory=lambda: tuple(sys.path))


def run_job(job: RunJob, run: RunFunction | None = None) -> dict[str, Any]:
    """Load the job's tree afresh and run it; returns the run's report."""
    from executive.compare import simulate
    from executive.loader import load_tree

    doc = load_tree(job.tree, job.object_name)
    doc.max_strategy_attempts = None if job.fallback else 1
    doc.params.update(dict(job.params))
    extra = {"video": job.video} if job.video is not None else {}
    return (run or simulate)(doc, job.mode, job.seed, job.out_dir, max_time_s=job.max_time_s,
                             tick_hz=job.tick_hz, **extra)


def _adopt(job: RunJob) -> None:
    """Give a fresh worker the submitting process's import path and task registry."""
    from skills.tasks import register_task

    for entry in job.sys_path:
        if entry not in sys.path:
            sys.path.append(entry)
    known = {e.name for e in TASKS}
    for entry in job.tasks:
        if entry.name not in known:
            register_task(entry)


def _worker_run(job: RunJob, run: RunFunction | None) -> dict[str, Any]:
    _adopt(job)
    return run_job(job, run)


class SequentialExecutor:
    """Runs the jobs one after the other in this process."""

    workers = 1

    def __init__(self, run: RunFunction | None = None) -> None:
        self.run = run

    def results(self, jobs: Sequence[RunJob]) -> Iterator[tuple[int, dict[str, Any]]]:
        for index, job in enumerate(jobs):
            yield index, run_job(job, self.run)


class ProcessExecutor:
    """Runs the jobs in `workers` fresh worker processes on this machine."""

    def __init__(self, workers: int, run: RunFunction | None = None) -> None:
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.workers = workers
        self.run = run

    def results(self, jobs: Sequence[RunJob]) -> Iterator[tuple[int, dict[str, Any]]]:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(self.workers, len(jobs)), mp_context=context) as pool:
            futures = {pool.submit(_worker_run, job, self.run): index for index, job in enumerate(jobs)}
            try:
                for future in as_completed(futures):
                    yield futures[future], future.result()
            except BaseException:
                for future in futures:
                    future.cancel()
                raise


def _ray_task(job: RunJob) -> tuple[dict[str, Any], dict[str, bytes]]:
    """A run on a Ray worker: into a local folder, whose files come back with the report."""
    _adopt(job)
    with tempfile.TemporaryDirectory(prefix="hybridtree-run-") as tmp:
        out = os.path.join(tmp, "run")
        report = run_job(RunJob(**{**job.__dict__, "out_dir": out}))
        files = {str(p.relative_to(out)): p.read_bytes() for p in Path(out).rglob("*") if p.is_file()}
    return report, files


class RayExecutor:
    """Runs the jobs as tasks on a Ray cluster (`address`: "auto", "ray://HOST:PORT", or None for a
    local instance started for the comparison)."""

    def __init__(self, address: str | None = None) -> None:
        try:
            import ray
        except ImportError as exc:
            raise RuntimeError("--ray needs the Ray package: pip install -e '.[ray]'") from exc
        self.ray = ray
        self.address = address
        self.workers = None

    def results(self, jobs: Sequence[RunJob]) -> Iterator[tuple[int, dict[str, Any]]]:
        ray = self.ray
        started = not ray.is_initialized()
        if started:
            ray.init(address=self.address, include_dashboard=False, log_to_driver=False)
        try:
            remote = ray.remote(_ray_task)
            pending = {remote.remote(job): index for index, job in enumerate(jobs)}
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                index = pending.pop(done[0])
                report, files = ray.get(done[0])
                for name, data in files.items():
                    path = Path(jobs[index].out_dir) / name
                    path.parent.mkdir(parents=True, exist_ok=True)
                    path.write_bytes(data)
                yield index, report
        finally:
            if started:
                ray.shutdown()


def make_executor(workers: int | None = None, ray_address: str | None = None, use_ray: bool = False,
                  run: RunFunction | None = None):
    """The executor for `compare --workers N` / `--ray [ADDRESS]` (workers None: one per core)."""
    if use_ray:
        return RayExecutor(ray_address)
    count = (os.cpu_count() or 1) if workers is None else workers
    return SequentialExecutor(run) if count == 1 else ProcessExecutor(count, run)
