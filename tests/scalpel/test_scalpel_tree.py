"""The scalpel tree: validation (objects, the qp law's need for a desired force), tick-by-tick."""

import numpy as np
import pytest

from executive.errors import ValidationError
from executive.loader import load_tree, mode_problems

TREE = "trees/scalpel.yaml"


@pytest.mark.parametrize("obj", ["cork", "pvc", "penoplex"])
def test_the_tree_validates_for_every_sheet(obj):
    doc = load_tree(TREE, obj)
    assert doc.controller["mode"] == "qp"
    assert doc.params["material"] == obj
    for mode in ("qp", "qp_notank", "constant", "kmax"):
        assert mode_problems(doc, mode) == []


def test_a_tree_without_a_desired_force_cannot_run_under_qp(tmp_path):
    tree = tmp_path / "reach.yaml"
    tree.write_text("name: reach\nscene: table\ncontroller:\n  mode: qp\nroot:\n"
                    "  approach: {to: [0.4, 0.0, 0.3]}\n")
    with pytest.raises(ValidationError) as info:
        load_tree(tree)
    text = str(info.value)
    assert f"{tree}:4:9: error: controller mode 'qp' runs law 'qp', which needs skills that give " \
           "desired_force_N" in text
    tree.write_text(tree.read_text().replace("mode: qp", "mode: cartesian"))
    doc = load_tree(tree)
    (problem,) = mode_problems(doc, "qp", option="--mode")
    assert str(problem.loc) == f"{tree}:4:9" and "(from --mode)" in problem.message


def test_run_refuses_mode_qp_for_such_a_tree_before_anything_moves(tmp_path, capsys):
    from executive.cli import main

    tree = tmp_path / "reach.yaml"
    tree.write_text("name: reach\nscene: table\ncontroller: {mode: cartesian}\nroot:\n"
                    "  approach: {to: [0.4, 0.0, 0.3]}\n")
    out = tmp_path / "run"
    assert main(["run", str(tree), "--mode", "qp", "--out", str(out)]) == 1
    assert "needs skills that give desired_force_N" in capsys.readouterr().err
    assert not out.exists()


def _cut_harness():
    from executive.execute import model_loader
    from executive.testing import Harness

    return Harness(TREE, object_name="pvc", scripts={"above_entry": "S", "to_surface": "S", "lift": "S"},
                   models=model_loader())


def test_the_cut_sends_the_prior_with_its_force_and_bounds_only_in_the_sheet():
    h = _cut_harness()
    entry = np.array([0.41, 0.0, 0.004])  # trees/objects/pvc.yaml
    h.robot.tool_position_m = entry + [0.0, 0.0, 0.002]  # above the sheet: no force yet
    h.tick(3)
    h.assert_status("scalpel_cut", "RUNNING")
    assert h.robot.controller.references[-1].desired_force_N is None
    h.robot.tool_position_m = entry - [0.0, 0.0, 0.001]  # in the sheet
    h.tick(1)
    ref = h.robot.controller.references[-1]
    assert ref.desired_force_N is not None
    assert np.all(ref.force_min_N <= ref.force_max_N)
    assert ref.force_max_N[2] > 3.0
    for _ in range(400):  # follow the prior in the sheet, 2 mm behind along the cut (below lag_ok_m)
        x, y, z = ref.position_m
        h.robot.tool_position_m = np.array([x - 0.002, y, min(z, entry[2] - 0.0005)])
        h.tick(1)
        ref = h.robot.controller.references[-1]
        assert ref.desired_force_N is not None
    h.robot.tool_position_m = entry + [0.03, 0.0, 0.001]  # out of the sheet after a deep cut: over
    h.tick(1)
    assert h.robot.controller.references[-1].desired_force_N is None
    h.robot.tool_position_m = entry + [0.03, 0.0, -0.001]  # and it stays over
    h.tick(1)
    assert h.robot.controller.references[-1].desired_force_N is None


def test_the_prior_waits_for_a_lagging_blade():
    h = _cut_harness()
    entry = np.array([0.41, 0.0, 0.004])
    h.robot.tool_position_m = entry - [0.0, 0.0, 0.001]
    h.tick(300)  # 3 s: the prior has started the draw
    x_before = h.robot.controller.references[-1].position_m[0]
    assert x_before > entry[0] + 0.005
    h.robot.tool_position_m = np.array([x_before - 0.02, 0.0, entry[2] - 0.002])  # 20 mm behind
    h.tick(100)
    assert abs(h.robot.controller.references[-1].position_m[0] - x_before) < 1e-3  # the prior waited
    h.robot.tool_position_m = np.array([x_before - 0.001, 0.0, entry[2] - 0.002])  # caught up
    h.tick(100)
    assert h.robot.controller.references[-1].position_m[0] > x_before + 0.003  # and goes on
