"""Checked types for the numeric command-line options shared by several commands (argparse `type=`),
so that a bad value stops the command before anything is opened, with the same message everywhere."""

from __future__ import annotations

import argparse
import math

from executive.loader import MAX_TICK_HZ


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_seconds(text: str) -> float:
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive time in s, got {text}")
    return value


def tick_rate_hz(text: str) -> float:
    value = _number(text)
    if not 0 < value <= MAX_TICK_HZ:
        raise argparse.ArgumentTypeError(
            f"must be in (0, {MAX_TICK_HZ:g}] Hz (the tree ticks at most once per control step), got {text}")
    return value


def tick_rate_problem(tick_hz: float, max_time_s: float) -> str | None:
    """Why a run at `tick_hz` with limit `max_time_s` could not tick even once, or None."""
    if tick_hz * max_time_s < 1.0:
        return (f"--tick-hz {tick_hz:g} does not tick even once in {max_time_s:g} s of run time "
                f"(hint: at least 1 / max_time_s = {1.0 / max_time_s:g} Hz)")
    return None


def seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {text}")
    return value
