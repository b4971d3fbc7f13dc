"""`hybridtree bench TASK`: the wall-time split of a real (short) run adds up to the run's wall time."""

from __future__ import annotations

import pytest

from executive.cli import main
from executive.loader import load_tree

pytest.importorskip("sim.session")

TREE = """
name: hold_still
scene: table
controller: {mode: cartesian}
max_time_s: 2
root: {sequence: [{wait: 0.3}, {succeed: {name: done}}]}
"""


def test_wall_split_adds_up_to_the_run_wall_time(tmp_path):
    from executive.bench.task import CATEGORIES, measure_run

    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    split, floor_us = measure_run(load_tree(str(tree)), None, 0, None)
    assert split.status == "SUCCESS" and split.sim_s == pytest.approx(0.3)
    assert split.steps == 300 and floor_us > 0 and split.floor_after_us > 0
    assert set(split.seconds) == set(CATEGORIES)
    assert all(v >= 0 for v in split.seconds.values())
    assert sum(split.seconds.values()) == pytest.approx(split.wall_s, rel=1e-6)
    assert split.seconds["physics + controller"] > split.seconds["tree ticks"] > 0
    assert split.seconds["task model"] == split.seconds["rendering"] == 0.0  # no task model, no camera


def test_bench_of_a_task_prints_the_factor_and_the_target(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    assert main(["bench", "cutting", "--tree", str(tree)]) == 0
    out = capsys.readouterr().out
    rows = [line.split()[:3] for line in out.splitlines() if line.startswith("hold_still")]
    assert rows[:2] == [["hold_still", "(cold)", "SUCCESS"], ["hold_still", "SUCCESS", "0.30"]]
    assert "target real-time factor >= 2x" in out
    assert main(["bench", "cutting", "--tree", str(tmp_path / "missing.yaml")]) == 2
    assert "tree file not found" in capsys.readouterr().err


def test_bench_ticks_at_the_rate_asked_and_judges_the_target_asked(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    assert main(["bench", "cutting", "--tree", str(tree), "--no-warmup", "--tick-hz", "1000",
                 "--target", "1e6"]) == 0
    out = capsys.readouterr().out
    assert "tick rate 1000 Hz" in out
    assert "target real-time factor >= 1e+06x" in out and "MISSED" in out
    with pytest.raises(SystemExit):
        main(["bench", "cutting", "--tree", str(tree), "--tick-hz", "5000"])
    assert "the tree ticks at most once per control step" in capsys.readouterr().err


def test_objects_none_runs_a_tree_with_objects_next_to_it_once(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    (tmp_path / "objects").mkdir()
    (tmp_path / "objects" / "carrot.yaml").write_text("description: an object the tree does not use\n")
    assert main(["bench", "cutting", "--tree", str(tree), "--objects", "none", "--no-warmup"]) == 0
    rows = [line.split()[0] for line in capsys.readouterr().out.splitlines() if " SUCCESS " in line]
    assert rows == ["hold_still"]


def test_repeat_judges_each_objects_fastest_run(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    assert main(["bench", "cutting", "--tree", str(tree), "--no-warmup", "--repeat", "2"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.startswith("hold_still ")]
    rows = [row for row in rows if row[1] == "SUCCESS"]  # the runs, not their wall time split
    assert len(rows) == 2
    fastest = max(float(row[4].rstrip("x")) for row in rows)
    assert f"fastest of 2 runs per object: hold_still {fastest:.2f}x" in out
    assert f"(wall clock, every object's fastest run): slowest {fastest:.2f}x" in out
    with pytest.raises(SystemExit):
        main(["bench", "cutting", "--tree", str(tree), "--repeat", "0"])
    assert "must be 1 or more" in capsys.readouterr().err
