"""`hybridtree replay RUN --plot OUT.png`: node statuses over time, events, force and stiffness."""

from __future__ import annotations

import json

import numpy as np

from executive.cli import main
from executive.timeline import status_intervals

TRACE = [
    {"tick": 1, "t": 0.0, "status": {"root": "RUNNING", "root/a": "RUNNING"}, "events": []},
    {"tick": 2, "t": 0.5, "status": {"root/a": "SUCCESS", "root/b": "RUNNING"},
     "events": [{"kind": "monitor", "node": "root/b", "verdict": "abort", "reason": "force 70 N > 60 N"}]},
    {"tick": 3, "t": 1.0, "status": {"root/b": "FAILURE", "root": "FAILURE"}, "events": []},
]


def test_status_intervals_follow_the_trace_changes():
    intervals = status_intervals(TRACE, end_s=1.5)
    assert list(intervals) == ["root", "root/a", "root/b"]
    assert intervals["root"] == [(0.0, 1.0, "RUNNING"), (1.0, 1.5, "FAILURE")]
    assert intervals["root/a"] == [(0.0, 0.5, "RUNNING"), (0.5, 1.5, "SUCCESS")]
    assert intervals["root/b"] == [(0.5, 1.0, "RUNNING"), (1.0, 1.5, "FAILURE")]


def test_replay_plot_draws_a_run_folder(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    (run / "trace.jsonl").write_text("\n".join(json.dumps(e) for e in TRACE) + "\n")
    t = np.arange(0.0, 1.2, 0.001)
    np.savez(run / "timeseries.npz", t=t, F_contact=np.c_[np.zeros_like(t), np.zeros_like(t), 10 * t],
             K=np.repeat(np.eye(3)[None] * 500.0, len(t), axis=0))
    out = tmp_path / "timeline.png"
    assert main(["replay", str(run), "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert f"wrote {out}" in capsys.readouterr().out
