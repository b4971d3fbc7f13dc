"""`hybridtree show TREE [--object NAME] [--format text|dot|svg|png] [--out FILE]`."""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys

from executive.commands.validate import load_or_report


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "show",
        help="print a tree as text or write a diagram",
        description="Print the tree (node types, names, key parameters, strategy table, FSM states) "
        "as text, or "
        "write a diagram: DOT always; SVG/PNG through Graphviz's `dot` program if installed.",
    )
    p.add_argument("tree", metavar="TREE", help="tree YAML file")
    p.add_argument("--object", metavar="NAME", help="merge objects/NAME.yaml into the tree first")
    p.add_argument(
        "--format",
        choices=("text", "dot", "svg", "png", "btcpp"),
        default="text",
        help="output format (default: text); btcpp: BehaviorTree.CPP 4 XML with its TreeNodesModel, "
        "for Groot2",
    )
    p.add_argument("--out", metavar="FILE", help="write to FILE instead of stdout (required for svg/png)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    doc = load_or_report(args.tree, args.object)
    if doc is None:
        return 1
    if args.out is not None:
        from executive.output import OutputFolderError, check_output_file

        try:
            check_output_file(args.out)
            if args.format in ("svg", "png") and not shutil.which("dot"):
                check_output_file(args.out.rsplit(".", 1)[0] + ".dot")
        except OutputFolderError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    try:
        return _show(args, doc)
    except OSError as exc:
        print(f"error: --out {args.out}: cannot write ({exc.strerror or exc})", file=sys.stderr)
        return 1


def _show(args: argparse.Namespace, doc) -> int:
    from executive.show import render_dot, render_text

    if args.format == "text":
        return _emit(render_text(doc), args.out)
    if args.format == "btcpp":
        from executive.btcpp import render_btcpp

        return _emit(render_btcpp(doc), args.out)
    dot = render_dot(doc)
    if args.format == "dot":
        return _emit(dot, args.out)
    if not args.out:
        print(f"error: --format {args.format} needs --out FILE", file=sys.stderr)
        return 2
    dot_program = shutil.which("dot")
    if dot_program is None:
        dot_file = args.out.rsplit(".", 1)[0] + ".dot"
        with open(dot_file, "w", encoding="utf-8") as handle:
            handle.write(dot)
        print(
            f"error: Graphviz's `dot` program is not installed, so no {args.format.upper()} was written "
            f"(wrote the diagram as DOT to {dot_file}). Install Graphviz (e.g. `apt-get install graphviz` or "
            f"`brew install graphviz`) and run again, or convert with `dot -T{args.format} {dot_file}`.",
            file=sys.stderr,
        )
        return 3
    done = subprocess.run(
        [dot_program, f"-T{args.format}", "-o", args.out],
        input=dot.encode(),
        capture_output=True,
        check=False,
    )
    if done.returncode != 0:
        print(f"error: dot failed: {done.stderr.decode(errors='replace').strip()}", file=sys.stderr)
        return 1
    print(f"wrote {args.out}")
    return 0


def _emit(text: str, out: str | None) -> int:
    if out:
        with open(out, "w", encoding="utf-8") as handle:
            handle.write(text)
        print(f"wrote {out}")
    else:
        sys.stdout.write(text)
    return 0
