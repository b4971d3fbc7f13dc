"""The runner, the run output folder and the report metrics, on a test-double robot backend
(`FakeBackend`: kinematic signals with known values, no physics) and on a manual clock."""

from __future__ import annotations

import json
import os

import fake_skills  # noqa: F401
import numpy as np
import pytest

from executive.builder import build_tree
from executive.clock import ManualClock
from executive.execute import execute
from executive.loader import load_tree
from executive.metrics import JOINT_POWER_WEIGHTS, compute_metrics
from executive.runner import Runner
from executive.testing import ScriptedController
from skills.control.backend import RobotBackend, RobotState

TAU = np.array([1.0, -2.0, 3.0, -4.0, 0.5, 0.25, -0.1])
DQ = np.array([0.1, 0.2, -0.3, 0.1, 1.0, -1.0, 2.0])
OFFSET_M = np.array([0.003, 0.0, -0.004])  # |x - x_d| = 5 mm


class FakeBackend(RobotBackend):
    """Test double: a 1 kHz 'robot' with constant torques and joint speeds and a force ramp of 10 N/s."""

    dt_s = 0.001

    def __init__(self) -> None:
        self.step = 0
        self.samples: list[int] = []
        self.advances: list[float] = []
        self._controller = ScriptedController()

    @property
    def controller(self):
        return self._controller

    def now_s(self) -> float:
        return self.step * self.dt_s

    def state(self) -> RobotState:
        force = np.array([0.0, 0.0, 10.0 * self.now_s(), 0, 0, 0])
        return RobotState(
            self.now_s(),
            np.zeros(7),
            DQ,
            TAU,
            np.array([0.5, 0, 0.3]),
            np.array([1.0, 0, 0, 0]),
            np.zeros(6),
            force,
        )

    def advance(self, duration_s: float) -> None:
        self.advances.append(duration_s)
        for _ in range(round(duration_s / self.dt_s)):
            self.step += 1
            self.samples.append(self.step)

    def timeseries(self) -> dict[str, np.ndarray]:
        t = np.array(self.samples, dtype=float) * self.dt_s
        n = len(t)
        x_d = np.tile([0.5, 0.0, 0.3], (n, 1))
        return {
            "t": t,
            "q": np.zeros((n, 7)),
            "dq": np.tile(DQ, (n, 1)),
            "tau": np.tile(TAU, (n, 1)),
            "x": x_d + OFFSET_M,
            "x_d": x_d,
            "K": np.tile(np.eye(3) * 500.0, (n, 1, 1)),
            "F_contact": np.stack([np.zeros(n), np.zeros(n), 10.0 * t], axis=1),
        }


def _tree(tmp_path, text: str, name: str = "tree.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return load_tree(path)


def test_metrics_match_analytic_values():
    backend = FakeBackend()
    backend.advance(2.0)
    m = compute_metrics(backend.timeseries())
    duration_s = 2.0 - 0.001
    assert m["energy_J"] == pytest.approx(float(np.abs(TAU * DQ) @ JOINT_POWER_WEIGHTS) * duration_s)
    assert m["torque_rms_Nm"] == pytest.approx(np.abs(TAU).tolist())
    assert m["torque_rate_rms_Nm_s"] == pytest.approx(0.0)
    assert m["joint_acc_rms"] == pytest.approx(0.0)
    assert m["tracking_rms_m"] == pytest.approx(0.005)
    assert m["force_max_N"] == pytest.approx(20.0)
    contact = 10.0 * np.arange(1, 2001) * 0.001
    assert m["force_mean_N"] == pytest.approx(contact[contact > 0.5].mean())


def test_metrics_without_signals_are_none():
    assert compute_metrics({}) == dict.fromkeys(compute_metrics({}).keys())
    assert compute_metrics({"t": np.arange(3.0)})["energy_J"] is None


def test_runner_ticks_on_the_backend_clock(tmp_path):
    doc = _tree(tmp_path, "tick_hz: 50\nroot: {sequence: [{wait: 0.5}, succeed]}\n")
    backend = FakeBackend()
    entries = []
    result = Runner(build_tree(doc, clock=backend, robot=backend), backend, trace_sink=entries.append).run()
    assert result.status == "SUCCESS"
    assert result.sim_time_s == pytest.approx(0.5)
    assert result.ticks == 26  # t = 0, 0.02, ..., 0.5
    assert backend.advances == [pytest.approx(0.02)] * 25
    assert [e["tick"] for e in entries] == list(range(1, 27))
    assert entries[0]["status"] == {"sequence": "RUNNING", "sequence/wait": "RUNNING"}
    assert entries[-1]["status"] == {
        "sequence": "SUCCESS",
        "sequence/wait": "SUCCESS",
        "sequence/succeed": "SUCCESS",
    }


def test_runner_timeout_halts_the_tree(tmp_path):
    doc = _tree(tmp_path, "max_time_s: 0.2\nroot: {fake_cut: {ticks: 1000}}\n")
    backend = FakeBackend()
    entries = []
    result = Runner(build_tree(doc, clock=backend, robot=backend), backend, trace_sink=entries.append).run()
    assert result.status == "TIMEOUT"
    assert result.sim_time_s == pytest.approx(0.2)
    assert entries[-1]["status"] == {"fake_cut": "INVALID"}
    assert backend.controller.holds == 1  # the halted skill left the controller holding


def test_runner_reports_errors_instead_of_raising(tmp_path):
    doc = _tree(tmp_path, "root: {monitor: {abort_if: [{force_above: 5}], child: running}}\n")
    clock = ManualClock()
    result = Runner(build_tree(doc, clock=clock), clock).run()  # no robot to read a force from
    assert result.status == "ERROR"
    assert "reads the robot state but the run has no robot" in result.reason


def test_runner_with_manual_clock_and_max_time(tmp_path):
    doc = _tree(tmp_path, "root: running\n")
    clock = ManualClock()
    result = Runner(build_tree(doc, clock=clock), clock, tick_hz=10, max_time_s=1.0).run()
    assert (result.status, result.ticks, clock.now_s()) == ("TIMEOUT", 10, pytest.approx(1.0))


STRATEGY_TREE = """
name: cut_test
root:
  sequence:
    - fake_detect: {out: target, label: carrot}
    - strategy_selector:
        decide: {on: target.class, cases: {carrot: [saw, chop]}}
        strategies:
          saw: {fake_cut: {ticks: 2, result: failure}}
          chop: {fake_cut: {ticks: 3}}
"""


def test_execute_writes_the_output_folder(tmp_path):
    doc = _tree(tmp_path, STRATEGY_TREE)
    out = tmp_path / "runs" / "cut"
    backend = FakeBackend()
    report = execute(
        doc, robot=backend, out_dir=str(out), mode="aic", seed=3, ground_truth=lambda: {"cut_through": True}
    )
    assert sorted(os.listdir(out)) == [
        ".hybridtree-output",
        "force.png",
        "position.png",
        "report.json",
        "stiffness.png",
        "timeseries.npz",
        "torques.png",
        "trace.jsonl",
    ]
    on_disk = json.loads((out / "report.json").read_text())
    assert on_disk == json.loads(json.dumps(report))
    assert on_disk["status"] == "SUCCESS" and on_disk["strategy"] == "chop"
    assert [(a["strategy"], a["status"]) for a in on_disk["attempts"]] == [
        ("saw", "FAILURE"),
        ("chop", "SUCCESS"),
    ]
    assert on_disk["attempts"][0]["reason"] == "scripted cut failure"
    assert (on_disk["mode"], on_disk["seed"], on_disk["metrics"]["task"]) == ("aic", 3, {"cut_through": True})
    assert set(on_disk["metrics"]) >= {
        "force_mean_N",
        "force_max_N",
        "torque_rms_Nm",
        "energy_J",
        "torque_rate_rms_Nm_s",
        "joint_acc_rms",
        "tracking_rms_m",
        "task",
    }
    assert on_disk["sim_time_s"] == pytest.approx(0.03)  # ticks at t = 0, 0.01, 0.02, 0.03
    lines = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    assert len(lines) == on_disk["ticks"] == 4
    decision = next(e for line in lines for e in line.get("events", []) if e["kind"] == "strategy_decision")
    assert decision["ranked"] == ["saw", "chop"] and decision["reasons"] == [
        "target.class = 'carrot': case 'carrot'"
    ]
    assert lines[0]["blackboard"]["target"]["class"] == "carrot"
    assert lines[-1]["strategy"] == "chop"
    ts = np.load(out / "timeseries.npz")
    assert ts["tau"].shape == (30, 7)
    assert [p.name for p in (tmp_path / "runs").iterdir()] == ["cut"]  # no temp folders left


def test_execute_replaces_an_existing_folder_and_leaves_nothing_on_error(tmp_path):
    doc = _tree(tmp_path, STRATEGY_TREE)
    out = tmp_path / "out"
    execute(doc, robot=FakeBackend(), out_dir=str(out))
    (out / "old.txt").write_text("from the earlier run")
    execute(doc, robot=FakeBackend(), out_dir=str(out))
    assert not (out / "old.txt").exists() and (out / "report.json").exists()

    class BrokenBackend(FakeBackend):
        def timeseries(self):
            raise RuntimeError("recorder failed")

    with pytest.raises(RuntimeError):
        execute(doc, robot=BrokenBackend(), out_dir=str(tmp_path / "never"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "tree.yaml"]
