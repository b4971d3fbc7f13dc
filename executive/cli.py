"""The `hybridtree` command line: one module per command in `executive.commands`."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from executive import __version__
from executive.commands import COMMAND_MODULES
from executive.termination import Terminated, raise_if_requested, stop_on_signals


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hybridtree",
        description="Run contact-rich manipulation tasks from YAML hybrid trees (strategy selector, "
        "condition "
        "monitors, learned skills) on a shared impedance controller, in MuJoCo simulation by default.",
    )
    parser.add_argument("--version", action="version", version=f"hybridtree {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        with stop_on_signals():
            try:
                return int(args.run(args) or 0)
            except Exception as exc:
                raise_if_requested(exc)  # the signal, turned into an error by a library on the way
                raise
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`hybridtree nodes --markdown | head`)
        _discard_stdout()
        return 141
    except Terminated:
        print("terminated", file=sys.stderr)
        return 143


def _discard_stdout() -> None:
    """Send what is left of stdout nowhere, so the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
