"""Benchmark: real-time factor of a task's full runs (its bench tree, no viewer) per object.

`hybridtree bench TASK` for every registered task (`skills.tasks`), e.g. `hybridtree bench cutting`.

Each run goes through the same path as `hybridtree run` (fresh simulation session, timeseries
recorded, executive tick loop) but writes no output folder. Wall time is measured in this process
and split into:
  physics + controller   `robot.advance` (controller, physics step, recording) minus the step hooks
  task model             the task's step hooks (e.g. the blade-vegetable interaction) in each physics step
  other step hooks       any other per-step hook of the scene
  rendering              camera images (`camera.rgb()` / `camera.depth_m()`), e.g. for detect
  tree ticks             the time between control periods: ticking the tree (skills, monitors,
                         perception processing, trace entries), minus rendering
  setup + wrap-up        building the tree and its first tick before the first control period, the
                         last tick and the metrics after the last one
The baseline, measured in the same process on the same scene model, is the bare MuJoCo `mj_step`:
its cost per simulated millisecond is the floor of any run (`full run / mj_step` says how far
above the floor the run is); it is timed before and again after each run ("after"), since the
host's speed may change during a run. Alongside the wall-clock factor, the factor by process CPU time is
printed (it excludes time the OS gives to other processes on a shared machine).
Before the measured runs, one warm-up run of the first object pays the process's one-time costs
(imports of the perception stack, compilation of the task model's numba kernels, the first
renderer set-up); its numbers are printed as "cold" (`--no-warmup` skips it).
`--repeat N` measures each object N times and judges the target on each object's fastest run: time
the host gives to others, or a host that slows for a while, only ever adds wall time.
Target: real-time factor >= 2x on this machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RTF_TARGET = 2.0
REPO = Path(__file__).resolve().parents[2]
CATEGORIES = ("physics + controller", "task model", "other step hooks", "rendering", "tree ticks",
              "setup + wrap-up")


@dataclass
class WallSplit:
    """Accumulated wall time (s) per category of one run, and the run's totals."""

    seconds: dict[str, float] = field(default_factory=lambda: dict.fromkeys(CATEGORIES, 0.0))
    wall_s: float = 0.0
    cpu_s: float = 0.0
    sim_s: float = 0.0
    status: str = ""
    reason: str = ""
    steps: int = 0
    floor_after_us: float = 0.0
    """The bare `mj_step` of the run's start state, timed again after the run (us)."""


class _Timed:
    """Wraps a callable and adds its wall time to `split.seconds[category]`."""

    def __init__(self, fn: Any, split: WallSplit, category: str) -> None:
        self.fn, self.split, self.category = fn, split, category

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return self.fn(*args, **kwargs)
        finally:
            self.split.seconds[self.category] += time.perf_counter() - t0

    def __getattr__(self, name: str) -> Any:
        """The wrapped hook's other attributes (e.g. a held object's `open_gripper`), untimed."""
        return getattr(self.fn, name)


def _is_task_hook(hook: Any) -> bool:
    from sim.tasks import is_task_module

    module = getattr(type(hook), "__module__", "") or getattr(hook, "__module__", "") or ""
    return is_task_module(module)


def instrument(session: Any, split: WallSplit) -> dict[str, float]:
    """Time the session's step hooks, camera renders and control periods; returns the tick-gap state."""
    robot = session.robot
    robot.step_hooks[:] = [
        _Timed(h, split, "task model" if _is_task_hook(h) else "other step hooks")
        for h in robot.step_hooks
    ]
    camera = getattr(session, "camera", None)
    if camera is not None:
        for name in ("rgb", "depth_m"):
            if hasattr(camera, name):
                setattr(camera, name, _Timed(getattr(camera, name), split, "rendering"))
    advance = robot.advance
    gaps = {"first_entry": None, "last_exit": None, "advance_s": 0.0, "render_before_s": 0.0,
            "render_inside_s": 0.0}

    def timed_advance(duration_s: float) -> None:
        t0 = time.perf_counter()
        if gaps["first_entry"] is None:
            gaps["first_entry"] = t0
            gaps["render_before_s"] = split.seconds["rendering"]
        hooks_before = split.seconds["task model"] + split.seconds["other step hooks"]
        render_before = split.seconds["rendering"]
        advance(duration_s)
        t1 = time.perf_counter()
        hooks = split.seconds["task model"] + split.seconds["other step hooks"] - hooks_before
        split.seconds["physics + controller"] += (t1 - t0) - hooks
        gaps["advance_s"] += t1 - t0
        # rendering inside a control period (none without a viewer) stays in rendering
        rendered = split.seconds["rendering"] - render_before
        split.seconds["physics + controller"] -= rendered
        gaps["render_inside_s"] += rendered
        gaps["last_exit"] = t1

    robot.advance = timed_advance
    return gaps


def bare_step_us(session: Any, steps: int, state: tuple | None = None) -> float:
    """Median wall time of a bare `mj_step` on a copy of the session's model and state (or the given
    (qpos, qvel, ctrl)), in us."""
    import mujoco
    import numpy as np

    model = session.model
    data = mujoco.MjData(model)
    qpos, qvel, ctrl = state or (session.data.qpos, session.data.qvel, session.data.ctrl)
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    data.ctrl[:] = ctrl
    samples = []
    for _ in range(steps):
        t0 = time.perf_counter()
        mujoco.mj_step(model, data)
        samples.append(time.perf_counter() - t0)
    return float(np.median(samples) * 1e6)


def measure_run(doc: Any, mode: str | None, seed: int, max_time_s: float | None,
                tick_hz: float | None = None) -> tuple[WallSplit, float]:
    """One full run without output files; returns its wall split and the scene's bare mj_step (us)."""
    from executive.execute import execute
    from sim.session import open_session

    controller = dict(doc.controller)
    if mode:
        controller["mode"] = mode
    session = open_session(doc.scene, seed=seed, controller=controller or None, object_name=doc.scene_object,
                           object_values=doc.blackboard)
    split = WallSplit()
    try:
        start = (session.data.qpos.copy(), session.data.qvel.copy(), session.data.ctrl.copy())
        floor_us = bare_step_us(session, 2000, start)
        gaps = instrument(session, split)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        report = execute(doc, robot=session.robot, camera=session.camera, mode=controller.get("mode"),
                         seed=seed, max_time_s=max_time_s, tick_hz=tick_hz, ground_truth=session.ground_truth)
        wall1, cpu1 = time.perf_counter(), time.process_time()
        # the same floor again: the host's speed may have changed during the run
        split.floor_after_us = bare_step_us(session, 2000, start)
    finally:
        session.close()
    split.wall_s, split.cpu_s = wall1 - wall0, cpu1 - cpu0
    split.sim_s = float(report["sim_time_s"])
    split.status, split.reason = str(report["status"]), str(report.get("reason") or "")
    split.steps = int(session.robot.steps)
    if gaps["first_entry"] is None:  # the tree finished on its first tick
        split.seconds["setup + wrap-up"] = split.wall_s - split.seconds["rendering"]
        return split, floor_us
    # wall = before the first period + periods + gaps between periods (ticks) + after the last period
    loop_s = gaps["last_exit"] - gaps["first_entry"]
    render_before_s = gaps["render_before_s"]
    render_between_s = split.seconds["rendering"] - render_before_s - gaps["render_inside_s"]
    split.seconds["tree ticks"] = (loop_s - gaps["advance_s"]) - render_between_s
    split.seconds["setup + wrap-up"] = (split.wall_s - loop_s) - render_before_s
    return split, floor_us


def default_objects(tree: Path) -> list[str]:
    """Every objects/*.yaml next to the tree that validates with it and gives the tree's `inputs` (other
    tasks' objects do not)."""
    from executive.errors import ValidationError
    from executive.loader import load_tree

    folder = tree.parent / "objects"
    names = sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []
    valid = []
    for name in names:
        try:
            doc = load_tree(str(tree), name)
        except ValidationError:
            continue
        if all(key in doc.blackboard for key in doc.inputs):
            valid.append(name)
    return valid


def main(argv: list[str], task: str) -> int:
    from executive.commands.options import positive_count, tick_rate_hz
    from skills.tasks import get_task

    default_tree = get_task(task).bench_tree
    parser = argparse.ArgumentParser(prog=f"hybridtree bench {task}", description=__doc__.splitlines()[0])
    parser.add_argument("--tree", default=None,
                        help=f"tree to run (default {default_tree}; e.g. trees/reach.yaml --objects none "
                        "for a tree without objects)")
    parser.add_argument("--objects", default=None,
                        help="comma-separated objects (default: every objects/*.yaml next to the tree; "
                        "none: one run without an object)")
    parser.add_argument("--mode", default=None, help="controller mode (default: the tree's)")
    parser.add_argument("--seed", type=int, default=0, help="simulation seed (default 0)")
    parser.add_argument("--max-time", type=float, default=None, help="limit in s of simulated time per run")
    parser.add_argument("--tick-hz", type=tick_rate_hz, default=None,
                        help="tree tick rate (default: the tree's), e.g. 1000 to tick at the control rate")
    parser.add_argument("--target", type=float, default=RTF_TARGET,
                        help=f"real-time factor the slowest warm run must reach (default {RTF_TARGET:g})")
    parser.add_argument("--repeat", type=positive_count, default=1,
                        help="measured runs per object (default 1); with more, the target is judged on "
                        "each object's fastest run (outside interference only adds time)")
    parser.add_argument("--no-warmup", action="store_true",
                        help="skip the warm-up run (then the first run includes one-time process costs)")
    args = parser.parse_args(argv)
    if args.tree is None and default_tree is None:
        print(f"error: task {task} names no bench tree (hint: give one with --tree)", file=sys.stderr)
        return 2
    tree = Path(args.tree) if args.tree else REPO / default_tree
    if not tree.exists():
        print(f"error: tree file not found: {args.tree or default_tree}", file=sys.stderr)
        return 2
    from executive.errors import ValidationError
    from executive.loader import load_tree

    if args.objects == "none":
        objects = []
    elif args.objects:
        objects = [o.strip() for o in args.objects.split(",") if o.strip()]
    else:
        objects = default_objects(tree)
    try:
        docs = [load_tree(str(tree), obj) for obj in (objects or [None])]
    except ValidationError as exc:
        for problem in exc.problems:
            print(problem, file=sys.stderr)
        return 1
    tick = f"{args.tick_hz:g} Hz" if args.tick_hz else "from the tree"
    print(f"bench {task}: {tree.name}, mode {args.mode or 'from the tree'}, seed {args.seed}, tick rate "
          f"{tick}, no viewer, no output files")
    print(f"{'object':17s} {'status':8s} {'sim s':>7s} {'wall s':>7s} {'RTF wall':>9s} {'RTF CPU':>8s} "
          f"{'us/step':>8s} {'mj_step us':>10s} {'x floor':>8s} {'after':>6s}")
    splits: list[tuple[str, WallSplit]] = []
    best: dict[str, float] = {}
    """Each object's fastest warm run (real-time factor by the wall clock)."""
    names = objects or [None]
    runs = [(names[0], True)] if not args.no_warmup else []
    runs += [(name, False) for _ in range(args.repeat) for name in names]
    from executive.progress import ItemProgress

    live = ItemProgress(len(runs), "runs")
    for index, (object_name, warmup) in enumerate(runs):
        # a fresh document per run: parsed conditions may keep state (e.g. a dwell timer)
        doc = docs[0] if index == 0 else load_tree(str(tree), object_name)
        split, floor_us = measure_run(doc, args.mode, args.seed, args.max_time, args.tick_hz)
        name = (doc.object_name or doc.name) + (" (cold)" if warmup else "")
        rtf_wall = split.sim_s / split.wall_s if split.wall_s > 0 else float("inf")
        rtf_cpu = split.sim_s / split.cpu_s if split.cpu_s > 0 else float("inf")
        per_step_us = split.wall_s / max(1, split.steps) * 1e6
        if not warmup:
            best[name] = max(best.get(name, 0.0), rtf_wall)
        splits.append((name, split))
        print(f"{name:17s} {split.status:8s} {split.sim_s:7.2f} {split.wall_s:7.2f} {rtf_wall:8.2f}x "
              f"{rtf_cpu:7.2f}x {per_step_us:8.1f} {floor_us:10.1f} {per_step_us / floor_us:7.1f}x "
              f"{split.floor_after_us:6.1f}",
              flush=True)
        if split.status != "SUCCESS" and split.reason:
            print(f"{'':17s} reason: {split.reason}")
        live.step(f"{name}: {split.status}")
    live.close()
    print()
    print("wall time split (s, and % of the run's wall time):")
    print(f"{'object':17s} " + " ".join(f"{c:>22s}" for c in CATEGORIES))
    for name, split in splits:
        cells = [f"{split.seconds[c]:8.2f} s {100 * split.seconds[c] / split.wall_s:6.1f} %"
                 for c in CATEGORIES]
        print(f"{name:17s} " + " ".join(f"{c:>22s}" for c in cells))
    print()
    slowest = min(best.values(), default=float("inf"))
    if args.repeat > 1:
        print(f"fastest of {args.repeat} runs per object: "
              + ", ".join(f"{name} {rtf:.2f}x" for name, rtf in best.items()))
    which = "every object's fastest run" if args.repeat > 1 else "every run"
    verdict = "met" if slowest >= args.target else "MISSED"
    print(f"target real-time factor >= {args.target:g}x (wall clock, {which}): slowest {slowest:.2f}x  "
          f"{verdict}")
    print("(wall clock includes time the OS gives to other processes; the CPU column does not; "
          "the cold run is not counted in the target)")
    return 0
