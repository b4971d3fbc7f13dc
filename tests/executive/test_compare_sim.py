"""End to end: `hybridtree compare` of a shortened reach tree under hic and lic in MuJoCo (no doubles)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from markdown_tables import markdown_table

from executive.cli import main
from executive.metrics import compute_metrics, overall_rms

pytest.importorskip("sim.session")

SHORT_REACH = """
name: short_reach
scene: cutting_board
tick_hz: 100
max_time_s: 10
controller: {mode: cartesian}
root:
  sequence:
    children:
      - approach: {name: above_board, to: [0.5, 0.0, 0.25], orientation: [0.0, 1.0, 0.0, 0.0]}
      - approach: {name: left_front, to: [0.55, 0.05, 0.18]}
"""


@pytest.mark.slow
def test_compare_reach_under_hic_and_lic(tmp_path, capsys):
    tree = tmp_path / "short_reach.yaml"
    tree.write_text(SHORT_REACH)
    out = tmp_path / "cmp"
    assert main(["compare", str(tree), "--modes", "hic,lic", "--out", str(out), "--quiet"]) == 0
    assert "lic vs hic" in capsys.readouterr().out
    reports = {}
    for mode in ("hic", "lic"):
        folder = out / mode
        names = {p.name for p in folder.iterdir()}
        assert {"report.json", "trace.jsonl", "timeseries.npz", "position.png"} <= names
        reports[mode] = json.loads((folder / "report.json").read_text())
        assert reports[mode]["mode"] == mode and reports[mode]["status"] == "SUCCESS"
        # the report's metrics are the timeseries' metrics
        with np.load(folder / "timeseries.npz") as ts:
            energy_J = compute_metrics(dict(ts))["energy_J"]
        assert energy_J == pytest.approx(reports[mode]["metrics"]["energy_J"])
    # the controller really differed: constant stiffness 3000 vs 300 N/m
    with np.load(out / "hic" / "timeseries.npz") as hic, np.load(out / "lic" / "timeseries.npz") as lic:
        assert hic["K"][-1, 0, 0] == pytest.approx(10 * lic["K"][-1, 0, 0])
    markdown = (out / "comparison.md").read_text()
    rows = {r["mode"]: r for r in markdown_table(markdown, "Runs")}
    for mode, report in reports.items():
        m, row = report["metrics"], rows[mode]
        assert float(row["energy [J]"]) == pytest.approx(m["energy_J"], rel=1e-3)
        assert float(row["torque RMS [N m]"]) == pytest.approx(overall_rms(m["torque_rms_Nm"]), rel=1e-3)
        assert float(row["torque rate RMS [N m/s]"]) == pytest.approx(m["torque_rate_rms_Nm_s"], rel=1e-3)
        assert float(row["joint acc RMS [rad/s^2]"]) == pytest.approx(m["joint_acc_rms"], rel=1e-3)
        assert float(row["sim time [s]"]) == pytest.approx(report["sim_time_s"], rel=1e-3)
    comparison = json.loads((out / "comparison.json").read_text())
    change = comparison["relative_change"][0]
    assert (change["mode"], change["baseline"]) == ("lic", "hic")
    hic_m, lic_m = reports["hic"]["metrics"], reports["lic"]["metrics"]
    for key in ("energy_J", "torque_rate_rms_Nm_s", "joint_acc_rms"):
        expected = 100.0 * (lic_m[key] - hic_m[key]) / hic_m[key]
        assert change["change_pct"][key] == pytest.approx(expected, rel=1e-9)
    changes = markdown_table(markdown, "Relative change")
    assert changes[0]["energy"] == f"{change['change_pct']['energy_J']:+.1f} %"
    for name in ("fig6_interaction_force.png", "fig7_joint_torques.png", "fig8_position_stiffness.png",
                 "fig9_power_energy.png", "fig10_torque_rate_acceleration.png"):
        assert (out / "plots" / name).stat().st_size > 5000
