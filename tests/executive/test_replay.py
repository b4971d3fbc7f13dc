"""`hybridtree replay`: the event timeline and node statuses read back from a run's trace."""

from __future__ import annotations

import fake_skills  # noqa: F401

from executive.cli import main
from executive.execute import execute
from executive.loader import load_tree
from executive.replay import read_trace, statuses_at
from executive.testing import ScriptedRobot

TREE = """
root:
  sequence:
    - fake_detect: {out: target, label: potato, width_m: 0.02}
    - strategy_selector:
        name: cut
        decide: {on: target.width_m, threshold: 0.05, below: [slice, saw], above: [saw]}
        strategies:
          slice: {monitor: {abort_if: [{force_above: 0.1}], child: {fake_cut: {ticks: 5}}}}
          saw: {fake_cut: {ticks: 3}}
"""


def _run(tmp_path):
    tree = tmp_path / "tree.yaml"
    tree.write_text(TREE)
    out = tmp_path / "run"
    robot = ScriptedRobot()
    robot.set_force([0.0, 0.0, 1.0])  # above 0.1 N: the slice monitor aborts on its first tick
    report = execute(load_tree(tree), robot=robot, out_dir=str(out))
    return out, report


def test_replay_prints_the_timeline_and_final_statuses(tmp_path, capsys):
    out, report = _run(tmp_path)
    assert report["status"] == "SUCCESS" and report["strategy"] == "saw"
    assert main(["replay", str(out)]) == 0
    text = capsys.readouterr().out
    assert "sequence/cut: strategy_decision: ranked slice, saw (target.width_m = 0.02 < 0.05: below)" in text
    assert "sequence/cut/slice: monitor: abort: force (norm) 1.0 N > 0.1 N" in text
    assert "sequence/cut: strategy_attempt: attempt 2: saw after slice failed" in text
    assert "node statuses at t = 0.020 s (tick 3, strategy saw):" in text
    assert "      saw: SUCCESS" in text


def test_statuses_at_a_time_and_only_some_events(tmp_path, capsys):
    out, _ = _run(tmp_path)
    statuses, entry = statuses_at(read_trace(str(out)), 0.01)
    assert entry["tick"] == 2 and statuses["sequence/cut/saw"] == "RUNNING"
    assert main(["replay", str(out / "trace.jsonl"), "--events", "monitor", "--at", "0"]) == 0
    text = capsys.readouterr().out
    assert "strategy_decision" not in text and "monitor: abort" in text


def test_replay_of_a_missing_or_broken_trace_is_a_clear_error(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "nothing")]) == 1
    assert "no such run folder or trace file" in capsys.readouterr().err
    bad = tmp_path / "trace.jsonl"
    bad.write_text('{"tick": 1, "t": 0.0, "status": {}}\nnot json\n')
    assert main(["replay", str(bad)]) == 1
    assert f"{bad}:2: not a JSON trace entry" in capsys.readouterr().err


def test_an_event_kind_the_trace_does_not_have_is_pointed_out(tmp_path, capsys):
    out, _ = _run(tmp_path)
    assert main(["replay", str(out), "--events", "monitr"]) == 0
    err = capsys.readouterr().err
    assert "no 'monitr' events in this trace (did you mean 'monitor'?" in err

