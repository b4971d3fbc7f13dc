"""Checked types for the numeric command-line options shared by several commands (argparse `type=`),
so that a bad value stops the command before anything is opened, with the same message everywhere."""

from __future__ import annotations

import argparse
import math
import os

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


def _whole_number(text: str, minimum: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be {minimum} or more, got {text}")
    return value


def seed(text: str) -> int:
    return _whole_number(text, 0)


def positive_count(text: str) -> int:
    return _whole_number(text, 1)


def add_video_arguments(p, per_run: bool = False) -> None:
    """`--video FILE.mp4 [--video-fps N] [--video-size WxH]` (see `executive.video`); per_run: `--video`
    is a switch and every run of the command records RUN/video.mp4."""
    if per_run:
        p.add_argument("--video", action="store_true",
                       help="record every run as OUT/.../video.mp4 (see hybridtree run --video)")
    else:
        p.add_argument("--video", metavar="FILE.mp4",
                       help="record an offscreen rendering of the run with the active node, strategy and "
                       "contact force overlaid (H.264 MP4)")
    p.add_argument("--video-fps", type=float, default=25.0, metavar="N",
                   help="video frames per second of run time (default 25)")
    p.add_argument("--video-size", default="640x480", metavar="WxH",
                   help="video frame size (default 640x480)")


def video_options(args, path: str | None = None):
    """The `executive.video.VideoOptions` of `args` (None without --video); ValueError on bad values."""
    if not getattr(args, "video", None):
        return None
    path = path or args.video
    from executive.video import VideoOptions, parse_size

    if not path.lower().endswith(".mp4"):
        raise ValueError(f"--video {path}: the video is an MP4 file (hint: end the name with .mp4)")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"--video {path}: the folder {folder} does not exist (hint: create it first)")
    width, height = parse_size(args.video_size)
    return VideoOptions(path, fps=args.video_fps, width=width, height=height)


def add_rerun_argument(p) -> None:
    """`--rerun FILE.rrd` (see `executive.rerun_recording`)."""
    p.add_argument("--rerun", metavar="FILE.rrd",
                   help="record the run for the Rerun viewer (tool pose, reference, force, stiffness, camera "
                   "images, tree events on one timeline; open it with `rerun FILE.rrd`); needs "
                   "pip install -e '.[rerun]'")


def rerun_path(args) -> str | None:
    """The checked `--rerun` path (None without it); ValueError saying what is wrong."""
    path = getattr(args, "rerun", None)
    if not path:
        return None
    if not path.lower().endswith(".rrd"):
        raise ValueError(f"--rerun {path}: a Rerun recording is an .rrd file (hint: end the name with .rrd)")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"--rerun {path}: the folder {folder} does not exist (hint: create it first)")
    try:
        import rerun  # noqa: F401
    except ImportError:
        raise ValueError("--rerun needs the Rerun SDK: pip install -e '.[rerun]'") from None
    return path
