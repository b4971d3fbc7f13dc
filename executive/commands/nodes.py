"""`hybridtree nodes`: the reference of node types, conditions and registered skills with parameters."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "nodes",
        help="list node types, conditions and skills with their parameters",
        description="Print the tree language reference generated from the declarations: every built-in "
        "node type with its fields, every condition kind, and every registered skill with its parameters.",
    )
    p.add_argument("--markdown", action="store_true",
                   help="print the node, condition and skill tables as Markdown")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from executive.reference import (
        condition_table_markdown,
        node_table_markdown,
        reference_text,
        skill_table_markdown,
    )

    if args.markdown:
        print(node_table_markdown() + "\n\n" + condition_table_markdown() + "\n\n" + skill_table_markdown())
    else:
        print(reference_text(), end="")
    return 0
