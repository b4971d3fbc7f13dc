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


def test_qp_cuts_cork_to_its_length_and_leaves_the_sheet_below_the_force_limit():
    """The prior waits for the blade, so the cut reaches its 80 mm; at the end the force stops when
    the blade leaves the sheet, so the tool is not thrown into the uncut sheet (it was, at 67 N)."""
    doc = load_tree("trees/scalpel.yaml", "cork")
    report = _run("cork", "qp")
    task = report["metrics"]["task"]
    assert report["status"] == "SUCCESS" and task["depth_reached"]
    assert task["cut_length_m"] >= 0.95 * 0.08
    assert task["contact_force_max_N"] < doc.params["force_limit_N"]
    assert task["tank_energy_min_J"] >= 0.05 - 1e-12
