"""Segmentation of the committed grating demonstrations (18 + 1 paused, simulated kinesthetic) and
the `hybridtree segment` command's all-or-nothing writing."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import pytest

from executive.cli import main
from executive.segment import segment_folder, write_result
from skills.learning.demonstration import load_demonstrations, save_demonstration
from skills.learning.segmentation import DemoData, segment

DEMOS = Path(__file__).resolve().parents[2] / "skills" / "grating" / "demonstrations"


def _data(demos):
    return [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}) for d in demos]


@pytest.fixture(scope="module")
def demos():
    return load_demonstrations(DEMOS)


def test_the_demonstrations_segment_into_reach_grate_reach_in_under_30_s(demos):
    assert len(demos) == 19 and sum(d.meta["paused"] for d in demos) == 1
    t0 = time.process_time()  # CPU time: the machine is shared, wall time measures the others' load
    result = segment_folder(DEMOS)  # alignment, criteria, states and every state model
    took = time.process_time() - t0
    states = result.segmentation.states
    assert [s.frame for s in states] == ["grater", "grater", "bowl"]
    assert [s.variables for s in states] == [("position",) * 3, ("position", "position", "force"),
                                              ("position",) * 3]
    assert states[1].force_axes == (2,)  # the grater frame's z: its surface normal
    assert [m.kind for m in result.states] == ["reach", "contact", "reach"]
    assert result.state_names == ["reach_grater", "grate", "reach_bowl"]
    assert took < 30.0, f"segmenting and fitting took {took:.1f} s of CPU time"


def test_the_states_follow_the_demonstrated_phases(demos):
    """Each demonstration's grate state starts at most 1.5 s before its recorded grating phase (a
    window of 300 samples centred on t sees the first contact up to 1.5 s early), never after."""
    seg = segment(_data(demos))
    for i, d in enumerate(demos):
        grate_start_s = seg.states[1].spans[i][0] / 100.0
        lead_s = d.meta["phases_s"]["grate"][0] - grate_start_s
        assert -0.1 <= lead_s <= 1.5, (i, grate_start_s)


def test_the_paused_demonstration_adds_no_state(demos):
    regular = [d for d in demos if not d.meta["paused"]]
    paused = next(i for i, d in enumerate(demos) if d.meta["paused"])
    without = segment(_data(regular))
    with_pause = segment(_data(demos))
    constraints = [(s.frame, s.variables) for s in without.states]
    assert [(s.frame, s.variables) for s in with_pause.states] == constraints
    # the paused demonstration's reaching state lasts as long as its reach, pause included (up to
    # the 1.5 s the centred windows see the contact early)
    reach = with_pause.states[0].spans[paused]
    assert reach[1] / 100.0 >= demos[paused].meta["phases_s"]["reach"][1] - 1.5
    others = [with_pause.states[0].spans[i][1] for i, d in enumerate(demos) if not d.meta["paused"]]
    assert reach[1] > max(others)  # the longest reach: the pause is in it, not in a state of its own


def test_nothing_is_written_when_the_tree_does_not_validate(tmp_path, demos):
    folder = tmp_path / "demos"
    for k in (0, 2, 5, 7, 11, 13):
        save_demonstration(demos[k], folder / f"{k:02d}.npz")
    result = segment_folder(folder)
    models = tmp_path / "models"
    models.mkdir()
    (models / "grate_force.npz").write_bytes(b"previous")
    result.task = dataclasses.replace(result.task, models_dir=models)
    out = tmp_path / "trees" / "grating.yaml"

    def refuse(path):
        raise ValueError("refused")

    with pytest.raises(ValueError, match="refused"):
        write_result(result, out, refuse)
    assert not out.exists()
    assert sorted(p.name for p in models.iterdir()) == ["grate_force.npz"]
    assert (models / "grate_force.npz").read_bytes() == b"previous"
    assert not any(p.name.startswith(".") for p in out.parent.iterdir())
    written = write_result(result, out, None)
    assert out.exists() and len(written) == len(result.models) + 1
    assert (models / "grate_force.npz").read_bytes() != b"previous"


def test_too_few_demonstrations_is_an_error(tmp_path, demos, capsys):
    folder = tmp_path / "one"
    save_demonstration(demos[0], folder / "00.npz")
    assert main(["segment", str(folder), "--out", str(tmp_path / "t.yaml")]) == 1
    assert "at least 2" in capsys.readouterr().err
    assert not (tmp_path / "t.yaml").exists()


def test_segment_models_option_leaves_the_shipped_models_alone(tmp_path, demos, capsys):
    """`segment --models DIR` writes the state models into DIR; the task's models folder (the shipped
    models) is untouched, and the tree validates and runs with `--models DIR`."""
    folder = tmp_path / "demos"
    for k in (0, 2, 5, 7, 11, 13):
        save_demonstration(demos[k], folder / f"{k:02d}.npz")
    shipped = DEMOS.parent / "models"
    before = {p.name: p.read_bytes() for p in shipped.glob("*.npz")}
    out, models = tmp_path / "mine.yaml", tmp_path / "my_models"
    try:
        assert main(["segment", str(folder), "--out", str(out), "--models", str(models)]) == 0
        assert f"run with --models {models}" in capsys.readouterr().out
        assert {p.name: p.read_bytes() for p in shipped.glob("*.npz")} == before
        written = sorted(p.name for p in models.iterdir())
        assert written and all(name.endswith(".npz") for name in written)
        assert all(f"grating/{name[:-4]}" in out.read_text() or f"grating/{name[:-4].rsplit('_', 1)[0]}"
                   in out.read_text() for name in written)
        assert main(["validate", str(out), "--models", str(models)]) == 0
    finally:
        from skills.model_store import model_store

        model_store().search_first([])
    (tmp_path / "file").write_text("x")
    assert main(["segment", str(folder), "--out", str(out), "--models", str(tmp_path / "file")]) == 2
    assert "not a folder" in capsys.readouterr().err
