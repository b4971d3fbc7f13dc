"""A task defined entirely inside the tests (`tests/toy_task`) plugs in with one registry line: it
validates, appears in `hybridtree nodes`, runs in simulation and is tabled by `hybridtree compare`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main
from skills.tasks import TaskEntry, register_task, unregister_task

TREE = str(Path(__file__).resolve().parents[1] / "toy_task" / "trees" / "press.yaml")


@pytest.fixture
def toy_task():
    register_task(TaskEntry("toy", "toy_task", "toy_task.sim"))  # the registry line
    yield
    unregister_task("toy")


def test_without_its_registry_line_the_task_is_unknown(capsys):
    assert main(["validate", TREE]) == 1
    err = capsys.readouterr().err
    assert "unknown scene 'toy_pad'" in err and "unknown node type 'toy_press'" in err


def test_the_toy_task_validates_and_is_listed(toy_task, capsys):
    assert main(["validate", TREE]) == 0
    assert main(["nodes"]) == 0
    out = capsys.readouterr().out
    assert "toy_press: Test task: sink the tool" in out and "toy_pressed: Test task:" in out
    assert main(["nodes", "--markdown"]) == 0
    assert "`toy_pressed`" in capsys.readouterr().out


def test_a_bad_toy_parameter_is_located(toy_task, tmp_path, capsys):
    tree = tmp_path / "bad.yaml"
    tree.write_text(Path(TREE).read_text().replace("travel_m: 0.06", "travel_m: 0.9"))
    assert main(["validate", str(tree)]) == 1
    assert f"{tree}:9:35: error: parameter 'travel_m' of 'toy_press' = 0.9 m is above the maximum 0.2 m" in (
        capsys.readouterr().err)


@pytest.mark.slow
def test_the_toy_task_runs_and_is_compared(toy_task, tmp_path):
    run = tmp_path / "run"
    assert main(["run", TREE, "--out", str(run)]) == 0
    report = json.loads((run / "report.json").read_text())
    assert report["status"] == "SUCCESS"
    assert "toy_pressed" in (run / "trace.jsonl").read_text()  # the monitor's verdict ended the press
    assert report["metrics"]["task"]["pad_force_max_N"] > 5.0
    out = tmp_path / "compare"
    assert main(["compare", TREE, "--modes", "cartesian,hic", "--out", str(out), "--quiet"]) == 0
    table = (out / "comparison.md").read_text()
    assert "pad_force_max_N" in table.splitlines()[[i for i, l in enumerate(table.splitlines())
                                                     if l.startswith("| mode")][0]]
    comparison = json.loads((out / "comparison.json").read_text())
    assert [c["status"] for c in comparison["cells"]] == ["SUCCESS", "SUCCESS"]
    assert all(c["task"]["pad_force_max_N"] > 5.0 for c in comparison["cells"])
