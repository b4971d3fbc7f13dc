"""`hybridtree validate TREE [--object NAME]`: check a tree before anything runs."""

from __future__ import annotations

import argparse
import os
import sys

from executive.errors import ValidationError


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "validate",
        help="check a tree file (and object file) without running it",
        description="Check a tree file without running anything. Exit 0 if valid; otherwise print "
        "one line per "
        "problem as FILE:LINE:COL: error: MESSAGE (hint: ...) and exit 1.",
    )
    p.add_argument("tree", metavar="TREE", nargs="+", help="tree YAML file(s), e.g. trees/cutting.yaml")
    p.add_argument(
        "--object", metavar="NAME", help="merge objects/NAME.yaml (next to the tree) into the tree"
    )
    add_models_option(p)
    p.set_defaults(run=run)


def add_models_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--models", metavar="DIR", action="append", default=[],
                   help="a model folder searched first (repeatable): model TASK/NAME is DIR/NAME.npz there, "
                        "e.g. the folder `hybridtree train TASK --out DIR` wrote")


def use_model_folders(folders: list[str]) -> bool:
    """Search `--models` folders first; False (after an error on stderr) if one is not a folder."""
    from skills.model_store import model_store

    for folder in folders:
        if not os.path.isdir(folder):
            print(f"error: --models {folder}: no such folder (hint: give the folder holding the .npz "
                  "model files)", file=sys.stderr)
            return False
    model_store().search_first(folders)
    return True


def print_problems(tree: str, exc: ValidationError, outcome: str = "") -> None:
    """Print every problem to stderr, then `TREE: N problems found` followed by `outcome`."""
    for problem in exc.problems:
        print(problem, file=sys.stderr)
    count = len(exc.problems)
    print(f"{tree}: {count} problem{'s' if count != 1 else ''} found{outcome}", file=sys.stderr)


def load_or_report(tree: str, object_name: str | None):
    """The loaded TreeDoc, or None after printing every problem to stderr."""
    from executive.loader import load_tree

    try:
        return load_tree(tree, object_name)
    except ValidationError as exc:
        print_problems(tree, exc)
        return None


def run(args: argparse.Namespace) -> int:
    if not use_model_folders(args.models):
        return 2
    failed = 0
    for tree in args.tree:
        doc = load_or_report(tree, args.object)
        if doc is None:
            failed += 1
            continue
        print(
            f"{tree}: valid ({len(doc.nodes())} nodes)"
            + (f", object {doc.object_name}" if doc.object_name else "")
        )
    return 1 if failed else 0
