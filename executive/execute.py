"""One complete run of a tree on a backend: build, tick to the end, and write the output folder.

`execute` is what `hybridtree run` and `hybridtree compare` call (through `execute_on_session`) after
opening a simulation session; any backend with a `RobotBackend` interface (simulated or real) plugs in
unchanged.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from executive.builder import build_tree
from executive.loader import TreeDoc
from executive.metrics import compute_metrics
from executive.output import RunFolder
from executive.plots import write_plots
from executive.runner import Progress, Runner
from executive.trace import to_json


def model_loader() -> Callable[[str], Any]:
    """Loads trained models by name ("cutting/slice") from the model store."""
    from skills.model_store import model_store

    return model_store().load


def execute(
    doc: TreeDoc,
    *,
    robot: Any,
    clock: Any = None,
    camera: Any = None,
    out_dir: str | None = None,
    mode: str | None = None,
    seed: int = 0,
    max_time_s: float | None = None,
    tick_hz: float | None = None,
    ground_truth: Callable[[], dict[str, Any]] | None = None,
    progress: Callable[[Progress], None] | None = None,
) -> dict[str, Any]:
    """Run `doc` on `robot` (clock = robot unless given) and return report.json's content.

    With `out_dir`, writes report.json, trace.jsonl, timeseries.npz and PNG plots atomically.
    """
    clock = clock if clock is not None else robot
    wall_start = time.perf_counter()
    built = build_tree(doc, clock=clock, robot=robot, camera=camera, models=model_loader())
    folder = RunFolder(out_dir) if out_dir else None
    try:
        sink = folder.trace_writer() if folder else None
        result = Runner(
            built, clock, tick_hz=tick_hz, max_time_s=max_time_s, trace_sink=sink, progress=progress
        ).run()
        timeseries = robot.timeseries() if robot is not None and hasattr(robot, "timeseries") else {}
        metrics = compute_metrics(timeseries)
        metrics["task"] = to_json(ground_truth()) if ground_truth is not None else {}
        attempts = built.attempts()
        strategy = next((a["strategy"] for a in reversed(attempts) if a["status"] == "SUCCESS"), None)
        if strategy is None and attempts:
            strategy = attempts[-1]["strategy"]
        report = {
            "tree": doc.file,
            "object": doc.object_name,
            "mode": mode or doc.controller.get("mode"),
            "seed": seed,
            "status": result.status,
            "reason": result.reason,
            "strategy": strategy,
            "attempts": [
                {
                    "strategy": a["strategy"],
                    "status": a["status"],
                    "reason": a["reason"],
                    "selector": a["selector"],
                }
                for a in attempts
            ],
            "sim_time_s": round(result.sim_time_s, 6),
            "wall_time_s": round(time.perf_counter() - wall_start, 3),
            "ticks": result.ticks,
            "tick_hz": float(tick_hz or doc.tick_hz),
            "metrics": metrics,
        }
        if result.error:
            report["error"] = result.error
        warnings = contradictions(report)
        if warnings:
            report["warnings"] = warnings
        if folder is not None:
            if timeseries:
                folder.write_timeseries(timeseries)
                report["plots"] = write_plots(timeseries, folder.tmp)
            folder.write_json("report.json", report)
            folder.commit()
        return report
    finally:
        if folder is not None and not folder.committed:
            folder.discard()


def contradictions(report: dict[str, Any]) -> list[str]:
    """Sentences of the registered tasks whose simulator record contradicts a SUCCESS of the tree (the
    object is not cut); empty when none does, the run did not succeed, or there is no record."""
    if report.get("status") != "SUCCESS" or not report.get("metrics", {}).get("task"):
        return []
    from skills.tasks import registered_tasks

    found = (task.contradiction(report) for task in registered_tasks().values() if task.contradiction)
    return [text for text in found if text]


def execute_on_session(doc: TreeDoc, session: Any, **options: Any) -> dict[str, Any]:
    """`execute` on a simulation session's robot, camera and ground truth; the session is closed after.
    `options` are execute's other keyword arguments (out_dir, mode, seed, ...)."""
    try:
        return execute(
            doc,
            robot=session.robot,
            camera=getattr(session, "camera", None),
            ground_truth=getattr(session, "ground_truth", None),
            **options,
        )
    finally:
        session.close()
