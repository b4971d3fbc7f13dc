"""The generated grating tree (trees/grating.yaml) run end to end in the simulator at a layout never
demonstrated: it completes under amp; a person's edit of the force band above the cucumber's break
force breaks it and the run fails, as does a position replay that breaks it; a too-compliant grate
state stalls on the blades."""

import re
import shutil
from pathlib import Path

import pytest

from executive.execute import execute_on_session
from executive.loader import load_tree
from sim.session import open_session

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
TREE = ROOT / "trees" / "grating.yaml"


def _run(tree: Path, obj: str, seed: int, mode: str = "amp") -> dict:
    doc = load_tree(str(tree), obj)
    session = open_session(doc.scene, seed=seed, controller={**doc.controller, "mode": mode}, object_name=obj,
                           object_values=doc.blackboard)
    try:
        return execute_on_session(doc, session, mode=mode, seed=seed)
    finally:
        session.close()


def _edited(tmp_path: Path, obj: str, edit) -> Path:
    """A copy of the generated tree edited by `edit(text) -> text`, with the object file beside it."""
    (tmp_path / "objects").mkdir()
    shutil.copy(ROOT / "trees" / "objects" / f"{obj}.yaml", tmp_path / "objects" / f"{obj}.yaml")
    path = tmp_path / "grating.yaml"
    text = edit(TREE.read_text(encoding="utf-8"))
    path.write_text(text, encoding="utf-8")
    return path


def test_the_generated_tree_grates_a_carrot_at_an_unseen_layout_and_drops_it_in_the_bowl():
    report = _run(TREE, "carrot", seed=3)
    task = report["metrics"]["task"]
    assert report["status"] == "SUCCESS", report.get("reason")
    assert task["in_bowl"] and not task["broken"]
    assert task["passes"] == 5 and task["sp_ratio"] >= 0.8 and task["grated_mass_g"] > 1.0


def test_a_force_band_above_the_break_force_breaks_the_cucumber_and_the_run_fails(tmp_path):
    def edit(text):
        text, n = re.subn(r"(force_min_N:) [0-9.]+", r"\1 30.0", text, count=1)
        text, m = re.subn(r"(force_max_N:) [0-9.]+", r"\1 40.0", text, count=1)
        assert n == m == 1
        return text

    report = _run(_edited(tmp_path, "cucumber", edit), "cucumber", seed=4)
    task = report["metrics"]["task"]
    assert report["status"] == "FAILURE"
    assert task["broken"] and task["successful_passes"] == 0
    assert "gave way" in report["reason"], report["reason"]  # the robot saw it: vegetable_broken


def test_a_position_replay_that_breaks_the_cucumber_fails_the_run():
    """pos presses the replayed path into a cucumber longer than the demonstration's: it snaps on a
    touch-down; the break detector sees the force collapse and the monitor stops the run there."""
    report = _run(TREE, "cucumber", seed=3, mode="pos")
    task = report["metrics"]["task"]
    assert task["broken"] and report["status"] == "FAILURE"
    assert "gave way" in report["reason"], report["reason"]
    assert not task["in_bowl"] and report["sim_time_s"] < 20.0


def test_a_too_compliant_grate_state_stalls_on_the_blades_and_the_run_fails(tmp_path):
    def edit(text):
        head, grate = text.split("grate:\n", 1)
        grate, n = re.subn(r"stiffness_N_m: [0-9.]+", "stiffness_N_m: 60.0", grate, count=1)
        assert n == 1
        return head + "grate:\n" + grate

    report = _run(_edited(tmp_path, "carrot", edit), "carrot", seed=4)
    task = report["metrics"]["task"]
    assert report["status"] == "FAILURE"
    # the blades catch the compliant arm: the grate skill sees the stroke stop behind its reference
    # (it ends the pass before the simulator's longer stall criterion would)
    attempts = report.get("attempts", [])
    reasons = " ".join([str(report.get("reason"))] + [str(a.get("reason")) for a in attempts])
    assert task["successful_passes"] == 0 and "pass stalled" in reasons, reasons
