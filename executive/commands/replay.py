"""`hybridtree replay RUN`: a run's decisions and verdicts from its trace, and the tree at a time."""

from __future__ import annotations

import argparse
import difflib
import sys


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "replay",
        help="show a finished run's event timeline and node statuses from its trace",
        description="Read RUN/trace.jsonl (or a trace file) and print the timeline of events (strategy "
        "decisions and attempts, monitor verdicts, FSM transitions, failures), then every node's status "
        "at the end of the run or at --at.",
    )
    p.add_argument("run_dir", metavar="RUN", help="run output folder (or a trace.jsonl file)")
    p.add_argument("--at", type=float, metavar="S", help="show the node statuses at this run time in s")
    p.add_argument("--events", nargs="+", metavar="KIND", help="only these event kinds (e.g. monitor)")
    p.add_argument("--plot", metavar="OUT.png",
                   help="also draw the timeline: node statuses over time, the events, and the contact force "
                   "and stiffness beneath on the same time axis (from RUN/timeseries.npz)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executive.replay import read_trace, render_statuses, statuses_at, timeline

    try:
        entries = read_trace(args.run_dir)
    except FileNotFoundError:
        print(f"error: {args.run_dir}: no such run folder or trace file (hint: give a folder written by "
              f"`hybridtree run --out DIR`, or its trace.jsonl)", file=sys.stderr)
        return 1
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if not entries:
        print(f"error: {args.run_dir}: the trace is empty", file=sys.stderr)
        return 1
    present = {e["kind"] for entry in entries for e in entry.get("events", [])}
    for kind in args.events or []:
        if kind not in present:
            close = difflib.get_close_matches(kind, sorted(present), n=1)
            hint = f"did you mean '{close[0]}'? " if close else ""
            kinds = f"kinds in it: {', '.join(sorted(present))}" if present else "it has no events"
            print(f"warning: no '{kind}' events in this trace ({hint}{kinds})", file=sys.stderr)
    for line in timeline(entries, set(args.events) if args.events else None, until_s=args.at):
        print(line)
    if args.plot:
        from executive.timeline import write_timeline

        try:
            print(f"wrote {write_timeline(args.run_dir, args.plot)}")
        except OSError as exc:
            print(f"error: --plot {args.plot}: {exc.strerror or exc}", file=sys.stderr)
            return 1
    statuses, entry = statuses_at(entries, args.at)
    if entry is None:
        print(f"no tick at or before t = {args.at} s (the first is at {entries[0]['t']} s)")
        return 1
    strategy = f", strategy {entry['strategy']}" if entry.get("strategy") else ""
    print(f"\nnode statuses at t = {entry['t']:.3f} s (tick {entry['tick']}{strategy}):")
    for line in render_statuses(statuses):
        print("  " + line)
    return 0
