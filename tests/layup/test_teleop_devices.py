"""The scripted operator, its recorded inputs and the operator's panel (no simulation)."""

from __future__ import annotations

import pytest

from executive.teleop.device import DeviceInput
from executive.teleop.panel import ControllerPanel
from executive.teleop.script import ScriptedOperator, load_inputs, save_inputs


def test_a_yaml_script_gives_its_segments_and_ends(tmp_path):
    path = tmp_path / "op.yaml"
    path.write_text(
        "segments:\n  - {duration_s: 0.5, twist: [1, 0, 0, 0, 0, 0]}\n"
        "  - {duration_s: 0.02, buttons: [true, false], commands: [next, up]}\n  - {duration_s: 0.5}\n"
    )
    op = ScriptedOperator.load(path)
    assert op.read(0.0).twist[0] == 1.0 and op.read(0.49).twist[0] == 1.0
    pressed = op.read(0.5)
    assert pressed.buttons == (True, False) and pressed.commands == ("next", "up")
    assert op.read(0.51).buttons == (False, False) and op.read(0.51).commands == ()
    assert not op.finished
    assert "quit" in op.read(1.02).commands and op.finished


def test_a_bad_script_names_the_segment(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("segments:\n  - {duration_s: 0.5, twist: [2, 0, 0, 0, 0, 0]}\n")
    with pytest.raises(ValueError, match=r"segments\[0\]: twist must be 6 numbers in \[-1, 1\]"):
        ScriptedOperator.load(path)


def test_recorded_inputs_replay_exactly(tmp_path):
    log = [
        (0.0, DeviceInput((0.1, 0, 0, 0, 0, 0.3))),
        (0.01, DeviceInput(buttons=(False, True), commands=("zero",))),
    ]
    path = save_inputs(tmp_path / "s.inputs.npz", log)
    assert load_inputs(path) == log
    op = ScriptedOperator.load(path)
    assert [op.read(t) for t, _ in log] == [i for _, i in log]


def test_the_panel_changes_the_selected_parameter():
    panel = ControllerPanel()
    panel.apply("up")
    assert panel.stiffness_N_m[0] == pytest.approx(3750.0)
    panel.apply("next")
    panel.apply("zero")
    assert panel.stiffness_N_m[1] == 0.0
    for _ in range(4):
        panel.apply("next")
    panel.apply("down")
    assert panel.damping_N_s_m[1] == pytest.approx(80.0)
    assert "[D_y 80 Ns/m]" in panel.line("teleoperation", 1.0, [0, 0, 12.0], panel.stiffness_N_m)


def test_the_spacemouse_maps_its_axes_and_buttons(monkeypatch):
    import sys
    import types

    from executive.teleop.spacemouse import SpaceMouseDevice

    state = types.SimpleNamespace(x=0.5, y=-0.2, z=0.01, roll=0.3, pitch=0.0, yaw=1.5, buttons=[1, 0])
    device = types.SimpleNamespace(read=lambda: state, close=lambda: None)
    monkeypatch.setitem(sys.modules, "pyspacemouse", types.SimpleNamespace(open=lambda: device))
    inp = SpaceMouseDevice(deadband=0.05).read(0.0)
    assert inp.twist == (-0.2, -0.5, 0.0, 0.0, -0.3, 1.0)  # base x = device y, base y = -device x
    assert inp.buttons == (True, False)
