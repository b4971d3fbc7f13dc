"""Live progress: what a run prints (detections, decisions, fallbacks with their cause, verdicts, the
final reason), per-item progress with the time left, and runs unchanged by watching them."""

from __future__ import annotations

import io

import fake_skills  # noqa: F401

from executive.clock import ManualClock
from executive.execute import execute
from executive.loader import load_tree
from executive.progress import ItemProgress, RunProgress, final_line
from executive.runner import Progress
from executive.testing import ScriptedRobot

ENTRIES = [
    {"tick": 1, "t": 0.0, "blackboard": {"target": {"class": "carrot", "confidence": 0.97,
                                                    "centre_m": [0.5, 0.02, 0.01]}}},
    {"tick": 2, "t": 0.01, "events": [
        {"kind": "strategy_decision", "node": "cut", "ranked": ["saw", "chop"],
         "reasons": ["target.class = carrot -> [saw, chop]"]},
        {"kind": "strategy_attempt", "node": "cut", "strategy": "saw", "attempt": 1}], "strategy": "saw"},
    {"tick": 300, "t": 2.99, "events": [
        {"kind": "monitor", "node": "cut/saw", "verdict": "abort", "condition": "force_above",
         "reason": "force (norm) 85.0 N > 80 N"},
        {"kind": "halted", "node": "cut/saw/sequence/saw", "cause": "force (norm) 85.0 N > 80 N"},
        {"kind": "strategy_result", "node": "cut", "strategy": "saw", "status": "FAILURE",
         "why": "abort: force (norm) 85.0 N > 80 N"},
        {"kind": "strategy_attempt", "node": "cut", "strategy": "chop", "attempt": 2,
         "after": "saw failed"}], "strategy": "chop"},
]


def test_a_run_reports_what_it_detected_decided_and_why_it_fell_back():
    out = io.StringIO()
    live = RunProgress(60.0, stream=out)
    for entry in ENTRIES:
        live.entry(entry)
    live.tick(Progress(3.0, "cutting/cut/chop/sequence/above_cut", "chop"))
    live.close()
    lines = out.getvalue().splitlines()
    assert "detected target: carrot (0.97) at [0.5, 0.02, 0.01]" in lines[0]
    decision = "decision: cut: strategy_decision: ranked saw, chop (target.class = carrot -> [saw, chop])"
    assert decision in lines[1]
    assert any("cut/saw: monitor: abort: force (norm) 85.0 N > 80 N" in line for line in lines)
    assert any("fallback: cut tries chop (attempt 2) after saw failed" in line for line in lines)
    assert not any("halted" in line for line in lines)
    assert lines[-1].startswith("  t =    3.00 / 60 s") and "cutting/cut/chop/sequence/above_cut" in lines[-1]
    assert "x real time" in lines[-1] and "strategy chop" in lines[-1]


def test_on_a_terminal_a_bar_shows_the_simulated_time():
    out = io.StringIO()
    live = RunProgress(60.0, stream=out, terminal=True)
    for entry in ENTRIES:
        live.entry(entry)
    live.close()
    text = out.getvalue()
    assert "/60 s simulated" in text and "detected target: carrot" in text


def test_the_final_line_says_why_a_run_failed():
    report = {"status": "FAILURE", "reason": "all ranked strategies failed: saw",
              "attempts": [{"strategy": "saw", "status": "FAILURE",
                            "reason": "abort: force (norm) 85.0 N > 80 N"}]}
    assert final_line(report) == ("FAILURE (all ranked strategies failed: saw; "
                                  "saw FAILURE: abort: force (norm) 85.0 N > 80 N)")
    assert final_line({"status": "SUCCESS", "reason": "", "attempts": []}) == "SUCCESS"


def test_item_progress_gives_the_time_left():
    out = io.StringIO()
    live = ItemProgress(3, "runs", stream=out)
    for name in ("a", "b", "c"):
        live.step(f"{name}: SUCCESS")
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("a: SUCCESS  [1/3, ") and lines[0].endswith(" left]")
    assert lines[-1] == "c: SUCCESS  [3/3, done]"


def _run(tmp_path, watched: bool) -> tuple[dict, list]:
    tree = tmp_path / "t.yaml"
    tree.write_text("max_time_s: 2\nroot:\n  sequence:\n    - fake_cut: {ticks: 20}\n"
                    "    - monitor: {abort_if: [{force_above: 5}], child: {fake_cut: {ticks: 500}}}\n")
    clock = ManualClock()
    robot = ScriptedRobot(clock)
    entries: list = []
    live = RunProgress(2.0, stream=io.StringIO())
    report = execute(load_tree(tree), robot=robot, clock=clock,
                     progress=live.tick if watched else None,
                     observers=[entries.append, *([live.entry] if watched else [])])
    report.pop("wall_time_s")
    return report, entries


def test_watching_a_run_does_not_change_it(tmp_path):
    assert _run(tmp_path, watched=True) == _run(tmp_path, watched=False)
