"""The small command-line items: the bench extra, a closed pipe, the complete `nodes --markdown`,
`replay --at`, halt causes, pixel keys of a detection's image box and `--version`."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import fake_skills  # noqa: F401
import pytest

from executive import __version__
from executive.cli import main
from executive.replay import describe_event
from executive.testing import Harness

ROOT = Path(__file__).resolve().parents[2]


def test_bench_learning_names_the_bench_extra_when_a_reference_is_missing(monkeypatch, capsys):
    from executive.bench import learning

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "gmr" else real(name, *a))
    assert main(["bench", "learning", "--quick"]) == 3
    err = capsys.readouterr().err
    assert "gmr" in err and "pip install -e '.[bench]'" in err and "Traceback" not in err
    extra = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["bench"]
    named = {line.split(">")[0].split("=")[0] for line in extra}
    assert set(learning.REFERENCES.values()) | set(learning.LASA_REFERENCES.values()) <= named


def test_a_closed_pipe_ends_quietly():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "nodes", "--markdown"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.readline()
    proc.stdout.close()  # as `| head -1` does
    err = proc.stderr.read().decode()
    # 0 when the whole output fitted into the pipe before the reader left (as for any program), 141
    # when a write met the closed pipe; never a traceback
    assert proc.wait(timeout=60) in (0, 141)
    assert err == ""


class _ClosedPipe:
    """Test double of a stdout whose reader has gone away."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self):
        pass

    def fileno(self):
        raise OSError("no file")


def test_a_write_into_a_closed_pipe_exits_141_without_a_traceback(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    assert main(["nodes", "--markdown"]) == 141
    assert capsys.readouterr().err == ""


def test_nodes_markdown_lists_every_skill_with_its_parameters(capsys):
    from skills.base import registered_skills

    assert main(["nodes", "--markdown"]) == 0
    out = capsys.readouterr().out
    assert "| skill | what it does |" in out
    for name, skill in registered_skills().items():
        row = next(line for line in out.splitlines() if line.startswith(f"| `{name}` |"))
        assert all(f"`{p.name}`" in row for p in skill.params), row


def _trace(tmp_path) -> Path:
    entries = [{"tick": i + 1, "t": t, "status": {"root": "RUNNING"},
                "events": [{"kind": "skill_failed", "node": "root/a", "reason": f"event at {t}"}]}
               for i, t in enumerate((0.0, 0.5, 1.0))]
    (tmp_path / "trace.jsonl").write_text("".join(json.dumps(e) + "\n" for e in entries))
    return tmp_path


def test_replay_at_shows_the_events_up_to_that_time(tmp_path, capsys):
    assert main(["replay", str(_trace(tmp_path)), "--at", "0.6"]) == 0
    out = capsys.readouterr().out
    assert "event at 0.5" in out and "event at 1.0" not in out and "past the end" not in out


def test_replay_at_past_the_end_says_so(tmp_path, capsys):
    assert main(["replay", str(_trace(tmp_path)), "--at", "5"]) == 0
    out = capsys.readouterr().out
    assert "event at 1.0" in out
    assert "t = 5 s is past the end of the run (last tick 3 at t = 1.000 s)" in out


def test_a_halt_records_its_cause():
    h = Harness(ROOT / "tests" / "trees" / "monitor_force.yaml")
    h.tick()
    h.robot.set_force([0.0, 30.0, -65.0])
    h.tick()
    (halted,) = h.events("halted")
    assert halted["cause"] == "force (norm) 71.6 N > 60 N"
    assert "reason" not in halted  # the strategy's and the run's reasons stay the monitor's
    assert describe_event(halted) == "sequence/guarded_cut/fake_cut: halted: force (norm) 71.6 N > 60 N"
    assert describe_event({"kind": "halted", "node": "a"}) == "a: halted: no cause recorded"


def test_a_halt_at_the_run_time_limit_says_so(tmp_path):
    from executive.builder import build_tree
    from executive.clock import ManualClock
    from executive.loader import load_tree
    from executive.runner import Runner
    from executive.testing import ScriptedRobot

    tree = tmp_path / "t.yaml"
    tree.write_text("max_time_s: 0.05\nroot: {fake_cut: {ticks: 100}}\n")
    clock = ManualClock()
    robot = ScriptedRobot(clock)
    entries = []
    built = build_tree(load_tree(tree), clock=clock, robot=robot)
    result = Runner(built, clock, trace_sink=entries.append).run()
    assert result.status == "TIMEOUT"
    halted = [e for entry in entries for e in entry.get("events", []) if e["kind"] == "halted"]
    assert [e["cause"] for e in halted] == ["max_time_s = 0.05 s of run time reached"]


def test_detection_box_px_has_pixel_keys():
    from perception.boxes import OrientedBox
    from perception.detection.result import Detection

    record = Detection("carrot", 0.9, OrientedBox(320.0, 240.0, 80.0, 20.0, 0.1)).as_dict()
    assert record["box_px"] == {"x_px": 320.0, "y_px": 240.0, "w_px": 80.0, "h_px": 20.0, "theta_rad": 0.1}


def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"hybridtree {__version__}"
