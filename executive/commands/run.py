"""`hybridtree run TREE`: validate, open a simulation session, run the tree, write the output folder."""

from __future__ import annotations

import argparse
import os
import sys

from executive.commands import options
from executive.commands.validate import add_models_option, load_or_report, use_model_folders


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a tree in simulation and write report, trace, timeseries and plots",
        description="Validate TREE, open a MuJoCo simulation session of its scene, tick the tree on "
        "the simulated clock until the root finishes or --max-time, then write OUT/report.json, trace.jsonl, "
        "timeseries.npz "
        "and PNG plots (written atomically: nothing is left half-written). Exit 0 when the tree succeeded.",
    )
    p.add_argument("tree", metavar="TREE", help="tree YAML file, e.g. trees/reach.yaml")
    p.add_argument(
        "--object",
        metavar="NAME",
        help="object to run on: merges objects/NAME.yaml and places it in the scene",
    )
    from executive.loader import controller_modes

    modes = controller_modes()
    p.add_argument(
        "--mode",
        metavar="MODE",
        help="controller mode, overriding the tree's controller.mode: "
        + (", ".join(modes) if modes else "e.g. cartesian, aic, hic, lic"),
    )
    p.add_argument(
        "--seed", type=options.seed, default=0, metavar="N", help="random seed of the simulation (default 0)"
    )
    p.add_argument("--out", metavar="DIR", help="output folder (default runs/TREE_NAME[-OBJECT])")
    p.add_argument("--viewer", action="store_true", help="open the interactive MuJoCo viewer")
    p.add_argument(
        "--max-time",
        type=options.positive_seconds,
        metavar="S",
        help="limit in s of simulated time (default: the tree's max_time_s, else 60)",
    )
    p.add_argument(
        "--tick-hz", type=options.tick_rate_hz, metavar="HZ",
        help="tree tick rate (default: the tree's tick_hz, else 100)"
    )
    p.add_argument(
        "--no-fallback",
        action="store_true",
        help="strategy selectors try only their first-ranked strategy (no fallback to the next)",
    )
    options.add_video_arguments(p)
    options.add_rerun_argument(p)
    add_models_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if not use_model_folders(args.models):
        return 2
    doc = load_or_report(args.tree, args.object)
    if doc is None:
        return 1
    if args.no_fallback:
        doc.max_strategy_attempts = 1
    wrong = options.tick_rate_problem(args.tick_hz or doc.tick_hz, args.max_time or doc.max_time_s)
    if wrong:
        print(f"error: {wrong}; nothing was run", file=sys.stderr)
        return 2
    controller = dict(doc.controller)
    if args.mode:
        from executive.loader import controller_modes

        modes = controller_modes()
        if modes is not None and args.mode not in modes:
            print(
                f"error: unknown controller mode '{args.mode}' (known: {', '.join(modes)})", file=sys.stderr
            )
            return 2
        controller["mode"] = args.mode
        from executive.loader import mode_problems

        problems = mode_problems(doc, args.mode, option="--mode")
        for problem in problems:
            print(problem, file=sys.stderr)
        if problems:
            return 1
    if not doc.scene:
        print(
            f"{doc.file}:1:1: error: the tree names no scene (hint: add `scene: NAME` at the top level)",
            file=sys.stderr,
        )
        return 1
    try:
        from sim.session import open_session
    except ImportError as exc:
        print(
            f"error: the simulation backend is unavailable: cannot import sim.session ({exc}). "
            "`hybridtree validate` and `hybridtree show` work without it.",
            file=sys.stderr,
        )
        return 3
    from executive.execute import execute_on_session
    from executive.output import OutputFolderError, prepare_output_folder

    out = args.out or os.path.join("runs", doc.name + (f"-{doc.object_name}" if doc.object_name else ""))
    try:
        prepare_output_folder(out)
        video = options.video_options(args)
        rerun = options.rerun_path(args)
    except (OutputFolderError, ValueError) as exc:
        print(f"error: {exc}; nothing was run", file=sys.stderr)
        return 1
    try:
        session = open_session(
            doc.scene,
            seed=args.seed,
            controller=controller or None,
            object_name=doc.scene_object,
            object_values=doc.blackboard,
            viewer=args.viewer,
        )
    except ValueError as exc:
        print(f"error: cannot open scene '{doc.scene}': {exc}", file=sys.stderr)
        return 1
    if not args.quiet:
        print(
            f"running {doc.file} in scene {doc.scene} "
            f"(mode {controller.get('mode', 'default')}, seed {args.seed})",
            file=sys.stderr,
        )
    from executive.progress import RunProgress, final_line

    live = None if args.quiet else RunProgress(args.max_time or doc.max_time_s)
    try:
        report = execute_on_session(
            doc,
            session,
            out_dir=out,
            mode=controller.get("mode"),
            seed=args.seed,
            max_time_s=args.max_time,
            tick_hz=args.tick_hz,
            progress=None if live is None else live.tick,
            observers=[] if live is None else [live.entry],
            video=video,
            rerun=rerun,
        )
    finally:
        if live is not None:
            live.close()
    strategy = f", strategy {report['strategy']}" if report.get("strategy") else ""
    print(
        f"{final_line(report)} after {report['sim_time_s']:.2f} s simulated, "
        f"{report['wall_time_s']:.1f} s wall"
        f"{strategy}; wrote {out}/"
    )
    for written in (video.path if video else None, rerun):
        if written:
            print(f"wrote {written}")
    if report.get("error"):
        print(report["error"], file=sys.stderr)
    for warning in report.get("warnings", ()):
        print(f"warning: {warning}", file=sys.stderr)
    return 0 if report["status"] == "SUCCESS" else 1
