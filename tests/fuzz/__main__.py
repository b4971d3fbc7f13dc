"""`python -m tests.fuzz [--cases N] [--seed S]`: the long fuzz run (see tests/fuzz/fuzzer.py).

Exit 0 when every case gave a located error or a valid tree within the time limit and peak memory
stayed under the limit; failures are printed with their case text (shortened)."""

from __future__ import annotations

import argparse
import sys

from tests.fuzz.fuzzer import run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.fuzz", description=__doc__)
    parser.add_argument("--cases", type=int, default=10_000, help="number of mutated trees (default 10000)")
    parser.add_argument("--seed", type=int, default=13, help="random seed of the mutations (default 13)")
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds a case may take (default 10)")
    parser.add_argument("--memory-limit-mb", type=float, default=500.0,
                        help="peak memory limit (default 500)")
    args = parser.parse_args(argv)

    def progress(done: int, summary) -> None:
        print(f"  {done} cases: {summary.counts}", file=sys.stderr, flush=True)

    summary = run(args.cases, args.seed, args.time_limit, progress)
    for index, outcome, text in summary.failures[:20]:
        print(f"case {index}: {outcome.kind} after {outcome.seconds:.2f} s\n{outcome.detail}\n"
              f"--- tree ---\n{text[:1500]}\n")
    print(f"{args.cases} cases, seed {args.seed}: {summary.counts}; slowest case {summary.slowest_s:.2f} s; "
          f"peak memory {summary.peak_memory_mb:.0f} MB; {summary.wall_s:.0f} s")
    ok = summary.failed == 0 and summary.peak_memory_mb < args.memory_limit_mb
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
