"""`hybridtree segment DEMOS_DIR --out TREE [--models DIR] [--plots DIR]`: segment whole-task
demonstrations into states and write the fsm tree that runs them, with the states' model files (paper 003)."""

from __future__ import annotations

import argparse
import os
import sys
import time


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "segment",
        help="segment whole-task demonstrations into states and write the fsm tree and its models",
        description="Align the demonstrations in DEMOS_DIR (DTW), extract per time window the reference "
        "frame and the variable of interest per axis (paper 003), cut them into states, fit each state's "
        "models (stable DS for reaching, force and lambda GMRs in contact) into the task's models folder, "
        "and write an editable fsm tree. Nothing is written unless the tree validates.",
    )
    p.add_argument("demos", metavar="DEMOS_DIR", help="folder of demonstration .npz files of one task")
    p.add_argument("--out", metavar="TREE", required=True,
                   help="tree YAML file to write, e.g. trees/grating.yaml")
    p.add_argument("--models", metavar="DIR",
                   help="write the model files here instead of the task's models folder (which holds the "
                        "shipped models); run the tree with `hybridtree run TREE --models DIR`")
    p.add_argument("--plots", metavar="DIR", help="also write segmentation.png and criteria.png here")
    p.add_argument("--adaptive", action="store_true",
                   help="adaptive time windows (epsilon = |var_tw - var_ts|)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executive.errors import ValidationError
    from executive.loader import load_tree
    from executive.segment import SegmentError, segment_folder, write_result
    from skills.learning.demonstration import DemonstrationError
    from skills.learning.segmentation import SegmentationError, SegmentationParams

    if args.models:
        from skills.model_store import model_store

        if os.path.exists(args.models) and not os.path.isdir(args.models):
            print(f"error: --models {args.models}: not a folder (hint: give a folder for the model "
                  "files; it is created if missing)", file=sys.stderr)
            return 2
        model_store().search_first([args.models])  # the new tree validates against the new models
    started = time.perf_counter()
    try:
        result = segment_folder(args.demos, SegmentationParams(adaptive=args.adaptive))
    except (SegmentError, SegmentationError, DemonstrationError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    took = time.perf_counter() - started

    staged: list[str] = []

    def validate(path) -> None:
        staged.append(str(path))
        load_tree(path)

    try:
        written = write_result(result, args.out, validate, models_dir=args.models)
    except ValidationError as exc:
        for problem in exc.problems:  # reported at the tree's name, not at its staged copy
            print(str(problem).replace(staged[-1], args.out) if staged else problem, file=sys.stderr)
        print(f"{args.out}: {len(exc.problems)} problem(s) found; nothing written", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"error: cannot write {args.out}: {exc}", file=sys.stderr)
        return 1
    for m, name in zip(result.states, result.state_names, strict=True):
        s = m.state
        voi = ", ".join(f"{'xyz'[d]}: {v}" for d, v in enumerate(s.variables))
        print(f"state {s.index + 1} {name}: frame {s.frame}; {voi}")
    print(f"segmented {len(result.demos)} demonstrations into {len(result.states)} states in {took:.1f} s; "
          f"wrote {args.out} and {len(written) - 1} model files"
          + (f" in {args.models} (run with --models {args.models})" if args.models else ""))
    if args.plots:
        from executive.segment_plots import write_segmentation_plots
        from skills.learning.segmentation import DemoData

        data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()})
                for d in result.demos]
        dt = float(result.demos[0].t[1] - result.demos[0].t[0])
        names = write_segmentation_plots(result.segmentation, data, dt, args.plots)
        print(f"plots: {', '.join(f'{args.plots}/{n}' for n in names)}")
    return 0
