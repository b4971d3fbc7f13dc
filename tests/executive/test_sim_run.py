"""End to end: `hybridtree run` on the MuJoCo simulation (no test doubles)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from executive.cli import main

pytest.importorskip("sim.session")

TREE = """
name: hold_still
scene: table
controller: {mode: cartesian}
max_time_s: 2
root:
  monitor:
    abort_if: [{force_above: 50}]
    child: {sequence: [{wait: 0.3}, {succeed: {name: done}}]}
"""


@pytest.mark.slow
def test_run_in_simulation_writes_report_trace_timeseries_and_plots(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    out = tmp_path / "run"
    assert main(["run", str(tree), "--out", str(out), "--seed", "1"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert (report["status"], report["mode"], report["seed"]) == ("SUCCESS", "cartesian", 1)
    assert report["sim_time_s"] == pytest.approx(0.3)
    ts = np.load(out / "timeseries.npz")
    assert ts["t"][-1] == pytest.approx(0.3, abs=2e-3) and ts["tau"].shape[1] == 7
    assert report["metrics"]["tracking_rms_m"] < 0.01  # holding still at the start pose
    assert len((out / "trace.jsonl").read_text().splitlines()) == report["ticks"] == 31
    assert {"position.png", "stiffness.png", "torques.png"} <= {p.name for p in out.iterdir()}
    assert "SUCCESS" in capsys.readouterr().out


@pytest.mark.slow
def test_unknown_mode_is_rejected_before_anything_runs(tmp_path, capsys):
    tree = tmp_path / "hold_still.yaml"
    tree.write_text(TREE)
    assert main(["run", str(tree), "--mode", "turbo", "--out", str(tmp_path / "run")]) == 2
    assert "unknown controller mode 'turbo'" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
