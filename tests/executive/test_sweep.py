"""Where a comparison's runs execute does not change its result: in this process, in worker
processes (`compare --workers N`) or on a local Ray instance (`compare --ray`)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sweep_doubles import fake_run

from executive.cli import main
from executive.compare import ComparisonRequest, run_comparison
from executive.sweep import ProcessExecutor, SequentialExecutor, make_executor
from skills.tasks import TaskEntry, register_task, unregister_task

TOY_TREE = str(Path(__file__).resolve().parents[1] / "toy_task" / "trees" / "press.yaml")


def _without_wall_clock(comparison: dict) -> dict:
    for run in comparison["runs"]:
        run.pop("wall_time_s", None)
    return comparison


def _compare(tmp_path: Path, name: str, executor) -> dict:
    tree = tmp_path / "hold.yaml"
    tree.write_text("name: hold\nscene: table\nroot: {wait: 0.1}\n")
    request = ComparisonRequest(tree=str(tree), modes=["cartesian", "hic", "lic"], seeds=4)
    return run_comparison(request, str(tmp_path / name), plots=False, executor=executor)


@pytest.mark.slow
def test_worker_processes_give_the_sequential_result_in_the_sequential_order(tmp_path):
    sequential = _compare(tmp_path, "one", SequentialExecutor(fake_run))
    parallel = _compare(tmp_path, "two", ProcessExecutor(2, fake_run))
    order = [(r["mode"], r["seed"]) for r in sequential["runs"]]
    assert [(r["mode"], r["seed"]) for r in parallel["runs"]] == order
    assert parallel == sequential
    assert (tmp_path / "two" / "hic" / "seed3" / "report.json").exists()  # written by a worker


def test_the_default_is_one_worker_per_core_and_one_means_this_process(monkeypatch):
    monkeypatch.setattr("os.cpu_count", lambda: 3)
    assert make_executor().workers == 3
    assert isinstance(make_executor(1), SequentialExecutor)


def test_workers_must_be_a_positive_whole_number(capsys):
    with pytest.raises(SystemExit):
        main(["compare", TOY_TREE, "--modes", "hic", "--workers", "0"])
    assert "--workers must be a whole number of at least 1" in capsys.readouterr().err


@pytest.fixture
def toy_task():
    register_task(TaskEntry("toy", "toy_task", "toy_task.sim"))
    yield
    unregister_task("toy")


@pytest.mark.slow
def test_simulated_runs_in_workers_and_on_ray_equal_the_sequential_runs(toy_task, tmp_path):
    results = {}
    for name, extra in (("one", ["--workers", "1"]), ("two", ["--workers", "2"]), ("ray", ["--ray"])):
        out = tmp_path / name
        assert main(["compare", TOY_TREE, "--modes", "cartesian,hic", "--seeds", "2", "--quiet",
                     "--out", str(out), *extra]) == 0
        results[name] = _without_wall_clock(json.loads((out / "comparison.json").read_text()))
        for seed in (0, 1):  # every run folder is complete, wherever it ran
            run = out / "hic" / f"seed{seed}"
            assert {"report.json", "trace.jsonl", "timeseries.npz"} <= {p.name for p in run.iterdir()}
    assert results["two"] == results["one"]
    assert results["ray"] == results["one"]
