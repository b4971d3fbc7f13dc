"""DAQP's C API used directly (`skills.control.daqp_c`): the same solutions, step after step, as
DAQP's Python interface, and the version guard."""

import importlib.metadata

import daqp
import numpy as np

from executive.bench.control import random_qp_problem
from skills.control import daqp_c
from skills.control.qp_stiffness import QpParams, QpProblem, StiffnessQp, _DaqpModel


def _stream(rng, count):
    """Random step data with every constraint in play, some steps a small move of the previous one
    (so that warm starts keep working sets) and some fresh (so that they do not); in some, the force
    bounds ask for more stiffness than an empty tank can pay (DAQP fails, the bounds are dropped)."""
    prob = None
    for _ in range(count):
        if prob is None or rng.random() < 0.5:
            prob = random_qp_problem(rng)
            F_d = prob.F_d
            if rng.random() < 0.1:  # a force the previous stiffness cannot give, and no energy to stiffen
                prob.k_prev = np.full(3, 20.0)
                prob.F_min, prob.F_max = np.minimum(0.9 * F_d, F_d), np.maximum(0.9 * F_d, F_d)
                prob.tank_headroom_J = 0.0
        else:
            prob = QpProblem(e=prob.e * (1.0 + rng.normal(0.0, 0.01, 3)), v=prob.v, F_d=prob.F_d,
                             F_min=prob.F_min, F_max=prob.F_max, mass_kg=prob.mass_kg, k_prev=prob.k_prev,
                             tank_headroom_J=prob.tank_headroom_J)
        yield prob


def test_the_c_api_is_used_with_the_pinned_daqp():
    assert importlib.metadata.version("daqp") == daqp_c.VERSION
    assert daqp_c.AVAILABLE, daqp_c.UNAVAILABLE_REASON
    assert StiffnessQp(QpParams()).backend == "daqp C API"


class _CountingModel(daqp.Model):
    """daqp.Model that counts its failed solves (after which the next solve starts cold)."""

    failures = 0

    def solve(self):
        result = super().solve()
        _CountingModel.failures += result[2] < 0
        return result


def test_the_c_api_gives_the_python_interfaces_solutions_step_after_step(monkeypatch):
    monkeypatch.setattr(daqp, "Model", _CountingModel)
    direct, python = StiffnessQp(QpParams()), StiffnessQp(QpParams())
    python._daqp = _DaqpModel()
    rng = np.random.default_rng(5)
    for step, prob in enumerate(_stream(rng, 1500)):
        if step == 700:  # a reset mid-stream: both set DAQP up afresh
            direct.reset()
            python.reset()
        a, b = direct.solve(prob), python.solve(prob)
        assert (a.solves, a.kkt_steps, a.status, a.force_bounds_dropped) == (
            b.solves, b.kkt_steps, b.status, b.force_bounds_dropped), step
        np.testing.assert_allclose(a.k, b.k, rtol=1e-12, atol=0.0)
        np.testing.assert_allclose(a.d, b.d, rtol=1e-12, atol=1e-300)
    assert _CountingModel.failures > 50  # the cold restart after a failure is exercised


def test_another_daqp_version_falls_back_with_a_reason(monkeypatch):
    monkeypatch.setattr(importlib.metadata, "version", lambda name: "0.12.0")
    lib, reason = daqp_c._load()
    assert lib is None
    assert "daqp 0.12.0 is installed" in reason and daqp_c.VERSION in reason
