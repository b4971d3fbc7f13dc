"""The tank ablation in MuJoCo (trees/scalpel_bumped.yaml): a person bumps the arm sideways near the
end of the cut; when the law returns to holding position at the large error, the tank holds the
stiffness back under qp, and its bookkeeping goes below epsilon under qp_notank."""

import pytest

from executive.execute import execute_on_session
from executive.loader import load_tree
from sim.session import open_session

pytestmark = pytest.mark.slow

EPSILON_J = 0.05  # the law's default tank_epsilon_J


def _run(obj: str, mode: str) -> dict:
    doc = load_tree("trees/scalpel_bumped.yaml", obj)
    controller = {**doc.controller, "mode": mode}
    session = open_session(doc.scene, controller=controller, object_name=obj)
    return execute_on_session(doc, session, mode=mode)


def test_the_tank_binds_under_qp_and_is_overdrawn_without_it_on_penoplex():
    qp, notank = _run("penoplex", "qp"), _run("penoplex", "qp_notank")
    task_qp, task_notank = qp["metrics"]["task"], notank["metrics"]["task"]
    assert qp["status"] == "SUCCESS" and task_qp["depth_reached"]
    assert task_qp["tank_energy_min_J"] >= EPSILON_J - 1e-12  # the floor holds
    assert task_qp["tank_held_s"] > 0.0  # because the tank held the stiffness back
    assert task_qp["tank_overdrawn_J"] == 0.0
    assert task_notank["tank_energy_min_J"] < EPSILON_J  # without it the stiffness steps overdraw it
    assert task_notank["tank_overdrawn_J"] == pytest.approx(EPSILON_J - task_notank["tank_energy_min_J"])
    assert task_notank["tank_drawn_J"] > task_qp["tank_drawn_J"]
