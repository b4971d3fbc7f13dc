"""The cutting task's side of the comparison's paper protocol: the window rule's hold comes from the
demonstrations, and (slow, in MuJoCo, no doubles) `hybridtree compare --protocol paper` measures the
modes of one object and pose over one window that ends the hold after the latest cut-through."""

import glob
import json
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from executive.cli import main  # noqa: E402
from executive.metrics import compute_metrics  # noqa: E402
from executive.protocol import slice_timeseries  # noqa: E402
from skills.cutting.skill import PAPER_HOLD_S, PAPER_HOLD_SENSITIVITY_S  # noqa: E402

DEMONSTRATIONS = Path(__file__).resolve().parents[2] / "skills" / "cutting" / "demonstrations"


def test_the_hold_is_the_demonstrators_longest_board_dwell():
    dwells = []
    for path in sorted(glob.glob(str(DEMONSTRATIONS / "*.npz"))):
        with np.load(path) as data:
            start, end = json.loads(str(data["meta"]))["phases_s"]["board"]
        dwells.append(end - start)
    assert len(dwells) == 16
    assert PAPER_HOLD_S == pytest.approx(max(dwells), abs=0.005)
    assert PAPER_HOLD_SENSITIVITY_S[0] == pytest.approx(min(dwells), abs=0.005)
    assert PAPER_HOLD_S in PAPER_HOLD_SENSITIVITY_S


@pytest.mark.slow
def test_paper_protocol_window_is_common_and_ends_after_the_latest_cut_through(tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", "trees/cutting.yaml", "--objects", "cucumber", "--modes", "hic,aic",
                 "--protocol", "paper", "--workers", "1", "--out", str(out), "--quiet"]) == 0
    comparison = json.loads((out / "comparison.json").read_text())
    assert comparison["protocol"]["name"] == "paper"
    runs = {r["mode"]: r for r in comparison["runs"]}
    lengths = {mode: r["window"]["length_s"] for mode, r in runs.items()}
    assert lengths["hic"] == lengths["aic"]
    goals = {mode: r["window"]["goal_s"] for mode, r in runs.items()}
    assert lengths["hic"] == pytest.approx(max(goals.values()) + PAPER_HOLD_S)
    for mode, r in runs.items():
        report = json.loads((out / r["folder"] / "report.json").read_text())
        assert report["status"] == "SUCCESS" and report["metrics"]["task"]["cut_through"] is True
        action = report["action"]
        # the action was held past the window (to continue_s after the profile) and the tree did not
        # stop at the cut-through: the run's end is well after the window's
        assert action["end_s"] - action["start_s"] > lengths[mode] + 0.5
        assert r["window"]["clipped"] is False
        with np.load(out / r["folder"] / "timeseries.npz") as data:
            ts = {k: data[k] for k in data.files}
        window = compute_metrics(slice_timeseries(ts, r["window"]["start_s"], r["window"]["end_s"]))
        assert r["metrics"]["force_max_N"] == pytest.approx(window["force_max_N"])
        # the board-contact signature began 0.15 s (the detector's dwell) before the cut-through was
        # recognised; the board phase starts earlier, when the simulator's crack went through
        assert action["goal_s"] - action["goal_onset_s"] == pytest.approx(0.15, abs=0.011)
        through_s = report["metrics"]["task"]["cut_through_time_s"]
        assert action["start_s"] < through_s < action["goal_onset_s"]
        assert r["window"]["phase_split_from"] == "simulator"
        assert r["phases"]["after_goal"]["duration_s"] == pytest.approx(
            lengths[mode] - (through_s - action["start_s"]), abs=0.002)
    # the earlier mode presses on the board longer, by the difference of the cut-through times
    first = min(goals, key=goals.get)
    assert runs[first]["phases"]["after_goal"]["duration_s"] >= PAPER_HOLD_S
