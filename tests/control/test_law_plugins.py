"""Control laws are plugins: a law defined in the tests (toy_law.py) is registered with a mode, selected
by a tree's `controller:` mapping through the loader and the session like a built-in law, and its
settings are validated and located like theirs. (It also runs the safety property tests of
test_control_safety.py.)"""

import numpy as np
import pytest
from toy_law import ToyLaw

from executive.cli import main
from executive.loader import controller_modes, load_tree
from skills.control.config import ControllerConfig, check_controller_mapping
from skills.control.controller import ImpedanceController
from skills.control.registry import HOST_KEYS, law_names, mode_names, register_law
from skills.control.robot import build_pinocchio, get_tool

TREE = """\
name: toy_law_tree
scene: table
controller: {{mode: {mode}, toy: {settings}}}
root: succeed
"""


def _tree(tmp_path, mode="toy", settings="{joint_damping_Nms_rad: 3.0}"):
    path = tmp_path / "toy.yaml"
    path.write_text(TREE.format(mode=mode, settings=settings), encoding="utf-8")
    return path


def test_a_tree_selects_the_toy_law_by_its_mode(toy_law, tmp_path):
    doc = load_tree(_tree(tmp_path))
    assert "toy" in controller_modes()
    config = ControllerConfig.from_mapping(doc.controller)
    ctrl = ImpedanceController(build_pinocchio(get_tool("knife")), config)
    assert isinstance(ctrl.law, ToyLaw) and ctrl.source.name == "reference"
    assert ctrl.law.config.joint_damping_Nms_rad == 3.0 and ctrl.law.config.enabled is True
    q = 0.5 * (ctrl.arm.q_min + ctrl.arm.q_max)
    ctrl.reset(0.0, q, np.zeros(7))
    for k in range(1, 11):
        tau = ctrl.compute(0.001 * k, q, np.zeros(7))
    assert ctrl.law.steps == 10 and np.all(np.isfinite(tau))


def test_the_toy_law_applies_a_constant_stiffness_source(toy_law):
    config = ControllerConfig.from_mapping({"mode": "hic", "law": "toy", "hic": {"stiffness_N_m": 2000.0}})
    ctrl = ImpedanceController(build_pinocchio(get_tool("knife")), config)
    assert isinstance(ctrl.law, ToyLaw) and ctrl.source.name == "hic"
    q = 0.5 * (ctrl.arm.q_min + ctrl.arm.q_max)
    ctrl.reset(0.0, q, np.zeros(7))
    np.testing.assert_array_equal(np.diag(ctrl.smoother.K), [2000.0] * 3 + [100.0] * 3)


@pytest.mark.slow
def test_the_toy_law_runs_in_a_simulated_session(toy_law, tmp_path):
    from sim.session import open_session

    doc = load_tree(_tree(tmp_path))
    session = open_session(doc.scene, controller=doc.controller)
    session.robot.advance(0.05)
    assert isinstance(session.robot.controller.law, ToyLaw) and session.robot.controller.law.steps == 50
    session.close()


def test_the_toy_law_settings_are_validated_at_their_line(toy_law, tmp_path, capsys):
    path = _tree(tmp_path, settings="{joint_damping_Nms_rad: -1, enabled: maybe, gain: 2}")
    assert main(["validate", str(path)]) == 1
    err = capsys.readouterr().err
    assert f"{path}:3:54: error: controller.toy.joint_damping_Nms_rad must be a number >= 0, got -1" in err
    assert f"{path}:3:67: error: controller.toy.enabled must be true or false, got 'maybe'" in err
    assert f"{path}:3:74: error: unknown setting 'controller.toy.gain'" in err


def test_the_registry_is_restored_after_the_test():
    assert "toy" not in mode_names() and "toy" not in law_names()
    problems = check_controller_mapping({"mode": "toy", "toy": {}})
    assert [p.message for p in problems] == ["unknown controller setting 'toy'",
                                             "unknown controller mode 'toy'"]


def test_a_law_cannot_take_the_name_of_a_setting_or_a_source():
    for taken in ("damping_ratio", "hic", "cartesian"):
        clash = type("Clash", (ToyLaw,), {"name": taken})
        with pytest.raises(ValueError, match="is taken"):
            register_law(clash)


def test_the_host_keys_are_the_config_fields():
    assert HOST_KEYS == {*ControllerConfig.settings_fields(), "smoothing"}
