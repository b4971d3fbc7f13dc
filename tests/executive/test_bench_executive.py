"""`hybridtree bench executive --loading-only`: the tree-loading line alone, as the full bench ends."""

from __future__ import annotations

import re

from executive.cli import main


def test_loading_only_prints_the_loading_line_alone(capsys):
    assert main(["bench", "executive", "--loading-only"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1, lines
    match = re.fullmatch(r"tree loading \(load_tree: YAML with marks, parsing, validation\), 2001 nodes: "
                         r"(\d+\.\d{3}) ms per node \(target <= 0\.1 ms\)", lines[0])
    assert match and float(match.group(1)) > 0
