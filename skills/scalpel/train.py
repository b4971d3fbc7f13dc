"""`hybridtree train scalpel`: fit the behaviour prior (GMR from time and material to desired
position, velocity and force) from the demonstrations; print leave-one-out fit quality.

`hybridtree train scalpel [--data DIR] [--out DIR] [--no-eval]` writes `<out>/prior.npz` (default
out: skills/scalpel/models, the model `scalpel/prior`).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

DESCRIPTION = "scalpel: GMR behaviour prior (t, material) -> desired position, velocity, force (paper 002)."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", metavar="DIR", help="demonstration folder (default: the committed data set)")
    p.add_argument("--out", metavar="DIR", help="model folder (default: skills/scalpel/models)")
    p.add_argument("--no-eval", action="store_true", help="skip the leave-one-out evaluation")


def run(args: argparse.Namespace) -> int:
    from skills.model_store import model_store
    from skills.scalpel import training
    from skills.scalpel.prior import MATERIALS, BehaviourPrior

    data_dir = Path(args.data) if args.data else training.DEFAULT_DATA_DIR
    out_dir = Path(args.out) if args.out else model_store().folders["scalpel"]
    start = time.perf_counter()
    try:
        path, gmr, demos = training.train(data_dir, out_dir)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path} (fit {time.perf_counter() - start:.2f} s)", file=sys.stderr)
    print(f"{'material':<10} {'demos':>5} {'duration s':>10} {'F_min N (x y z)':>22} {'F_max N (x y z)':>22}"
          + ("" if args.no_eval else f" {'LOO pos mm':>10} {'vel mm/s':>8} {'force N':>7}"))
    for m in MATERIALS:
        prior = BehaviourPrior(gmr, m)
        T = prior.duration_s()
        lo, hi = prior.force_bounds_N(T)
        row = (f"{m:<10} {len(demos[m]):>5} {T:>10.2f} {' '.join(f'{v:6.1f}' for v in lo):>22} "
               f"{' '.join(f'{v:6.1f}' for v in hi):>22}")
        if not args.no_eval:
            q = training.leave_one_out(demos, m)
            row += f" {q.position_rms_mm:>10.2f} {q.velocity_rms_mm_s:>8.2f} {q.force_rms_N:>7.2f}"
        print(row)
    return 0
