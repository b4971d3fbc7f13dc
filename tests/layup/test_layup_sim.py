"""The layup task in MuJoCo: a plate covered, the collaboration mode, the scripted and keyboard operators."""

from __future__ import annotations

import json
import os
import pty
import select
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from executive.cli import main
from skills.learning.demonstration import load_demonstration

ROOT = Path(__file__).resolve().parents[2]
DEMOS = ROOT / "skills" / "layup" / "demonstrations"
pytestmark = pytest.mark.slow


def test_the_small_plate_is_covered_within_the_paper_figures(tmp_path):
    out = tmp_path / "run"
    assert (
        main(
            [
                "run",
                str(ROOT / "trees" / "layup.yaml"),
                "--object",
                "small_plate",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    task = json.loads((out / "report.json").read_text())["metrics"]["task"]
    assert task["coverage"] >= 0.98 and task["damaged_fraction"] == 0.0
    assert task["tracking_max_m"] < 0.005 and task["orientation_max_rad"] < 0.02
    assert 5.0 < task["contact_force_mean_N"] < 30.0 and task["rolling_fraction"] > 0.95


def test_with_x_free_a_10_N_push_moves_the_tool_along_x_only(tmp_path):
    out = tmp_path / "collab"
    tree = str(ROOT / "trees" / "layup_collaboration.yaml")
    assert main(["run", tree, "--object", "small_plate", "--out", str(out), "--quiet"]) == 0
    ts = np.load(out / "timeseries.npz")
    t, x = ts["t"], ts["x"]
    before = x[np.searchsorted(t, 2.45)]
    after = x[np.searchsorted(t, 6.0)]
    window = (t > 2.4) & (t < 6.5)
    assert after[0] - before[0] > 0.05  # 10 N against 100 N s/m for about 1.4 s
    assert np.abs(x[window][:, 1:] - before[1:]).max() < 0.005


def _teleop(args: list[str]) -> None:
    tree = str(ROOT / "trees" / "layup.yaml")
    assert main(["teleop", tree, "--object", "small_plate", "--viewer", "off", *args]) == 0


def test_the_scripted_operator_reproduces_the_shipped_demonstration_bit_for_bit(tmp_path):
    _teleop(
        [
            "--device",
            "script",
            "--script",
            str(DEMOS / "stroke.yaml"),
            "--record",
            str(tmp_path / "a"),
            "--name",
            "stroke_0",
            "--task",
            "layup",
        ]
    )
    _teleop(
        [
            "--device",
            "script",
            "--script",
            str(tmp_path / "a" / "stroke_0.inputs.npz"),
            "--record",
            str(tmp_path / "b"),
            "--name",
            "stroke_0",
            "--task",
            "layup",
        ]
    )
    shipped = load_demonstration(DEMOS / "stroke_0.npz")
    for folder in ("a", "b"):
        demo = load_demonstration(tmp_path / folder / "stroke_0.npz")
        for name in ("t", "x", "q", "K", "F"):
            a, b = getattr(demo, name), getattr(shipped, name)
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), f"{folder}: {name} differs"


def test_the_keyboard_drives_the_robot_through_a_terminal(tmp_path):
    master, slave = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    env.pop("DISPLAY", None)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "executive.cli",
            "teleop",
            str(ROOT / "trees" / "layup.yaml"),
            "--object",
            "small_plate",
            "--device",
            "keyboard",
            "--record",
            str(tmp_path),
            "--max-time",
            "30",
            "--viewer",
            "off",
        ],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        cwd=ROOT,
        env=env,
    )
    os.close(slave)
    screen = b""

    def drain(seconds: float) -> None:
        nonlocal screen
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if select.select([master], [], [], 0.05)[0]:
                try:
                    screen += os.read(master, 65536)
                except OSError:
                    return

    deadline = time.monotonic() + 120
    while b"teleoperation" not in screen and time.monotonic() < deadline:  # the panel is up
        drain(0.2)
    assert b"teleoperation" in screen, screen.decode(errors="replace")
    for _ in range(40):  # hold w (+x) for about 1.2 s: the terminal's auto-repeat
        os.write(master, b"w")
        drain(0.03)
    os.write(master, b"\t+")  # panel: K_y up
    drain(0.5)
    os.write(master, b"x")
    proc.wait(timeout=120)
    drain(0.5)
    os.close(master)
    assert proc.returncode == 0, screen.decode(errors="replace")
    assert b"F " in screen and b"K_x" in screen and b"[K_y 3750 N/m]" in screen
    demo = load_demonstration(tmp_path / "teleop.npz")
    moved = demo.x[-1] - demo.x[0]
    assert moved[0] > 0.05 and abs(moved[1]) < 1e-9 and abs(moved[2]) < 1e-9
    assert demo.K[-1][1, 1] == pytest.approx(3750.0, rel=1e-3)
