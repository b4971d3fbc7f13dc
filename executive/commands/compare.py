"""`hybridtree compare TREE --objects a,b --modes hic,aic,lic --out DIR`: the controller comparison."""

from __future__ import annotations

import argparse
import os
import sys

from executive.commands import options
from executive.commands.validate import print_problems
from executive.errors import ValidationError
from skills.workers import workers_option


def _names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    if any(not n for n in names):
        raise argparse.ArgumentTypeError(f"empty name in '{text}' (hint: a comma-separated list like a,b,c)")
    return names


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "compare",
        help="run a tree under several controller modes (and objects) and compare the runs",
        description="Run TREE for every object x controller mode (x seed) in simulation, exactly as "
        "`hybridtree run` would, and write each run's folder to OUT/OBJECT/MODE/, a table OUT/comparison.md "
        "(status, strategy, interaction force mean/max, energy, torque, torque rate and joint "
        "acceleration RMS, task metrics, relative change of each mode against the baseline), "
        "OUT/comparison.json and figures OUT/plots/fig6..fig10 in the style of paper 000. The whole "
        "folder is written atomically; a validation error stops before any run. Exit 0 when every run "
        "finished (whatever its status), 1 on a validation error, 2 on bad options.",
    )
    p.add_argument("tree", metavar="TREE", help="tree YAML file, e.g. trees/cutting.yaml")
    p.add_argument("--objects", type=_names, default=[], metavar="A,B,...",
                   help="objects to run on (objects/NAME.yaml next to the tree); omit for a tree "
                   "without objects")
    p.add_argument("--modes", type=_names, required=True, metavar="M1,M2,...",
                   help="controller modes to compare, e.g. hic,aic,lic")
    p.add_argument("--baseline", metavar="MODE",
                   help="mode the others are compared against (default: hic if compared, else the "
                   "first mode)")
    p.add_argument("--seed", type=options.seed, default=0,
                   help="simulation seed of the (first) run (default 0)")
    p.add_argument("--seeds", type=int, default=1, metavar="N",
                   help="runs per object and mode, with seeds SEED..SEED+N-1 (default 1); the table "
                   "shows means")
    p.add_argument("--out", metavar="DIR", help="output folder (default runs/compare-TREE_NAME)")
    p.add_argument("--max-time", type=options.positive_seconds, metavar="S",
                   help="limit in s of simulated time per run (default: the tree's max_time_s)")
    p.add_argument("--tick-hz", type=options.tick_rate_hz, metavar="HZ",
                   help="tree tick rate (default: the tree's tick_hz)")
    p.add_argument("--fallback", action="store_true",
                   help="let strategy selectors fall back to their next-ranked strategies (default: "
                   "each run tries only the first-ranked one, so all modes are compared on the same "
                   "strategy)")
    p.add_argument("--protocol", choices=("tree", "paper"), default="tree",
                   help="tree (default): every run ends as its tree ends it (a skill stops at its goal) "
                   "and is measured over the whole run; paper: every mode runs the same action held "
                   "to its fixed end, and all modes of one object and seed are measured over one "
                   "common window (to a fixed hold after the latest goal among them), with the "
                   "phases before and after the goal and the sensitivity to the window")
    p.add_argument("--workers", type=workers_option, default=None, metavar="N",
                   help="worker processes running the runs (default: one per core; 1: in this process); "
                   "the results do not depend on it")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="run on a Ray cluster at ADDRESS (e.g. auto, ray://host:10001; no address or "
                   "local: a local Ray instance); needs pip install -e '.[ray]'")
    options.add_video_arguments(p, per_run=True)
    p.add_argument("--quiet", action="store_true", help="no progress line per run on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executive.compare import ComparisonError, ComparisonRequest, run_comparison

    request = ComparisonRequest(
        tree=args.tree, modes=args.modes, objects=args.objects, seed=args.seed, seeds=args.seeds,
        baseline=args.baseline, max_time_s=args.max_time, tick_hz=args.tick_hz, fallback=args.fallback,
        protocol=args.protocol,
    )
    if args.video:
        try:
            request.video = options.video_options(args, path="video.mp4")
        except ValueError as exc:
            print(f"error: {exc}; nothing was run", file=sys.stderr)
            return 2
    name = os.path.splitext(os.path.basename(args.tree))[0]
    out = args.out or os.path.join("runs", f"compare-{name}")

    from executive.progress import ItemProgress

    runs = max(1, len(request.objects)) * len(request.modes) * len(request.seed_list)
    live = ItemProgress(runs, "runs") if not args.quiet else None

    def progress(line: str) -> None:  # called once after each run
        live.step(line)

    try:
        import sim.session  # noqa: F401 (checked up front: the comparison runs in simulation)
    except ImportError as exc:
        print(f"error: the simulation backend is unavailable: cannot import sim.session ({exc})",
              file=sys.stderr)
        return 3
    from executive.sweep import make_executor

    try:
        address = None if args.ray in (None, "local") else args.ray
        executor = make_executor(args.workers, address, use_ray=args.ray is not None)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    try:
        try:
            comparison = run_comparison(request, out, progress=None if args.quiet else progress,
                                        executor=executor)
        finally:
            if live is not None:
                live.close()
    except ComparisonError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ValidationError as exc:
        print_problems(args.tree, exc, "; nothing was run")
        return 1
    except ValueError as exc:
        print(f"error: {exc}; nothing was written", file=sys.stderr)
        return 1
    for change in comparison["relative_change"]:
        pct = change["change_pct"]
        parts = [f"{label} {pct[key]:+.1f} %" for key, label in
                 (("force_mean_N", "mean force"), ("force_max_N", "max force"), ("energy_J", "energy"))
                 if pct.get(key) is not None]
        obj = "" if change["object"] == "-" else f"{change['object']}: "
        numbers = ", ".join(parts) or "no comparable numbers"
        print(f"{obj}{change['mode']} vs {change['baseline']}: {numbers}")
    statuses = ", ".join(f"{c['object'] + '/' if c['object'] != '-' else ''}{c['mode']} {c['status']}"
                         for c in comparison["cells"])
    print(f"{statuses}; wrote {out}/comparison.md")
    return 0
