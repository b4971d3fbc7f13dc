"""`run --video FILE.mp4` and `compare --video`: an offscreen rendering of the run, encoded as MP4,
with the frame count and size asked for; recording does not change the run."""

from __future__ import annotations

import json

import pytest

from executive.cli import main
from executive.video import VideoOptions, parse_size

TREE = """
name: hold_still
scene: table
controller: {mode: cartesian}
max_time_s: 2
root: {sequence: [{wait: 0.4}, {succeed: {name: done}}]}
"""


def test_video_options_are_checked():
    assert parse_size("320x240") == (320, 240)
    with pytest.raises(ValueError, match="WIDTHxHEIGHT"):
        parse_size("320 by 240")
    with pytest.raises(ValueError, match="even number of pixels"):
        VideoOptions("a.mp4", width=321)
    with pytest.raises(ValueError, match="frame rate"):
        VideoOptions("a.mp4", fps=0.5)


def test_a_bad_video_path_stops_before_the_run(tmp_path, capsys):
    tree = tmp_path / "hold.yaml"
    tree.write_text(TREE)
    assert main(["run", str(tree), "--out", str(tmp_path / "run"), "--video", str(tmp_path / "a.avi")]) == 1
    assert "end the name with .mp4" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_run_records_the_frames_asked_for_and_the_same_run(tmp_path):
    av = pytest.importorskip("av")
    tree = tmp_path / "hold.yaml"
    tree.write_text(TREE)
    video = tmp_path / "hold.mp4"
    assert main(["run", str(tree), "--out", str(tmp_path / "plain"), "--quiet"]) == 0
    assert main(["run", str(tree), "--out", str(tmp_path / "filmed"), "--quiet", "--video", str(video),
                 "--video-fps", "20", "--video-size", "160x120"]) == 0
    with av.open(str(video)) as container:
        frames = list(container.decode(container.streams.video[0]))
    assert len(frames) == 9  # t = 0, 0.05, ..., 0.40 s: the ticks of a 0.41 s run at 20 frames/s
    assert (frames[0].width, frames[0].height) == (160, 120)
    plain, filmed = (json.loads((tmp_path / d / "report.json").read_text()) for d in ("plain", "filmed"))
    assert plain["metrics"] == filmed["metrics"] and plain["ticks"] == filmed["ticks"]
    assert not list(tmp_path.glob(".video-*"))  # no temporary left behind


@pytest.mark.slow
def test_run_writes_a_rerun_recording_of_the_same_run(tmp_path):
    pytest.importorskip("rerun")
    import subprocess
    import sys

    tree = tmp_path / "hold.yaml"
    tree.write_text(TREE)
    recording = tmp_path / "hold.rrd"
    assert main(["run", str(tree), "--out", str(tmp_path / "plain"), "--quiet"]) == 0
    out = str(tmp_path / "recorded")
    assert main(["run", str(tree), "--out", out, "--quiet", "--rerun", str(recording)]) == 0
    verify = subprocess.run([sys.executable, "-m", "rerun", "rrd", "verify", str(recording)],
                            capture_output=True, text=True, check=False)
    assert verify.returncode == 0, verify.stderr
    printed = subprocess.run([sys.executable, "-m", "rerun", "rrd", "print", str(recording)],
                             capture_output=True, text=True, check=False).stdout
    for entity in ("/world/tool", "/world/reference", "/force/contact_N", "/stiffness/K_zz", "/tree/status"):
        assert entity in printed
    plain, recorded = (json.loads((tmp_path / d / "report.json").read_text()) for d in ("plain", "recorded"))
    assert plain["metrics"] == recorded["metrics"]
