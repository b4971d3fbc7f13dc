"""One complete run of a tree on a backend: build, tick to the end, and write the output folder.

`execute` is what `hybridtree run` and `hybridtree compare` call (through `execute_on_session`) after
opening a simulation session; any backend with a `RobotBackend` interface (simulated or real) plugs in
unchanged.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from executive.builder import build_tree
from executive.loader import TreeDoc
from executive.metrics import compute_metrics
from executive.output import RunFolder
from executive.plots import write_plots
from executive.runner import Progress, Runner
from executive.trace import to_json
from skills.protocol import ACTION_KEY

TASK_ARRAYS_KEY = "arrays"
"""A ground-truth entry holding arrays (e.g. a task model's cell grid or contact log): written to the run
folder as task_arrays.npz instead of report.json."""


def model_loader() -> Callable[[str], Any]:
    """Loads trained models by name ("cutting/slice") from the model store."""
    from skills.model_store import model_store

    return model_store().load


MARKED_EVENTS = ("strategy_decision", "strategy_attempt", "strategy_result", "monitor", "fsm_transition")
"""Trace events marked on the run's plots."""


def event_label(event: dict[str, Any]) -> str:
    """A few words for a plot mark."""
    kind = event["kind"]
    if kind == "strategy_decision":
        return "ranked " + ", ".join(event.get("ranked", [])[:3])
    if kind == "strategy_attempt":
        return f"try {event.get('strategy')}"
    if kind == "strategy_result":
        return f"{event.get('strategy')} {event.get('status')}"
    if kind == "monitor":
        return f"{event.get('verdict')}: {event.get('condition')}"
    return f"-> {event.get('to')}"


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
    observers: Sequence[Callable[[dict[str, Any]], None]] = (),
) -> dict[str, Any]:
    """Run `doc` on `robot` (clock = robot unless given) and return report.json's content.

    With `out_dir`, writes report.json, trace.jsonl, timeseries.npz and PNG plots atomically.
    observers: called with every tick's trace entry (e.g. a video recorder); they must not change the run.
    """
    clock = clock if clock is not None else robot
    wall_start = time.perf_counter()
    built = build_tree(doc, clock=clock, robot=robot, camera=camera, models=model_loader())
    folder = RunFolder(out_dir) if out_dir else None
    try:
        marks: list[tuple[float, str]] = []
        sinks = [*([folder.trace_writer()] if folder else []), *observers,
                 lambda entry: marks.extend((entry["t"], event_label(e)) for e in entry.get("events", ())
                                            if e["kind"] in MARKED_EVENTS)]
        sink = (lambda entry: [f(entry) for f in sinks]) if sinks else None
        result = Runner(
            built, clock, tick_hz=tick_hz, max_time_s=max_time_s, trace_sink=sink, progress=progress
        ).run()
        timeseries = robot.timeseries() if robot is not None and hasattr(robot, "timeseries") else {}
        metrics = compute_metrics(timeseries)
        truth = dict(ground_truth()) if ground_truth is not None else {}
        arrays = truth.pop(TASK_ARRAYS_KEY, None)
        metrics["task"] = to_json(truth)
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
        action = built.blackboard.get(ACTION_KEY)
        if action is not None:  # a skill held its action under the comparison's paper protocol
            report["action"] = to_json(action)
        warnings = contradictions(report)
        if warnings:
            report["warnings"] = warnings
        if folder is not None:
            if timeseries:
                folder.write_timeseries(timeseries)
                run = (doc.name, doc.object_name, report["mode"], f"seed {seed}")
                title = " ".join(str(v) for v in run if v)
                report["plots"] = write_plots(timeseries, folder.tmp, title=title, events=marks)
            if arrays:
                folder.write_arrays("task_arrays.npz", arrays)
            folder.write_json("report.json", report)
            folder.commit()
        return report
    finally:
        if folder is not None and not folder.committed:
            folder.discard()


def task_contradictions(report: dict[str, Any]) -> list[str]:
    """What the registered tasks' simulator records say against the run's status (one sentence per
    task whose record contradicts it; `Task.contradiction`)."""
    from skills.tasks import registered_tasks

    found = (task.contradiction(report) for task in registered_tasks().values() if task.contradiction)
    return [text for text in found if text]


def contradictions(report: dict[str, Any]) -> list[str]:
    """The contradictions of a SUCCESS (the tree says done, the simulator's record says otherwise), for
    the report's `warnings`; empty when the run did not succeed or there is no record."""
    if report.get("status") != "SUCCESS" or not report.get("metrics", {}).get("task"):
        return []
    return task_contradictions(report)


def execute_on_session(doc: TreeDoc, session: Any, video: Any = None, rerun: str | None = None,
                       **options: Any) -> dict[str, Any]:
    """`execute` on a simulation session's robot, camera and ground truth; the session is closed after.
    video: `executive.video.VideoOptions` to film the run; rerun: a Rerun recording's path (.rrd);
    `options` are execute's other keyword arguments (out_dir, mode, seed, ...)."""
    recorders: list[Any] = []
    done = False
    try:
        mode = options.get("mode") or doc.controller.get("mode")
        title = " ".join(f"{doc.name} {doc.object_name or ''} {mode}".split())
        if video is not None:
            from executive.video import VideoRecorder

            recorders.append(VideoRecorder(session, video, title=title))
        if rerun is not None:
            from executive.rerun_recording import RerunRecording

            recorders.append(RerunRecording(session, rerun, title=title))
        options["observers"] = [*options.get("observers", ()), *recorders]
        report = execute(
            doc,
            robot=session.robot,
            camera=getattr(session, "camera", None),
            ground_truth=getattr(session, "ground_truth", None),
            **options,
        )
        done = True
        return report
    finally:
        for recorder in recorders:
            recorder.close(keep=done)
        session.close()
