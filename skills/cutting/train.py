"""`hybridtree train cutting`: fit the cutting skills' models from the demonstrations, print fit quality.

`hybridtree train cutting [--vegetables potato,carrot] [--data DIR] [--out DIR] [--no-eval] [--workers N]`
fits the decoupled cutting model (paper 000 section 4.2) per vegetable and style, plus one pooled
model per style, writes `<out>/<name>_position.npz` and `<out>/<name>_stiffness.npz` (default out:
skills/cutting/models) and prints leave-one-out fit quality on the held-out demonstrations. The fits
and the leave-one-out folds are independent: they run on `--workers` processes (default: one per
core), and the files and the table are the same for any number of workers.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path

DESCRIPTION = ("cutting: TP-GMM position (4 components, frames start/end) and SPD-GMM stiffness "
               "(6 components, camera frame) per vegetable and style, and one pooled model per style.")


def add_arguments(p: argparse.ArgumentParser) -> None:
    from skills.workers import workers_option

    p.add_argument("--vegetables", metavar="LIST", help="comma-separated subset (default: all, plus pooled)")
    p.add_argument("--data", metavar="DIR", help="demonstration folder (default: the committed data set)")
    p.add_argument("--out", metavar="DIR", help="model folder (default: skills/cutting/models)")
    p.add_argument("--no-eval", action="store_true", help="skip the leave-one-out evaluation")
    p.add_argument("--workers", type=workers_option, default=None, metavar="N",
                   help="worker processes fitting the models and the leave-one-out folds (default: one "
                   "per core; 1: in this process); the models and the table do not depend on it")


def run(args: argparse.Namespace) -> int:
    from skills.cutting import training
    from skills.model_store import model_store
    from skills.workers import core_count

    data_dir = Path(args.data) if args.data else training.DEFAULT_DATA_DIR
    out_dir = Path(args.out) if args.out else model_store().folders["cutting"]
    vegetables = None
    if args.vegetables is not None:
        vegetables = [v.strip() for v in args.vegetables.split(",") if v.strip()]
        if not vegetables:
            print("error: --vegetables is empty (hint: name them, e.g. --vegetables potato,carrot, "
                  "or leave the option out to train all)", file=sys.stderr)
            return 2
    try:
        groups = training.groups(vegetables)
        loaded = {name: [d for v, s in members for d in training.load_group(data_dir, v, s)]
                  for name, members in groups.items()}
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    workers = getattr(args, "workers", None) or core_count()
    if not args.no_eval:
        print("leave-one-out fit quality (held-out demonstration reproduced from its own frames):")
        print(f"{'model':<16} {'demos':>5} {'pos RMS mm':>10} {'max mm':>7} {'lowest mm':>9} "
              f"{'K dist':>7} {'K rel err':>9}")
    sys.stdout.flush()  # before the workers start
    live = args.item_progress(len(loaded), "models") if getattr(args, "item_progress", None) else None
    try:
        _train(loaded, out_dir, args.no_eval, live, workers)
    finally:
        if live is not None:
            live.close()
    return 0


def _timed_fit(demos: list) -> tuple:
    """A group's models and the seconds their fit took."""
    from skills.cutting import training

    start = time.perf_counter()
    models = training.fit_group(demos)
    return models, time.perf_counter() - start


def _train(loaded: dict, out_dir: Path, no_eval: bool, live, workers: int) -> None:
    """Fit and write each group's model (and its leave-one-out quality unless `no_eval`), in group
    order; the fits and folds of all groups run on `workers` processes meanwhile."""
    from skills.cutting import training
    from skills.workers import ordered_results

    calls = []
    for demos in loaded.values():
        calls.append((_timed_fit, (demos,)))
        if not no_eval:
            calls += [(training.fold_errors, (demos, i)) for i in range(len(demos))]
    with contextlib.closing(ordered_results(calls, workers)) as results:
        for name, demos in loaded.items():
            models, fit_s = next(results)
            paths = training.save_group(models, name, out_dir)
            if not no_eval:
                q = training.fit_quality([next(results) for _ in demos])
                print(f"{name:<16} {len(demos):>5} {q.position_rms_mm:>10.1f} {q.position_rms_mm_max:>7.1f} "
                      f"{q.end_point_error_mm:>9.1f} {q.stiffness_distance:>7.3f} "
                      f"{q.stiffness_rel_error:>9.3f}")
            line = f"  wrote {', '.join(str(p) for p in paths)} (fit {fit_s:.2f} s)"
            if live is not None:
                live.step(line)
            else:
                print(line, file=sys.stderr)
