"""The comparison's paper protocol (`executive.protocol`) on runs produced by a test double: one
common window per object and seed, metrics over it, phases, sensitivity. The end-to-end comparison
in simulation is in tests/cutting/test_paper_protocol_sim.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fake_runs import tree_with_objects, write_run_folder
from markdown_tables import markdown_table

from executive.compare import ComparisonError, ComparisonRequest, check_request, run_comparison
from executive.metrics import compute_metrics
from executive.protocol import slice_timeseries, window_length_s
from skills.protocol import PROTOCOL_PARAM

TREE = """
name: hold_a_bit
scene: cutting_vegetable      # places objects (the runs are faked: nothing simulates)
controller: {mode: cartesian}
root: {sequence: [{wait: 0.1}, {succeed: {name: done}}]}
"""

HOLD_S = 0.3


def held_timeseries(scale: float, goal_s: float | None, n: int = 6000, dt_s: float = 0.001) -> dict:
    """A run whose contact force is `scale` while cutting and rises after the goal (the board)."""
    t = np.arange(n) * dt_s
    phase = 2 * np.pi * t / (n * dt_s)
    q = np.outer(np.sin(phase), np.linspace(0.1, 0.7, 7))
    dq = np.gradient(q, t, axis=0)
    tau = scale * np.outer(np.cos(phase), np.linspace(1.0, 7.0, 7))
    force = np.zeros((n, 3))
    force[t >= 1.0, 2] = scale
    if goal_s is not None:
        after = t >= 1.0 + goal_s
        force[after, 2] = scale * (2.0 + 10.0 * (t[after] - 1.0 - goal_s))
    x = np.stack([0.5 + 0.01 * np.sin(phase), np.zeros(n), 0.2 - 0.02 * t / t[-1]], axis=1)
    return {"t": t, "q": q, "dq": dq, "tau": tau, "x": x, "x_d": x + 1e-3, "F_contact": force}


class FakeHeldRun:
    """Test double for `executive.compare.simulate` under the paper protocol: each mode's action
    starts at 1 s and reaches its goal at its own time (lic never), held to 5 s; writes the run
    folder and the action record a supporting skill leaves in the report."""

    GOAL_S = {"hic": 2.0, "aic": 2.6, "lic": None}
    SCALE = {"hic": 2.0, "aic": 1.0, "lic": 0.5}

    def __init__(self) -> None:
        self.params: list[dict] = []

    def __call__(self, doc, mode, seed, out_dir, *, max_time_s, tick_hz):
        self.params.append(dict(doc.params))
        goal = self.GOAL_S[mode]
        goal = None if goal is None else goal + 0.1 * seed
        ts = held_timeseries(self.SCALE[mode], goal)
        metrics = compute_metrics(ts)
        metrics["task"] = {"cut_through": goal is not None}
        if mode == "aic":  # the simulator's record of the goal (the cutting task's goal_time_metric)
            metrics["task"]["cut_through_time_s"] = 1.0 + goal - 0.4
        status = "SUCCESS" if goal is not None else "FAILURE"
        report = {"status": status, "reason": "" if goal is not None else "not through",
                  "strategy": "slice", "sim_time_s": float(ts["t"][-1]), "wall_time_s": 0.01,
                  "metrics": metrics, "attempts": []}
        if doc.params.get(PROTOCOL_PARAM) == "paper":
            # hic's goal is recognised 0.15 s after its signature began; aic gives no onset
            onset = None if goal is None or mode != "hic" else 1.0 + goal - 0.15
            report["action"] = {"start_s": 1.0, "goal_s": None if goal is None else 1.0 + goal,
                                "goal_onset_s": onset,
                                "end_s": 5.5, "hold_s": HOLD_S, "hold_sensitivity_s": [0.17, 0.3, 1.0],
                                "goal": "cut-through", "after_goal": "board phase"}
        return write_run_folder(out_dir, ts, report)


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    return tree_with_objects(tmp_path, "hold_a_bit", TREE)


def _paper(tree: Path, tmp_path: Path, run: FakeHeldRun, seeds: int = 2) -> dict:
    request = ComparisonRequest(tree=str(tree), modes=["hic", "aic", "lic"], objects=["potato", "carrot"],
                                seeds=seeds, protocol="paper")
    return run_comparison(request, str(tmp_path / "cmp"), run=run, plots=False)


def test_the_window_is_the_same_for_every_mode_of_one_object_and_seed(tree, tmp_path):
    run = FakeHeldRun()
    comparison = _paper(tree, tmp_path, run)
    assert all(p[PROTOCOL_PARAM] == "paper" for p in run.params) and len(run.params) == 12
    assert comparison["protocol"]["name"] == "paper" and comparison["protocol"]["hold_s"] == HOLD_S
    for obj in ("potato", "carrot"):
        for seed in (0, 1):
            runs = [r for r in comparison["runs"] if r["object"] == obj and r["seed"] == seed]
            lengths = {r["mode"]: r["window"]["length_s"] for r in runs}
            assert len(runs) == 3 and len(set(lengths.values())) == 1
            # the rule: the latest goal among the modes (aic's) plus the hold
            assert lengths["hic"] == pytest.approx(FakeHeldRun.GOAL_S["aic"] + 0.1 * seed + HOLD_S)
            for r in runs:
                assert r["window"]["start_s"] == 1.0
                assert r["window"]["end_s"] == pytest.approx(1.0 + lengths["hic"])
    windows = markdown_table((tmp_path / "cmp" / "comparison.md").read_text(), "Windows")
    assert [float(w["window [s]"]) for w in windows] == pytest.approx([2.9, 3.0, 2.9, 3.0])
    assert {w["lic goal [s]"] for w in windows} == {"-"}


def test_metrics_are_those_of_the_window_and_its_phases(tree, tmp_path):
    comparison = _paper(tree, tmp_path, FakeHeldRun(), seeds=1)
    root = tmp_path / "cmp"
    for r in comparison["runs"]:
        with np.load(root / r["folder"] / "timeseries.npz") as data:
            ts = {k: data[k] for k in data.files}
        window = r["window"]
        expected = compute_metrics(slice_timeseries(ts, window["start_s"], window["end_s"]))
        for key in ("force_mean_N", "force_max_N", "energy_J", "joint_acc_rms"):
            assert r["metrics"][key] == pytest.approx(expected[key], rel=1e-12)
        if r["mode"] != "lic":  # the run went on past the window, the board force rising
            assert r["metrics"]["force_max_N"] < compute_metrics(ts)["force_max_N"]
        before, after = r["phases"]["before_goal"], r["phases"]["after_goal"]
        if r["mode"] == "lic":
            assert after is None and before["duration_s"] == pytest.approx(window["length_s"])
        else:
            # hic: at the onset of the signature; aic: at the simulator's time of the goal
            onset = window["goal_s"] - {"hic": 0.15, "aic": 0.4}[r["mode"]]
            assert window["phase_split_s"] == pytest.approx(onset)
            assert window["phase_split_from"] == {"hic": "onset", "aic": "simulator"}[r["mode"]]
            assert before["duration_s"] == pytest.approx(onset)
            assert before["duration_s"] + after["duration_s"] == pytest.approx(window["length_s"])
            assert after["force_mean_N"] > before["force_mean_N"]
    # hic reaches the board 0.6 s before aic's goal: its phase after the goal is 0.6 s longer, and
    # 0.15 s more from the onset of the signature its goal was recognised from
    cells = {c["mode"]: c for c in comparison["cells"] if c["object"] == "potato"}
    assert cells["hic"]["phases"]["after_goal"]["duration_s"] == pytest.approx(0.9 + 0.15)
    assert cells["aic"]["phases"]["after_goal"]["duration_s"] == pytest.approx(HOLD_S + 0.4)
    markdown = (root / "comparison.md").read_text()
    assert "Protocol paper" in markdown
    phases = markdown_table(markdown, "Phases")
    assert {p["phase"] for p in phases} == {"before the cut-through", "board phase"}


def test_the_sensitivity_reports_each_hold_and_the_rule_equals_its_own_hold(tree, tmp_path):
    comparison = _paper(tree, tmp_path, FakeHeldRun(), seeds=1)
    holds = [block["hold_s"] for block in comparison["sensitivity"]]
    assert holds == [0.17, 0.3, 1.0]
    rule = next(b for b in comparison["sensitivity"] if b["hold_s"] == HOLD_S)
    for change in rule["changes"]:
        main = next(c for c in comparison["relative_change"]
                    if c["object"] == change["object"] and c["mode"] == change["mode"])
        assert change["change_pct"]["force_max_N"] == pytest.approx(main["change_pct"]["force_max_N"])
    long, short = comparison["sensitivity"][2], comparison["sensitivity"][0]
    assert long["window_s"][0]["length_s"]["hic"] == pytest.approx(2.6 + 1.0)
    assert short["window_s"][0]["length_s"]["aic"] == pytest.approx(2.6 + 0.17)


def test_the_tree_protocol_measures_whole_runs_and_passes_no_parameter(tree, tmp_path):
    run = FakeHeldRun()
    request = ComparisonRequest(tree=str(tree), modes=["hic", "aic"], objects=["potato"])
    comparison = run_comparison(request, str(tmp_path / "cmp"), run=run, plots=False)
    assert all(PROTOCOL_PARAM not in p for p in run.params)
    assert comparison["protocol"] == {"name": "tree"} and "windows" not in comparison
    assert all("window" not in r and r["action"] is None for r in comparison["runs"])
    assert "Protocol tree" in (tmp_path / "cmp" / "comparison.md").read_text()


def test_window_rule_without_goals_and_without_records():
    records = [{"start_s": 1.0, "goal_s": None, "end_s": 6.0}, {"start_s": 1.2, "goal_s": None, "end_s": 5.7}]
    assert window_length_s(records, 0.3) == pytest.approx(4.5)  # the shortest held action
    assert window_length_s([None, None], 0.3) is None
    records[1]["goal_s"] = 3.2
    assert window_length_s([*records, None], 0.3) == pytest.approx(2.3)


def test_an_unknown_protocol_is_refused_before_anything_runs(tree):
    with pytest.raises(ComparisonError, match="unknown protocol 'mine' .known: tree, paper"):
        check_request(ComparisonRequest(tree=str(tree), modes=["hic"], protocol="mine"))

