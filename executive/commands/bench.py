"""`hybridtree bench TARGET [ARGS...]`: run a benchmark (see `executive.bench`)."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    from executive.bench import targets

    names = targets()
    p = subparsers.add_parser(
        "bench",
        help="run a benchmark and print measured numbers",
        description="Run a benchmark; each prints measured numbers and ratios against a reference "
        "measured in the "
        "same run. Targets: " + ", ".join(names) + ". Pass `--help` after the target for its own options.",
    )
    p.add_argument("target", metavar="TARGET", choices=names, help="one of: " + ", ".join(names))
    p.add_argument("args", nargs=argparse.REMAINDER, help="arguments passed to the benchmark")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executive.bench import run_target

    return run_target(args.target, list(args.args))
