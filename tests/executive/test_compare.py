"""Comparison table, relative changes, folder handling and figures on synthetic reports and timeseries.

The end-to-end comparison in simulation is in test_compare_sim.py; here the runs are produced by
`FakeRun`, a test double that writes a report and a synthetic timeseries the way `execute` does.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from fake_runs import tree_with_objects, write_run_folder
from markdown_tables import markdown_table

from executive.compare import (
    COMPARED_METRICS,
    ComparisonError,
    ComparisonRequest,
    check_request,
    comparison_markdown,
    relative_change_pct,
    run_comparison,
    run_entry,
    summarise,
)
from executive.comparison_plots import moving_rms, write_comparison_plots
from executive.errors import ValidationError
from executive.metrics import (
    JOINT_POWER_WEIGHTS,
    compute_metrics,
    cumulative_energy_J,
    joint_acceleration_rad_s2,
    overall_rms,
    torque_rate_Nm_s,
    weighted_power_W,
)
from executive.output import MARKER

REPO = Path(__file__).resolve().parents[2]

TREE = """
name: wait_a_bit
scene: cutting_vegetable      # places objects (the runs are faked: nothing simulates)
controller: {mode: cartesian}
root: {sequence: [{wait: 0.1}, {succeed: {name: done}}]}
"""


def synthetic_timeseries(scale: float, n: int = 400, dt_s: float = 0.001) -> dict[str, np.ndarray]:
    """A smooth motion whose torques and contact force grow with `scale`."""
    t = np.arange(n) * dt_s
    phase = 2 * np.pi * t / (n * dt_s)
    q = np.outer(np.sin(phase), np.linspace(0.1, 0.7, 7))
    dq = np.gradient(q, t, axis=0)
    tau = scale * np.outer(np.cos(phase), np.linspace(1.0, 7.0, 7))
    x = np.stack([0.5 + 0.01 * np.sin(phase), np.zeros(n), 0.2 - 0.02 * t / t[-1]], axis=1)
    K = np.repeat(np.eye(3)[None] * 1000.0 * scale, n, axis=0)
    force = np.zeros((n, 3))
    force[n // 2:, 2] = scale * (1.0 + np.linspace(0.0, 4.0, n - n // 2))
    return {"t": t, "q": q, "dq": dq, "tau": tau, "x": x, "x_d": x + 1e-3, "K": K, "F_contact": force}


def report_for(ts: dict[str, np.ndarray], status: str = "SUCCESS", reason: str = "", **task) -> dict:
    metrics = compute_metrics(ts)
    metrics["task"] = task
    attempts = [{"strategy": "slice", "status": status, "reason": reason, "selector": "cut"}]
    return {"status": status, "reason": reason, "strategy": "slice", "sim_time_s": float(ts["t"][-1]),
            "wall_time_s": 0.01, "metrics": metrics, "attempts": attempts}


class FakeRun:
    """Test double for `executive.compare.simulate`: writes a run folder with a synthetic timeseries
    whose magnitude depends on the mode, and records every call."""

    SCALE = {"hic": 2.0, "aic": 1.0, "lic": 0.5}

    def __init__(self, fail_on: tuple[str, str] | None = None) -> None:
        self.calls: list[tuple[str, str, int]] = []
        self.documents: list[object] = []
        self.fail_on = fail_on

    def __call__(self, doc, mode, seed, out_dir, *, max_time_s, tick_hz):
        obj = doc.object_name or "-"
        self.calls.append((obj, mode, seed))
        self.documents.append(doc)
        if self.fail_on == (obj, mode):
            raise RuntimeError("simulated crash")
        ts = synthetic_timeseries(self.SCALE[mode] * (1.0 + 0.1 * seed))
        status = "FAILURE" if mode == "lic" else "SUCCESS"
        report = report_for(ts, status, "stalled: knife embedded" if mode == "lic" else "",
                            cut_through=mode != "lic", cut_depth_m=0.01)
        return write_run_folder(out_dir, ts, report)


@pytest.fixture
def cutting_like_tree(tmp_path: Path) -> Path:
    return tree_with_objects(tmp_path, "wait_a_bit", TREE)


# ---------------------------------------------------------------------------------------- metrics
def test_per_sample_series_are_the_ones_the_metrics_summarise():
    ts = synthetic_timeseries(1.5)
    metrics = compute_metrics(ts)
    power = weighted_power_W(ts["tau"], ts["dq"])
    assert power == pytest.approx(np.abs(ts["tau"] * ts["dq"]) @ JOINT_POWER_WEIGHTS)
    energy = cumulative_energy_J(ts["t"], power)
    assert energy[0] == 0.0 and np.all(np.diff(energy) >= 0)
    assert energy[-1] == pytest.approx(metrics["energy_J"], rel=1e-12)
    rate = torque_rate_Nm_s(ts["t"], ts["tau"])
    assert rate.shape == (len(ts["t"]) - 1, 7)
    assert np.sqrt(np.mean(rate**2)) == pytest.approx(metrics["torque_rate_rms_Nm_s"], rel=1e-12)
    acc = joint_acceleration_rad_s2(ts["t"], ts["dq"])
    assert np.sqrt(np.mean(acc**2)) == pytest.approx(metrics["joint_acc_rms"], rel=1e-12)
    assert overall_rms(metrics["torque_rms_Nm"]) == pytest.approx(np.sqrt(np.mean(ts["tau"] ** 2)), rel=1e-12)
    assert overall_rms(None) is None


def test_relative_change_is_negative_for_a_reduction_and_undefined_against_zero():
    assert relative_change_pct(48.82, 100.0) == pytest.approx(-51.18)
    assert relative_change_pct(3.0, 2.0) == pytest.approx(50.0)
    assert relative_change_pct(1.0, 0.0) is None
    assert relative_change_pct(None, 1.0) is None


# ---------------------------------------------------------------------------------------- table
def _entries(modes=("hic", "aic", "lic"), objects=("potato", "carrot"), seeds=(0,)):
    runs = []
    for obj_index, obj in enumerate(objects):
        for mode in modes:
            for seed in seeds:
                ts = synthetic_timeseries(FakeRun.SCALE[mode] * (1 + obj_index) * (1.0 + 0.1 * seed))
                status = "FAILURE" if mode == "lic" else "SUCCESS"
                report = report_for(ts, status, "stalled" if mode == "lic" else "",
                                    cut_through=mode != "lic", cut_depth_m=0.02 if mode != "lic" else 0.005)
                runs.append({"object": obj, "mode": mode, "seed": seed, "folder": f"{obj}/{mode}",
                             "status": status, "reason": report["reason"], "strategy": "slice",
                             "sim_time_s": report["sim_time_s"], "wall_time_s": 0.01,
                             "metrics": report["metrics"]})
    return runs


def test_table_numbers_are_the_reports_metrics_and_changes_follow_from_them():
    runs = _entries()
    comparison = summarise("trees/cutting.yaml", runs, ["hic", "aic", "lic"], "hic")
    rows = markdown_table(comparison_markdown(comparison), "Runs")
    assert len(rows) == 6
    for row in rows:
        entry = next(r for r in runs if r["object"] == row["object"] and r["mode"] == row["mode"])
        m = entry["metrics"]
        assert row["status"] == entry["status"]
        assert float(row["force mean [N]"]) == pytest.approx(m["force_mean_N"], rel=1e-3)
        assert float(row["force max [N]"]) == pytest.approx(m["force_max_N"], rel=1e-3)
        assert float(row["energy [J]"]) == pytest.approx(m["energy_J"], rel=1e-3)
        assert float(row["torque RMS [N m]"]) == pytest.approx(overall_rms(m["torque_rms_Nm"]), rel=1e-3)
        assert float(row["torque rate RMS [N m/s]"]) == pytest.approx(m["torque_rate_rms_Nm_s"], rel=1e-3)
        assert float(row["joint acc RMS [rad/s^2]"]) == pytest.approx(m["joint_acc_rms"], rel=1e-3)
        assert row["cut_through"] == ("yes" if entry["mode"] != "lic" else "no")
    changes = markdown_table(comparison_markdown(comparison), "Relative change")
    assert [(c["object"], c["comparison"].split(" (")[0]) for c in changes] == [
        ("potato", "aic vs hic"), ("potato", "lic vs hic"),
        ("carrot", "aic vs hic"), ("carrot", "lic vs hic")]
    for change in comparison["relative_change"]:
        mine = next(r for r in runs if r["object"] == change["object"] and r["mode"] == change["mode"])
        base = next(r for r in runs if r["object"] == change["object"] and r["mode"] == "hic")
        for key in ("force_mean_N", "force_max_N", "energy_J"):
            expected = 100.0 * (mine["metrics"][key] - base["metrics"][key]) / base["metrics"][key]
            assert change["change_pct"][key] == pytest.approx(expected, rel=1e-12)
    assert "  - slice FAILURE: stalled" in comparison_markdown(
        summarise("t.yaml", [run_entry("potato", "lic", 0, "potato/lic", report_for(
            synthetic_timeseries(1.0), "FAILURE", "stalled"))], ["lic"], "lic"))
    aic_potato = next(c for c in changes if c["object"] == "potato" and c["comparison"] == "aic vs hic")
    # aic's synthetic torques and forces are half of hic's: -50 %
    assert aic_potato["force mean"] == "-50.0 %" and aic_potato["force max"] == "-50.0 %"
    assert aic_potato["torque RMS"] == "-50.0 %"
    lic = next(c for c in changes if c["object"] == "potato" and c["comparison"].startswith("lic"))
    assert "lic FAILURE" in lic["comparison"]
    markdown = comparison_markdown(comparison)
    assert "potato / lic: FAILURE: stalled" in markdown
    assert "disagree" not in markdown


def test_a_success_that_the_simulator_contradicts_is_flagged():
    runs = _entries(modes=("hic", "aic"), objects=("potato",))
    runs[1]["metrics"]["task"].update(cut_through=False, cut_fraction=0.0)
    markdown = comparison_markdown(summarise("t.yaml", runs, ["hic", "aic"], "hic"))
    assert "- potato / aic: the tree reported SUCCESS, but the simulator's cut is not through" in markdown
    assert "- potato / hic: the tree reported" not in markdown
    runs[0]["status"] = "FAILURE"
    markdown = comparison_markdown(summarise("t.yaml", runs, ["hic", "aic"], "hic"))
    assert "- potato / hic: the tree reported FAILURE, but the simulator's cut is through" in markdown


def test_with_several_seeds_each_run_that_the_simulator_contradicts_is_flagged():
    runs = _entries(modes=("hic", "aic"), objects=("potato",), seeds=(0, 1, 2))
    hic = [r for r in runs if r["mode"] == "hic"]
    aic = [r for r in runs if r["mode"] == "aic"]
    hic[1]["status"] = "FAILURE"  # aborted, though the simulator's cut is through
    aic[2]["metrics"]["task"].update(cut_through=False, cut_fraction=0.97)  # a SUCCESS short of through
    markdown = comparison_markdown(summarise("t.yaml", runs, ["hic", "aic"], "hic"))
    assert "- potato / hic, seed 1: the tree reported FAILURE, but the simulator's cut is through" in markdown
    assert ("- potato / aic, seed 2: the tree reported SUCCESS, but the simulator's cut is not through "
            "(cut_fraction 0.97)") in markdown
    assert markdown.count("the tree reported") == 2


def test_several_seeds_are_averaged_and_mixed_statuses_counted():
    runs = _entries(modes=("hic", "aic"), objects=("potato",), seeds=(0, 1))
    runs[1]["status"], runs[1]["reason"] = "FAILURE", "force limit"
    comparison = summarise("t.yaml", runs, ["hic", "aic"], "hic")
    hic = next(c for c in comparison["cells"] if c["mode"] == "hic")
    assert hic["runs"] == 2 and hic["successes"] == 1 and hic["status"] == "1/2 SUCCESS"
    expected = np.mean([r["metrics"]["energy_J"] for r in runs if r["mode"] == "hic"])
    assert hic["metrics"]["energy_J"] == pytest.approx(expected)
    assert hic["reasons"] == ["force limit"]
    assert comparison["seeds"] == [0, 1]


def test_per_seed_counts_pair_the_runs_of_the_same_seed():
    runs = _entries(modes=("hic", "aic"), objects=("potato",), seeds=(0, 1, 2))
    aic = {r["seed"]: r for r in runs if r["mode"] == "aic"}
    hic = {r["seed"]: r for r in runs if r["mode"] == "hic"}
    hic[1]["metrics"]["energy_J"] = 0.5 * aic[1]["metrics"]["energy_J"]  # aic higher at seed 1 only
    comparison = summarise("t.yaml", runs, ["hic", "aic"], "hic")
    lower = comparison["relative_change"][0]["lower_in"]
    assert lower["force_mean_N"] == [3, 3]  # the synthetic aic runs are gentler at every seed
    assert lower["energy_J"] == [2, 3]
    markdown = comparison_markdown(comparison)
    assert "(lower in 2/3)" in markdown and "(lower in 3/3)" in markdown
    single = comparison_markdown(summarise("t.yaml", _entries(modes=("hic", "aic")), ["hic", "aic"], "hic"))
    assert "lower in" not in single  # one seed: no counts


def test_metrics_missing_in_a_report_are_shown_as_dashes():
    runs = _entries(modes=("hic", "aic"), objects=("potato",))
    runs[1]["metrics"]["force_mean_N"] = None
    comparison = summarise("t.yaml", runs, ["hic", "aic"], "hic")
    row = markdown_table(comparison_markdown(comparison), "Runs")[1]
    assert row["force mean [N]"] == "-"
    assert comparison["relative_change"][0]["change_pct"]["force_mean_N"] is None
    assert {key for key, _ in COMPARED_METRICS} == set(comparison["relative_change"][0]["change_pct"])


# ---------------------------------------------------------------------------------------- request
@pytest.mark.parametrize(
    ("request_kwargs", "message"),
    [
        ({"modes": ["hic", "turbo"]}, "unknown controller mode turbo"),
        ({"modes": ["aic", "lic"], "baseline": "hic"}, "baseline mode 'hic' is not among"),
        ({"modes": ["hic", "hic"]}, "mode listed twice: hic"),
        ({"modes": ["hic"], "objects": ["potato", "potato"]}, "object listed twice: potato"),
        ({"modes": ["hic"], "seeds": 0}, "--seeds must be at least 1"),
        ({"modes": []}, "no controller modes"),
    ],
)
def test_bad_requests_are_refused_with_a_clear_message(request_kwargs, message):
    with pytest.raises(ComparisonError, match=message):
        check_request(ComparisonRequest(tree="t.yaml", **request_kwargs))


def test_default_baseline_is_hic_else_the_first_mode():
    assert check_request(ComparisonRequest(tree="t.yaml", modes=["aic", "hic"])) == "hic"
    assert check_request(ComparisonRequest(tree="t.yaml", modes=["lic", "aic"])) == "lic"


def test_validation_error_stops_before_any_run_and_writes_nothing(tmp_path, cutting_like_tree):
    fake = FakeRun()
    out = tmp_path / "cmp"
    with pytest.raises(ValidationError) as info:
        run_comparison(ComparisonRequest(tree=str(cutting_like_tree), modes=["hic"],
                                         objects=["potato", "cucumbre"]), str(out), run=fake)
    assert "object file not found for --object cucumbre" in str(info.value)
    broken = REPO / "tests" / "broken_trees" / "unknown_node_type.yaml"
    with pytest.raises(ValidationError):
        run_comparison(ComparisonRequest(tree=str(broken), modes=["hic"]), str(out), run=fake)
    assert fake.calls == [] and not out.exists()
    assert os.listdir(tmp_path) == [cutting_like_tree.name, "objects"]


# ---------------------------------------------------------------------------------------- folder
def test_comparison_folder_layout_and_contents(tmp_path, cutting_like_tree):
    fake = FakeRun()
    out = tmp_path / "cmp"
    comparison = run_comparison(
        ComparisonRequest(tree=str(cutting_like_tree), modes=["hic", "aic", "lic"],
                          objects=["potato", "carrot"]),
        str(out), run=fake)
    assert fake.calls == [(o, m, 0) for o in ("potato", "carrot") for m in ("hic", "aic", "lic")]
    # every run gets its own tree document (parsed conditions may keep state between ticks)
    assert len({id(doc) for doc in fake.documents}) == 6
    for obj in ("potato", "carrot"):
        for mode in ("hic", "aic", "lic"):
            assert (out / obj / mode / "report.json").exists()
    assert json.loads((out / "comparison.json").read_text()) == json.loads(json.dumps(comparison))
    assert set(comparison["plots"]) == {
        "fig6_interaction_force.png", "fig7_joint_torques_potato.png", "fig7_joint_torques_carrot.png",
        "fig8_position_stiffness_potato.png", "fig8_position_stiffness_carrot.png", "fig9_power_energy.png",
        "fig10_torque_rate_acceleration.png"}
    for name in comparison["plots"]:
        assert (out / "plots" / name).stat().st_size > 5000
    markdown = (out / "comparison.md").read_text()
    assert "![fig6_interaction_force.png](plots/fig6_interaction_force.png)" in markdown
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp folders left


@pytest.mark.parametrize("fallback, attempts", [(False, 1), (True, None)])
def test_the_comparison_runs_only_the_first_ranked_strategy_unless_asked(tmp_path, cutting_like_tree,
                                                                          fallback, attempts):
    fake = FakeRun()
    comparison = run_comparison(
        ComparisonRequest(tree=str(cutting_like_tree), modes=["hic", "lic"], objects=["potato"],
                          fallback=fallback),
        str(tmp_path / "cmp"), run=fake, plots=False)
    assert [doc.max_strategy_attempts for doc in fake.documents] == [attempts, attempts]
    assert comparison["fallback"] is fallback
    header = (tmp_path / "cmp" / "comparison.md").read_text().splitlines()[2]
    assert ("fallback on" if fallback else "fallback off") in header


def test_several_seeds_get_a_folder_each(tmp_path, cutting_like_tree):
    fake = FakeRun()
    comparison = run_comparison(
        ComparisonRequest(tree=str(cutting_like_tree), modes=["hic", "aic"], objects=["potato"],
                          seed=3, seeds=2),
        str(tmp_path / "cmp"), run=fake, plots=False)
    assert fake.calls == [("potato", m, s) for m in ("hic", "aic") for s in (3, 4)]
    assert (tmp_path / "cmp" / "potato" / "aic" / "seed4" / "report.json").exists()
    assert comparison["seeds"] == [3, 4]


def test_a_crash_mid_way_leaves_no_half_written_folder_and_keeps_the_old_one(tmp_path, cutting_like_tree):
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "comparison.md").write_text("previous comparison\n")
    (out / MARKER).write_text("")
    with pytest.raises(RuntimeError, match="simulated crash"):
        run_comparison(ComparisonRequest(tree=str(cutting_like_tree), modes=["hic", "aic"],
                                         objects=["potato", "carrot"]),
                       str(out), run=FakeRun(fail_on=("carrot", "hic")))
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "comparison.md"]
    assert (out / "comparison.md").read_text() == "previous comparison\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cmp", "objects", "wait_a_bit.yaml"]


def test_a_tree_without_objects_has_no_object_level(tmp_path):
    tree = tmp_path / "wait_a_bit.yaml"
    tree.write_text(TREE)
    comparison = run_comparison(ComparisonRequest(tree=str(tree), modes=["hic", "aic"]),
                                str(tmp_path / "cmp"), run=FakeRun(), plots=False)
    assert (tmp_path / "cmp" / "hic" / "report.json").exists()
    assert comparison["objects"] == ["-"]
    rows = markdown_table((tmp_path / "cmp" / "comparison.md").read_text(), "Runs")
    assert [r["mode"] for r in rows] == ["hic", "aic"] and "object" not in rows[0]


# ---------------------------------------------------------------------------------------- figures
def test_figures_are_written_only_for_the_signals_present(tmp_path):
    full = synthetic_timeseries(1.0)
    series = {("potato", "hic"): synthetic_timeseries(2.0), ("potato", "aic"): full}
    names = write_comparison_plots(series, str(tmp_path / "a"), modes=["hic", "aic"])
    assert len(names) == 5 and all((tmp_path / "a" / n).exists() for n in names)
    bare = {("-", "hic"): {"t": full["t"], "tau": full["tau"]}}
    names = write_comparison_plots(bare, str(tmp_path / "b"), modes=["hic"])
    assert names == ["fig7_joint_torques.png"]


def test_moving_rms_of_a_constant_is_the_constant_away_from_the_ends():
    values = np.full(200, -3.0)
    smoothed = moving_rms(values, 20)
    assert smoothed[20:-20] == pytest.approx(3.0)
    assert moving_rms(values[:5], 20) == pytest.approx(3.0)
