"""The `hybridtree` command line: one module per command in `executive.commands`.

Ctrl-C (SIGINT) and SIGTERM stop any command at any moment, also while it starts, with one line on
stderr and exit status 130 / 143, leaving no output half-written.
"""

from __future__ import annotations

import signal
import sys


def _early_stop(signum, frame) -> None:
    """Until the command's own handlers are installed: a signal ends the program with one line."""
    print("interrupted" if signum == signal.SIGINT else "terminated", file=sys.stderr)
    raise SystemExit(130 if signum == signal.SIGINT else 143)


if __name__ == "__main__":  # as early as possible: before the heavier imports below
    signal.signal(signal.SIGINT, _early_stop)
    signal.signal(signal.SIGTERM, _early_stop)

import argparse  # noqa: E402
import importlib  # noqa: E402
import os  # noqa: E402

from executive import __version__  # noqa: E402
from executive.commands import COMMAND_MODULES  # noqa: E402
from executive.termination import Terminated, raise_if_requested, stop_on_signals  # noqa: E402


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


def empty_options(args: argparse.Namespace) -> list[str]:
    """The options (and arguments) given an empty value (`--mode ""`), which are never meant."""
    found = []
    for key, value in vars(args).items():
        if key in ("run", "command"):
            continue
        if value == "" or (isinstance(value, list) and any(v == "" for v in value)):
            found.append(key)
    return found


def main(argv: list[str] | None = None) -> int:
    try:
        with stop_on_signals():
            try:
                parser = build_parser()
                args = parser.parse_args(argv)
                if not getattr(args, "command", None):
                    parser.print_help()
                    return 2
                empty = empty_options(args)
                if empty:
                    names = ", ".join(f"--{k.replace('_', '-')}" if k not in ("tree", "run_dir", "target")
                                      else k.upper() for k in empty)
                    print(f"error: {names}: empty value (hint: give a value, or leave the option out for "
                          f"its default)", file=sys.stderr)
                    return 2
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


def entry() -> None:
    """The `hybridtree` program: `main` with its exit status, ended with os._exit once the command is
    done and SIGINT/SIGTERM are held off: a signal that comes after the command finished (its output
    written) cannot kill the interpreter while it shuts down (exit -2 / -15), and the interpreter
    cannot re-raise an interrupt that first surfaced inside code an extension evaluated."""
    status = main()
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except BrokenPipeError:  # the reader went away before the last of the output (`... | head`)
        status = status or 141
    except (OSError, ValueError):
        pass
    os._exit(status)


if __name__ == "__main__":
    entry()
