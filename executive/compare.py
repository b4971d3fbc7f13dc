"""Controller comparison: one tree run for every object x controller mode (x seed), side by side.

This is the paper 000 Sec. 4.2 experiment as a command: the same task under high (HIC), adaptive
(AIC) and low (LIC) impedance, compared by interaction force, joint torques, weighted power and
energy, torque variation rate and angular acceleration. Every run goes through the same path as
`hybridtree run` (`executive.execute.execute` on a fresh simulation session), in this process and
one after another: sessions share nothing, so a run in-process is as isolated as a run in a
subprocess, and the numbers match a `hybridtree run` of the same tree, object, mode and seed.

Output folder (written into a temporary sibling and moved into place only when complete):

    DIR/<object>/<mode>/            one run folder (report.json, trace.jsonl, timeseries.npz, PNGs);
                                    with several seeds, DIR/<object>/<mode>/seed<k>/; for a tree run
                                    without objects the <object> level is left out
    DIR/comparison.md               the table and the relative changes against the baseline mode
    DIR/comparison.json             the same numbers, machine-readable
    DIR/plots/fig*.png              figures in the style of paper 000 Figs. 6-10

`protocol` (`executive.protocol`): `tree` measures every run as its tree ends it; `paper` runs every
mode through the same held action and measures all modes of one object and seed over one common
window, with the phases before and after the goal and the sensitivity to the window's length.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from executive.errors import Location, Problem, ValidationError
from executive.execute import task_contradictions
from executive.loader import TreeDoc, controller_modes, load_tree, mode_problems
from executive.metrics import JOINT_POWER_WEIGHTS, overall_rms
from executive.output import RunFolder
from executive.protocol import PHASE_METRICS, PROTOCOLS, TREE, paper_windows, run_params, sensitivity_holds
from skills.tasks import registered_tasks

COMPARED_METRICS: tuple[tuple[str, str], ...] = (
    ("force_mean_N", "force mean [N]"),
    ("force_max_N", "force max [N]"),
    ("energy_J", "energy [J]"),
    ("torque_rms_Nm", "torque RMS [N m]"),
    ("torque_rate_rms_Nm_s", "torque rate RMS [N m/s]"),
    ("joint_acc_rms", "joint acc RMS [rad/s^2]"),
)
"""Metrics in the table and in the relative changes: (key in a cell's metrics, column title).
torque_rms_Nm is the RMS over all joints of the report's per-joint values."""


def task_columns() -> tuple[str, ...]:
    """Task metrics (report metrics.task) shown in the table when any run reports them: every
    registered task's comparison columns, each once (two tasks may report the same metric)."""
    return tuple(dict.fromkeys(c for task in registered_tasks().values() for c in task.comparison_columns))


NO_OBJECT = "-"
"""Object name of the runs of a tree compared without objects."""


class ComparisonError(ValueError):
    """A comparison request that cannot run (bad modes, objects, seeds or baseline); nothing was run."""


@dataclass
class ComparisonRequest:
    """What to compare. `objects` may be empty for a tree without objects."""

    tree: str
    modes: list[str]
    objects: list[str] = field(default_factory=list)
    seed: int = 0
    seeds: int = 1
    baseline: str | None = None
    max_time_s: float | None = None
    tick_hz: float | None = None
    fallback: bool = False
    """False: each run tries only the strategy its decision ranks first, so every mode is compared on
    the same strategy (a fallback would compare different skills); True: the tree's full ranking."""
    video: Any = None
    """`executive.video.VideoOptions` (its path unused): every run records RUN/video.mp4."""
    protocol: str = TREE
    """`executive.protocol`: tree (each run as its tree ends it) or paper (a common action window)."""

    @property
    def seed_list(self) -> list[int]:
        return [self.seed + k for k in range(self.seeds)]


# ---------------------------------------------------------------------------------------- checks
def _duplicates(values: list[str]) -> list[str]:
    return sorted({v for v in values if values.count(v) > 1})


def check_request(request: ComparisonRequest) -> str:
    """Raise ComparisonError if the request is malformed; returns the baseline mode."""
    if not request.modes:
        raise ComparisonError("no controller modes given (hint: --modes hic,aic,lic)")
    for what, values in (("mode", request.modes), ("object", request.objects)):
        twice = _duplicates(values)
        if twice:
            raise ComparisonError(f"{what} listed twice: {', '.join(twice)} (hint: name each once)")
    known = controller_modes()
    if known is not None:
        unknown = [m for m in request.modes if m not in known]
        if unknown:
            raise ComparisonError(
                f"unknown controller mode{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
                f"(known: {', '.join(known)})"
            )
    if request.protocol not in PROTOCOLS:
        raise ComparisonError(f"unknown protocol '{request.protocol}' (known: {', '.join(PROTOCOLS)})")
    if request.seeds < 1:
        raise ComparisonError(f"--seeds must be at least 1, got {request.seeds}")
    for name, value in (("max_time_s", request.max_time_s), ("tick_hz", request.tick_hz)):
        if value is not None and not value > 0:
            raise ComparisonError(f"{name} must be positive, got {value}")
    if request.tick_hz is not None and request.max_time_s is not None \
            and request.tick_hz * request.max_time_s < 1.0:
        raise ComparisonError(f"--tick-hz {request.tick_hz:g} does not tick even once in --max-time "
                              f"{request.max_time_s:g} s (hint: at least {1.0 / request.max_time_s:g} Hz)")
    baseline = request.baseline
    if baseline is None:
        baseline = "hic" if "hic" in request.modes else request.modes[0]
    if baseline not in request.modes:
        raise ComparisonError(
            f"baseline mode '{baseline}' is not among the compared modes {', '.join(request.modes)} "
            "(hint: add it to --modes or choose --baseline from them)"
        )
    return baseline


def load_documents(request: ComparisonRequest) -> dict[str, TreeDoc]:
    """Load and validate the tree once per object (before anything runs); raises ValidationError
    with every problem of every object, or for a tree without a scene. Each run loads its own copy
    again (`run_comparison`), so no state of one run's tree reaches the next."""
    names = request.objects or [None]
    docs: dict[str, TreeDoc] = {}
    problems: list[Problem] = []
    for name in names:
        try:
            doc = load_tree(request.tree, name)
        except ValidationError as exc:
            problems.extend(p for p in exc.problems if p not in problems)
            continue
        docs[doc.object_name or NO_OBJECT] = doc
    for doc in docs.values():
        for mode in request.modes:
            problems.extend(p for p in mode_problems(doc, mode, option="--modes") if p not in problems)
    if problems:
        raise ValidationError(problems)
    for doc in docs.values():
        if not doc.scene:
            raise ValidationError(
                [Problem(Location(doc.file), "the tree names no scene", "add `scene: NAME` at the top level")]
            )
    return docs


def run_folder_name(object_name: str, mode: str, seed: int, seeds: int) -> str:
    """Relative folder of one run inside the comparison folder (see module doc)."""
    parts = [] if object_name == NO_OBJECT else [object_name]
    parts.append(mode)
    if seeds > 1:
        parts.append(f"seed{seed}")
    return os.path.join(*parts)


# ---------------------------------------------------------------------------------------- running
def simulate(doc: TreeDoc, mode: str, seed: int, out_dir: str, *, max_time_s: float | None,
             tick_hz: float | None, video: Any = None) -> dict[str, Any]:
    """One run on a fresh simulation session, exactly as `hybridtree run` does it; returns the report.
    video: `executive.video.VideoOptions`; the video goes to OUT_DIR/video.mp4."""
    import dataclasses

    from executive.execute import execute_on_session
    from sim.session import open_session

    controller = dict(doc.controller)
    controller["mode"] = mode
    session = open_session(doc.scene, seed=seed, controller=controller, object_name=doc.scene_object,
                           object_values=doc.blackboard)
    if video is not None:
        video = dataclasses.replace(video, path=os.path.join(out_dir, "video.mp4"))
    return execute_on_session(
        doc, session, out_dir=out_dir, mode=mode, seed=seed, max_time_s=max_time_s, tick_hz=tick_hz,
        video=video,
    )


RunFunction = Callable[..., dict[str, Any]]


def run_comparison(
    request: ComparisonRequest,
    out_dir: str,
    *,
    run: RunFunction = simulate,
    progress: Callable[[str], None] | None = None,
    plots: bool = True,
    executor: Any = None,
) -> dict[str, Any]:
    """Validate everything, run every object x mode x seed, write the comparison folder; returns
    comparison.json's content. A bad request raises before any run and writes nothing.

    executor: where the runs execute (`executive.sweep`; default: one after the other here). Each
    run loads its own copy of the tree, so the result does not depend on where it ran."""
    from executive.sweep import RunJob, SequentialExecutor

    baseline = check_request(request)
    docs = load_documents(request)
    combos = [(obj, mode, seed) for obj in docs for mode in request.modes for seed in request.seed_list]
    executor = executor or SequentialExecutor(run)
    folder = RunFolder(out_dir)
    try:
        jobs = [
            RunJob(request.tree, None if obj == NO_OBJECT else obj, mode, seed,
                   folder.path(run_folder_name(obj, mode, seed, request.seeds)),
                   request.max_time_s, request.tick_hz, request.fallback, video=request.video,
                   params=run_params(request.protocol))
            for obj, mode, seed in combos
        ]
        entries: dict[int, dict[str, Any]] = {}
        for done, (index, report) in enumerate(executor.results(jobs), start=1):
            obj, mode, seed = combos[index]
            entries[index] = run_entry(obj, mode, seed, run_folder_name(obj, mode, seed, request.seeds),
                                       report)
            if progress is not None:
                reason = f" ({report['reason']})" if report.get("reason") else ""
                progress(
                    f"[{done}/{len(combos)}] {obj if obj != NO_OBJECT else docs[obj].name} {mode} "
                    f"seed {seed}: {report['status']}{reason}, {report['sim_time_s']:.2f} s simulated, "
                    f"{report['wall_time_s']:.1f} s wall"
                )
        runs = [entries[i] for i in range(len(combos))]
        protocol: dict[str, Any] = {"name": request.protocol}
        sensitivity = []
        if request.protocol != TREE:
            holds = sensitivity_holds(runs)
            windowed, notes = paper_windows(runs, folder.tmp, [None, *holds])
            runs = windowed[0]
            protocol["notes"] = notes
            protocol["hold_s"] = next((r["action"]["hold_s"] for r in runs if r.get("action")), None)
            for hold, entries_h in zip(holds, windowed[1:], strict=True):
                changes = summarise(request.tree, entries_h, request.modes, baseline)["relative_change"]
                sensitivity.append({
                    "hold_s": hold,
                    "window_s": _window_lengths(entries_h),
                    "changes": [{k: ch[k] for k in ("object", "mode", "baseline", "change_pct", "lower_in")}
                                for ch in changes],
                })
        comparison = summarise(request.tree, runs, request.modes, baseline)
        comparison["fallback"] = request.fallback
        comparison["protocol"] = protocol
        if request.protocol != TREE:
            comparison["windows"] = _window_lengths(runs)
            comparison["sensitivity"] = sensitivity
        if plots:
            from executive.comparison_plots import write_comparison_plots

            series = first_seed_timeseries(folder.tmp, runs, request.seed_list[0])
            comparison["plots"] = write_comparison_plots(
                series, os.path.join(folder.tmp, "plots"), modes=request.modes
            )
        else:
            comparison["plots"] = []
        folder.write_json("comparison.json", comparison)
        with open(folder.path("comparison.md"), "w", encoding="utf-8") as handle:
            handle.write(comparison_markdown(comparison))
        folder.commit()
        return comparison
    finally:
        if not folder.committed:
            folder.discard()


def _window_lengths(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per object and seed, the common window length and each mode's goal time (from its start)."""
    out: dict[tuple[str, int], dict[str, Any]] = {}
    for r in runs:
        window = r.get("window")
        if window is None:
            continue
        row = out.setdefault((r["object"], r["seed"]), {"object": r["object"], "seed": r["seed"],
                                                        "length_s": {}, "goal_s": {}, "clipped": []})
        row["length_s"][r["mode"]] = window["length_s"]
        row["goal_s"][r["mode"]] = window["goal_s"]
        if window["clipped"]:
            row["clipped"].append(r["mode"])
    return list(out.values())


def run_entry(obj: str, mode: str, seed: int, folder: str, report: dict[str, Any]) -> dict[str, Any]:
    """The part of one run's report that the comparison keeps."""
    return {
        "action": report.get("action"),
        "object": obj,
        "mode": mode,
        "seed": seed,
        "folder": folder,
        "status": report.get("status"),
        "reason": report.get("reason") or "",
        "strategy": report.get("strategy"),
        "sim_time_s": report.get("sim_time_s"),
        "wall_time_s": report.get("wall_time_s"),
        "metrics": report.get("metrics") or {},
        "attempts": [
            {"strategy": a.get("strategy"), "status": a.get("status"), "reason": a.get("reason") or ""}
            for a in report.get("attempts") or []
        ],
    }


def first_seed_timeseries(root: str, runs: list[dict[str, Any]], seed: int) -> dict[tuple[str, str], dict]:
    """(object, mode) -> timeseries of the run with `seed` (the one the figures show)."""
    series: dict[tuple[str, str], dict] = {}
    for entry in runs:
        path = os.path.join(root, entry["folder"], "timeseries.npz")
        if entry["seed"] == seed and os.path.exists(path):
            with np.load(path) as data:
                series[(entry["object"], entry["mode"])] = {k: data[k] for k in data.files}
    return series


# ---------------------------------------------------------------------------------------- numbers
def cell_metrics(metrics: dict[str, Any]) -> dict[str, float | None]:
    """The compared metrics of one report (torque_rms_Nm reduced to its RMS over joints)."""
    values: dict[str, float | None] = {}
    for key, _ in COMPARED_METRICS:
        value = metrics.get(key)
        if key == "torque_rms_Nm":
            value = overall_rms(value)
        values[key] = None if value is None else float(value)
    values["tracking_rms_m"] = (
        None if metrics.get("tracking_rms_m") is None else float(metrics["tracking_rms_m"])
    )
    return values


def _mean(values: list[Any]) -> float | None:
    if not values or any(v is None for v in values):
        return None
    return float(np.mean([float(v) for v in values]))


def _task_value(values: list[Any]) -> Any:
    """One task metric over a cell's runs: the value if all agree, else the mean / 'k/N' true."""
    if all(v == values[0] for v in values):
        return values[0]
    if all(isinstance(v, bool) for v in values):
        return f"{sum(values)}/{len(values)}"
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return float(np.mean(values))
    return None


def relative_change_pct(value: float | None, baseline: float | None) -> float | None:
    """100 (value - baseline) / baseline; negative means lower than the baseline (a reduction)."""
    if value is None or baseline is None or baseline == 0 or not math.isfinite(baseline):
        return None
    return 100.0 * (value - baseline) / baseline


def summarise(tree: str, runs: list[dict[str, Any]], modes: list[str], baseline: str) -> dict[str, Any]:
    """comparison.json's numbers from the runs' entries (see `run_entry`)."""
    objects = list(dict.fromkeys(r["object"] for r in runs))
    cells = []
    for obj in objects:
        for mode in modes:
            group = [r for r in runs if r["object"] == obj and r["mode"] == mode]
            if not group:
                continue
            per_run = [cell_metrics(r["metrics"]) for r in group]
            statuses = [r["status"] for r in group]
            successes = statuses.count("SUCCESS")
            status = statuses[0] if len(set(statuses)) == 1 else f"{successes}/{len(group)} SUCCESS"
            strategies = list(dict.fromkeys(r["strategy"] for r in group if r["strategy"]))
            task_keys = list(dict.fromkeys(k for r in group for k in (r["metrics"].get("task") or {})))
            task = {}
            for key in task_keys:
                values = [(r["metrics"].get("task") or {}).get(key) for r in group]
                if all(isinstance(v, (bool, int, float)) for v in values):
                    task[key] = _task_value(values)
            cells.append({
                "object": obj,
                "mode": mode,
                "runs": len(group),
                "successes": successes,
                "status": status,
                "strategy": ", ".join(strategies) if strategies else None,
                "reasons": [r["reason"] for r in group if r["reason"]],
                "attempts": [a for r in group if r["status"] != "SUCCESS" for a in r.get("attempts", [])],
                "folders": [r["folder"] for r in group],
                "sim_time_s": _mean([r["sim_time_s"] for r in group]),
                "metrics": {k: _mean([m[k] for m in per_run]) for k in per_run[0]},
                "task": task,
                **_window_means(group),
            })
    changes = []
    for obj in objects:
        base = next((c for c in cells if c["object"] == obj and c["mode"] == baseline), None)
        if base is None:
            continue
        for cell in cells:
            if cell["object"] != obj or cell["mode"] == baseline:
                continue
            changes.append({
                "object": obj,
                "mode": cell["mode"],
                "baseline": baseline,
                "status": cell["status"],
                "baseline_status": base["status"],
                "change_pct": {
                    key: relative_change_pct(cell["metrics"][key], base["metrics"][key])
                    for key, _ in COMPARED_METRICS
                },
                "lower_in": lower_in_paired_runs(runs, obj, cell["mode"], baseline),
            })
    return {
        "tree": tree,
        "objects": objects,
        "modes": list(modes),
        "seeds": sorted({r["seed"] for r in runs}),
        "baseline": baseline,
        "runs": runs,
        "cells": cells,
        "relative_change": changes,
    }


def _window_means(group: list[dict[str, Any]]) -> dict[str, Any]:
    """The cell's mean window length and per-phase metrics over its runs (paper protocol only)."""
    windows = [r.get("window") for r in group]
    if not all(windows):
        return {}
    phases: dict[str, Any] = {}
    for phase in ("before_goal", "after_goal"):
        values = [r["phases"][phase] for r in group if r["phases"][phase] is not None]
        phases[phase] = None if not values else {
            "runs": len(values),
            **{k: _mean([v[k] for v in values]) for k in ("duration_s", *PHASE_METRICS)},
        }
    return {"window_s": _mean([w["length_s"] for w in windows]),
            "goal": windows[0]["goal"], "after_goal": windows[0]["after_goal"], "phases": phases}


def lower_in_paired_runs(runs: list[dict[str, Any]], obj: str, mode: str,
                         baseline: str) -> dict[str, list[int]]:
    """Per compared metric, [k, n]: of the n seeds run in both modes, k where `mode`'s value is lower
    than the baseline's (the same seed is the same pose and simulation, so the pair is like for like)."""
    def by_seed(m: str) -> dict[int, dict[str, float | None]]:
        return {r["seed"]: cell_metrics(r["metrics"]) for r in runs if r["object"] == obj and r["mode"] == m}

    ours, theirs = by_seed(mode), by_seed(baseline)
    out = {}
    for key, _ in COMPARED_METRICS:
        pairs = [(ours[s][key], theirs[s][key]) for s in sorted(ours.keys() & theirs.keys())]
        pairs = [(a, b) for a, b in pairs if a is not None and b is not None]
        out[key] = [sum(a < b for a, b in pairs), len(pairs)]
    return out


# ---------------------------------------------------------------------------------------- table
def format_number(value: Any) -> str:
    """Numbers with 4 significant digits, booleans as yes/no, missing as '-'."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return f"{value:.4g}"
    return str(value)


def format_change(pct: float | None) -> str:
    return "-" if pct is None else f"{pct:+.1f} %"


def _row(values: list[str]) -> str:
    return "| " + " | ".join(v.replace("|", "/") for v in values) + " |"


def _label(cell: dict[str, Any]) -> str:
    return cell["mode"] if cell["object"] == NO_OBJECT else f"{cell['object']} / {cell['mode']}"


def _protocol_sentence(comparison: dict[str, Any]) -> str:
    protocol = comparison.get("protocol") or {"name": TREE}
    if protocol["name"] == TREE:
        return ("Protocol tree: every run ends as its tree ends it and is measured over the whole run "
                "(report.json's metrics).")
    hold = protocol.get("hold_s")
    return (f"Protocol {protocol['name']}: every mode runs the same action, held to its fixed end; all "
            "modes of one object and seed are measured over one common window from the start of their "
            f"action to {format_number(hold)} s after the latest goal among the modes (the rule of the "
            "task's action record; the window lengths are below). Metrics are over that window, the "
            "phase after the goal included.")


def _protocol_markdown(comparison: dict[str, Any], lead: Callable[[dict], list[str]]) -> list[str]:
    """The paper protocol's sections: windows, phases, sensitivity to the window."""
    protocol = comparison.get("protocol") or {"name": TREE}
    if protocol["name"] == TREE:
        return []
    modes = comparison["modes"]
    objects = [o for o in comparison["objects"] if o != NO_OBJECT]
    lines = ["", "## Windows", "",
             "Per object and seed: the common window (from each mode's action start) and the time of "
             "each mode's goal from its start ('-': not reached)."
             + " A clipped mode's action ended before the window (it is measured to its end).", ""]
    header = [*(["object"] if objects else []), "seed", "window [s]", *[f"{m} goal [s]" for m in modes],
              "clipped"]
    lines += [_row(header), _row(["---"] * len(header))]
    for w in comparison.get("windows", []):
        length = next(iter(w["length_s"].values()))
        lines.append(_row([*lead(w), str(w["seed"]), format_number(length),
                           *[format_number(w["goal_s"].get(m)) for m in modes],
                           ", ".join(w["clipped"]) or "-"]))
    phased = [c for c in comparison["cells"] if c.get("phases")]
    if phased:
        goal, after = phased[0]["goal"], phased[0]["after_goal"]
        lines += ["", f"## Phases: before the {goal} and {after}", "",
                  f"Means over the runs that have the phase (the {after} runs from the {goal} to the "
                  "window's end).", ""]
        header = [*(["object"] if objects else []), "mode", "phase", "runs", "duration [s]",
                  "force mean [N]", "force max [N]", "energy [J]"]
        lines += [_row(header), _row(["---"] * len(header))]
        for c in phased:
            for phase, title in (("before_goal", f"before the {goal}"), ("after_goal", after)):
                values = c["phases"][phase]
                if values is None:
                    lines.append(_row([*lead(c), c["mode"], title, "0", "-", "-", "-", "-"]))
                    continue
                lines.append(_row([*lead(c), c["mode"], title, str(values["runs"]),
                                   *[format_number(values[k]) for k in ("duration_s", *PHASE_METRICS)]]))
    if comparison.get("sensitivity"):
        lines += ["", "## Sensitivity to the window", "",
                  f"Relative change against {comparison['baseline']} with the window ending HOLD after "
                  "the latest goal; in brackets, in how many seeds the mode's value is lower.", ""]
        header = ["hold [s]", *(["object"] if objects else []), "comparison", "force mean", "force max",
                  "energy"]
        lines += [_row(header), _row(["---"] * len(header))]
        for block in comparison["sensitivity"]:
            for ch in block["changes"]:
                lines.append(_row([format_number(block["hold_s"]), *lead(ch),
                                   f"{ch['mode']} vs {ch['baseline']}",
                                   *[format_change(ch["change_pct"][k])
                                     + (f" ({ch['lower_in'][k][0]}/{ch['lower_in'][k][1]})"
                                        if ch.get("lower_in") else "")
                                     for k in PHASE_METRICS]]))
    if protocol.get("notes"):
        lines += ["", "## Runs measured over the whole run", ""]
        lines += [f"- {note}" for note in protocol["notes"]]
    return lines


def comparison_markdown(comparison: dict[str, Any]) -> str:
    """comparison.md: the runs table, the relative changes against the baseline, failures, figures."""
    cells, baseline = comparison["cells"], comparison["baseline"]
    objects = [o for o in comparison["objects"] if o != NO_OBJECT]
    seeds = comparison["seeds"]
    lines = [
        f"# Controller comparison: {comparison['tree']}",
        "",
        f"Modes {', '.join(comparison['modes'])}"
        + (f" on {', '.join(objects)}" if objects else "")
        + f"; seed{'s' if len(seeds) > 1 else ''} {', '.join(str(s) for s in seeds)}"
        + f"; baseline {baseline}."
        + {True: " Strategy fallback on: each run may fall back to its tree's next-ranked strategies.",
           False: " Strategy fallback off: each run tries only its first-ranked strategy, so all modes "
           "are compared on the same strategy.",
           None: ""}[comparison.get("fallback")],
        "Forces are the interaction forces on the tool (mean over samples in contact, and maximum); "
        "energy integrates the weighted joint power sum_i pi_i |tau_i omega_i| with "
        f"pi = [{', '.join(f'{w:g}' for w in JOINT_POWER_WEIGHTS)}]; RMS values are over joints and time."
        + (" Numbers are means over the seeds." if len(seeds) > 1 else ""),
        "",
        _protocol_sentence(comparison),
        "",
        "## Runs",
        "",
    ]
    columns = [k for k in task_columns() if any(k in c["task"] for c in cells)]
    lead = (lambda c: [c["object"]]) if objects else (lambda c: [])
    titles = [title for _, title in COMPARED_METRICS]
    header = [*(["object"] if objects else []), "mode", "status", "strategy", *titles, "sim time [s]",
              *columns]
    lines += [_row(header), _row(["---"] * len(header))]
    for c in cells:
        lines.append(_row([
            *lead(c), c["mode"], c["status"], c["strategy"] or "-",
            *[format_number(c["metrics"][key]) for key, _ in COMPARED_METRICS],
            format_number(c["sim_time_s"]),
            *[format_number(c["task"].get(k)) for k in columns],
        ]))
    lines += ["", f"## Relative change against {baseline} (negative: lower than {baseline})", ""]
    if len(seeds) > 1:
        lines += [f"Changes of the means over the seeds; in brackets, in how many of the seeds the mode's "
                  f"own value is lower than {baseline}'s for the same seed.", ""]
    change_header = [*(["object"] if objects else []), "comparison", *[t.split(" [")[0] for t in titles]]
    lines += [_row(change_header), _row(["---"] * len(change_header))]
    for ch in comparison["relative_change"]:
        label = f"{ch['mode']} vs {ch['baseline']}"
        if ch["status"] != "SUCCESS" or ch["baseline_status"] != "SUCCESS":
            label += f" ({ch['mode']} {ch['status']}, {ch['baseline']} {ch['baseline_status']})"
        lines.append(_row([*lead(ch), label, *[
            format_change(ch["change_pct"][key])
            + (f" (lower in {ch['lower_in'][key][0]}/{ch['lower_in'][key][1]})"
               if len(seeds) > 1 and ch.get("lower_in") else "")
            for key, _ in COMPARED_METRICS]]))
    lines += _protocol_markdown(comparison, lead)
    failed = [c for c in cells if c["successes"] < c["runs"]]
    if failed:
        lines += ["", "## Runs that did not succeed", ""]
        for c in failed:
            reasons = "; ".join(dict.fromkeys(c["reasons"])) or "no reason recorded"
            lines.append(f"- {_label(c)}: {c['status']}: {reasons}")
            for attempt in c.get("attempts", []):
                why = f": {attempt['reason']}" if attempt["reason"] else ""
                lines.append(f"  - {attempt['strategy']} {attempt['status']}{why}")
    disagree = [(r, text) for r in comparison["runs"] for text in task_contradictions(r)]
    if disagree:
        lines += ["", "## Status and the simulator's task record disagree", ""]
        for r, text in disagree:
            where = _label(r) + (f", seed {r['seed']}" if len(seeds) > 1 else "")
            lines.append(f"- {where}: {text}")
    lines += ["", "## Run folders", ""]
    for c in cells:
        lines.append(f"- {_label(c)}: " + ", ".join(f"`{f}/`" for f in c["folders"]))
    if comparison.get("plots"):
        lines += ["", "## Figures", ""]
        for name in comparison["plots"]:
            lines.append(f"![{name}](plots/{name})")
    return "\n".join(lines) + "\n"
