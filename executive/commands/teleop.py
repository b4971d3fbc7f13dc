"""`hybridtree teleop TREE --device keyboard|spacemouse|script [--record DIR]`: teleoperate the robot
in the tree's simulated scene; the tree itself runs in autonomous mode (button 1)."""

from __future__ import annotations

import argparse
import os
import sys

from executive.commands import options
from executive.commands.validate import load_or_report

DEVICES = ("keyboard", "spacemouse", "script")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "teleop",
        help="teleoperate the robot in the tree's scene (keyboard, 3D mouse or a scripted operator) and "
        "record demonstrations",
        description="Open TREE's scene and drive the robot's impedance equilibrium with an input device "
        "(paper 001: twist -> displacement, two buttons: 1 teleoperation <-> autonomous (the tree runs), "
        "2 collaboration on/off). The terminal panel shows the contact force, stiffness and damping; "
        "Tab/Shift-Tab select a parameter, +/- scale it, 0 zeroes it. Keyboard: w/s a/d r/f move along "
        "x/y/z, i/k j/l u/o turn about x/y/z, x quits. --record DIR writes DIR/NAME.npz (demonstration) "
        "and DIR/NAME.inputs.npz (the inputs, replayable with --device script --script).",
    )
    p.add_argument("tree", metavar="TREE", help="tree YAML file, e.g. trees/layup.yaml")
    p.add_argument("--device", choices=DEVICES, default="keyboard", help="input device (default keyboard)")
    p.add_argument(
        "--script",
        metavar="FILE",
        help="--device script: a YAML operator script or a recorded NAME.inputs.npz",
    )
    p.add_argument("--object", metavar="NAME", help="object file to merge (e.g. big_plate)")
    p.add_argument("--seed", type=options.seed, default=0, metavar="N", help="simulation seed (default 0)")
    p.add_argument("--record", metavar="DIR", help="record the session as a demonstration in DIR")
    p.add_argument("--name", default="teleop", help="recording name (default teleop)")
    p.add_argument(
        "--task", default=None, help="task named in the recording's metadata (default: the tree's name)"
    )
    p.add_argument(
        "--speed",
        type=float,
        default=0.1,
        metavar="M_S",
        help="desired-pose speed at full deflection (default 0.1 m/s)",
    )
    p.add_argument(
        "--free-axes", default="x", help="axes without stiffness in collaboration mode (default x)"
    )
    p.add_argument(
        "--max-time",
        type=options.positive_seconds,
        default=600.0,
        metavar="S",
        help="end after S s of simulated time (default 600)",
    )
    p.add_argument(
        "--fast", action="store_true", help="do not pace at real time (default for --device script)"
    )
    p.add_argument(
        "--viewer",
        choices=("auto", "on", "off"),
        default="auto",
        help="MuJoCo viewer: auto opens it where a display exists (default)",
    )
    p.set_defaults(run=run)


def _device(args: argparse.Namespace):
    if args.device == "keyboard":
        from executive.teleop.keyboard import KeyboardDevice

        return KeyboardDevice()
    if args.device == "spacemouse":
        from executive.teleop.spacemouse import SpaceMouseDevice

        return SpaceMouseDevice()
    if not args.script:
        raise ValueError("--device script needs --script FILE (a YAML operator script or NAME.inputs.npz)")
    from executive.teleop.script import ScriptedOperator

    return ScriptedOperator.load(args.script)


def run(args: argparse.Namespace) -> int:
    doc = load_or_report(args.tree, args.object)
    if doc is None:
        return 1
    if not doc.scene:
        print(f"{doc.file}:1:1: error: the tree names no scene (hint: add `scene: NAME`)", file=sys.stderr)
        return 1
    axes = tuple(a for a in args.free_axes.replace(",", "") if a)
    if not axes or any(a not in "xyz" for a in axes):
        print(f"error: --free-axes must be letters of xyz, got {args.free_axes!r}", file=sys.stderr)
        return 2
    try:
        device = _device(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from executive.builder import build_tree
    from executive.execute import model_loader
    from executive.teleop.loop import TeleopLoop, TeleopParams
    from sim.session import open_session

    viewer = args.viewer == "on" or (args.viewer == "auto" and bool(os.environ.get("DISPLAY")))
    try:
        session = open_session(
            doc.scene,
            seed=args.seed,
            controller=dict(doc.controller) or None,
            object_name=doc.object_name,
            object_values=doc.blackboard,
            viewer=viewer,
        )
    except ValueError as exc:
        device.close()
        print(f"error: cannot open scene '{doc.scene}': {exc}", file=sys.stderr)
        return 1
    try:
        built = build_tree(doc, clock=session.robot, robot=session.robot, models=model_loader())
        realtime = not args.fast and args.device != "script"
        stream = sys.stderr if sys.stderr.isatty() else None
        loop = TeleopLoop(
            session.robot,
            device,
            built,
            TeleopParams(speed_m_s=args.speed, free_axes=axes, realtime=realtime, max_time_s=args.max_time),
            tick_hz=doc.tick_hz,
            stream=stream,
        )
        record = loop.run()
    finally:
        device.close()
        session.close()
    print(
        f"teleop ended after {record.t[-1] if record.t else 0.0:.2f} s simulated "
        f"(modes used: {', '.join(sorted(set(record.mode)))}; tree: {loop.tree_status})"
    )
    if args.record:
        from executive.teleop.recorder import write_recording

        meta = {
            "task": args.task or doc.name,
            "object": doc.object_name or "",
            "source": f"teleop:{args.device}",
            "tree": doc.file,
            "scene": doc.scene,
            "seed": args.seed,
            "object_values": _plain(doc.blackboard),
        }
        path = write_recording(record, args.record, args.name, meta)
        print(f"recorded {len(record.t)} samples: {path} (+ {args.name}.inputs.npz)")
    return 0


def _plain(value):
    """Blackboard values as JSON-able plain data."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return value.tolist()
    return value
