"""The scalpel tree in MuJoCo: the optimised stiffness reaches the depth with the desired force."""

import pytest

from executive.execute import execute_on_session
from executive.loader import load_tree
from sim.session import open_session

pytestmark = pytest.mark.slow


def _run(obj: str, mode: str) -> dict:
    doc = load_tree("trees/scalpel.yaml", obj)
    controller = {**doc.controller, "mode": mode}
    session = open_session(doc.scene, controller=controller, object_name=obj)
    return execute_on_session(doc, session, mode=mode)


def test_qp_cuts_penoplex_to_depth_with_a_lower_force_error_than_kmax():
    qp, kmax = _run("penoplex", "qp"), _run("penoplex", "kmax")
    task_qp, task_kmax = qp["metrics"]["task"], kmax["metrics"]["task"]
    assert qp["status"] == "SUCCESS" and task_qp["depth_reached"]
    assert task_qp["force_rmse_N"] < task_kmax["force_rmse_N"]
    assert task_qp["tank_energy_min_J"] >= 0.05 - 1e-12  # the law's epsilon
    assert task_kmax["cut_depth_m"] > task_qp["cut_depth_m"]  # k_max follows the commanded path: overcut
