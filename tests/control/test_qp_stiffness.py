"""The stiffness QP of paper 002 against scipy's L-BFGS-B (the paper's solver), and the energy tank's
floor under random references and forces."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from skills.control.energy_tank import EnergyTank, TankParams
from skills.control.qp_stiffness import QpParams, QpProblem, StiffnessQp

PARAMS = QpParams()


def _lbfgsb_axis(e, v, f, m, k_prev, p=PARAMS, axis=0):
    """One axis of the paper's problem in its own variables (k, xi), box bounds only, by L-BFGS-B
    from a grid of starts (the problem is not convex in (k, xi)); the same tie-break term as the QP."""
    xi_max = p.xi_max[axis]
    c = 2.0 * xi_max * math.sqrt(m)
    d_ref = c * math.sqrt(k_prev)
    S_k = p.k_max_N_m

    def cost(z):
        k, xi = z[0] * S_k, z[1]
        d = 2.0 * xi * math.sqrt(k * m)
        F = e * k + v * d
        return (p.weight_force * (F - f) ** 2 + p.weight_stiffness * (k - p.k_min_N_m) ** 2
                + p.weight_damping * (d - d_ref) ** 2)

    best = None
    bounds = [(p.k_min_N_m / S_k, 1.0), (p.xi_min[axis], xi_max)]
    for u0 in (0.005, 0.1, 0.7):
        for x0 in (0.0, xi_max):
            r = minimize(cost, [u0, x0], method="L-BFGS-B", bounds=bounds,
                         options={"ftol": 1e-16, "gtol": 1e-13, "maxiter": 20000, "maxfun": 50000})
            if best is None or r.fun < best.fun:
                best = r
    return best.x[0] * S_k, best.x[1], best.fun


def _instance(rng, reachable=True):
    """Random step data; with `reachable`, F_d has the sign of the error (the usual case in contact)."""
    e = rng.uniform(-0.01, 0.01, 3)
    v = rng.uniform(-0.05, 0.05, 3)
    F_d = rng.uniform(0.5, 25.0, 3) * (np.sign(e) if reachable else rng.choice([-1.0, 1.0], 3))
    return QpProblem(e=e, v=v, F_d=F_d, F_min=None, F_max=None, mass_kg=rng.uniform(1.0, 5.0, 3),
                     k_prev=rng.uniform(10.0, 5000.0, 3), tank_headroom_J=None)


@pytest.mark.parametrize("reachable", [True, False])
def test_qp_matches_lbfgsb_on_random_instances(reachable):
    rng = np.random.default_rng(1 if reachable else 2)
    qp = StiffnessQp(PARAMS)
    worst_k = worst_xi = worst_cost = 0.0
    for _ in range(4):
        prob = _instance(rng, reachable)
        sol = qp.solve(prob)
        for i in range(3):
            k_ref, xi_ref, cost_ref = _lbfgsb_axis(prob.e[i], prob.v[i], prob.F_d[i], prob.mass_kg[i],
                                                   prob.k_prev[i], axis=i)
            d = sol.d[i]
            d_ref = 2.0 * PARAMS.xi_max[i] * math.sqrt(prob.mass_kg[i] * np.clip(prob.k_prev[i], 10, 5000))
            cost = ((prob.e[i] * sol.k[i] + prob.v[i] * d - prob.F_d[i]) ** 2
                    + PARAMS.weight_stiffness * (sol.k[i] - PARAMS.k_min_N_m) ** 2
                    + PARAMS.weight_damping * (d - d_ref) ** 2)
            assert cost <= cost_ref * (1 + 1e-6) + 1e-12  # never worse than the reference
            worst_cost = max(worst_cost, abs(cost - cost_ref) / max(cost_ref, 1e-12))
            worst_k = max(worst_k, abs(sol.k[i] - k_ref) / k_ref)
            worst_xi = max(worst_xi, abs(sol.xi[i] - xi_ref) / PARAMS.xi_max[i])
    assert worst_k <= 1e-6 and worst_xi <= 1e-6, (worst_k, worst_xi, worst_cost)


def test_the_solution_respects_every_bound_and_the_force_bounds():
    rng = np.random.default_rng(3)
    qp = StiffnessQp(PARAMS)
    for _ in range(100):
        prob = _instance(rng)
        prob.F_min = -np.full(3, 8.0)
        prob.F_max = np.full(3, 8.0)
        sol = qp.solve(prob)
        assert np.all(sol.k >= PARAMS.k_min_N_m - 1e-9) and np.all(sol.k <= PARAMS.k_max_N_m + 1e-9)
        assert np.all(sol.xi >= -1e-12) and np.all(sol.xi <= np.array(PARAMS.xi_max) + 1e-9)
        kept = sol.force_bounds_dropped == 0
        if kept:
            assert np.all(np.abs(sol.F_ext) <= 8.0 + 1e-6)


def test_the_tank_constraint_limits_the_stiffness_increase():
    qp = StiffnessQp(PARAMS)
    e = np.array([0.01, 0.0, 0.0])
    prob = QpProblem(e=e, v=np.zeros(3), F_d=np.array([20.0, 0.0, 0.0]), F_min=None, F_max=None,
                     mass_kg=np.ones(3), k_prev=np.full(3, 10.0), tank_headroom_J=0.01)
    sol = qp.solve(prob)
    # F_d wants k = 2000 N/m; the tank pays 1/2 (k - 10) e^2 <= 0.01 J, so k <= 210 N/m
    assert sol.k[0] == pytest.approx(210.0, rel=1e-6)


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), enabled=st.booleans())
def test_the_tank_never_falls_below_epsilon(seed, enabled):
    """Random references (error, error rate, desired force, bounds) and random external-force-like
    jumps of the error, 300 steps: with the tank on, T >= epsilon at every step; with it off, the
    same bookkeeping runs without the floor."""
    from skills.control.laws.base import ReferenceTargets
    from skills.control.laws.qp import QpImpedance

    rng = np.random.default_rng(seed)
    law = _bare_law(QpImpedance, tank_enabled=enabled)
    targets = ReferenceTargets(posture_q=np.zeros(7))
    e = rng.uniform(-0.02, 0.02, 3)
    lowest = math.inf
    for step in range(300):
        if step % 20 == 0:  # a new reference and a new external force every 20 ms
            targets.desired_force_N = rng.uniform(-40.0, 40.0, 3) if rng.random() < 0.8 else None
            targets.force_min_N = -np.abs(rng.uniform(0.0, 50.0, 3)) if rng.random() < 0.5 else None
            targets.force_max_N = np.abs(rng.uniform(0.0, 50.0, 3)) if rng.random() < 0.5 else None
            e = e + rng.uniform(-0.02, 0.02, 3)
        v = rng.normal(0.0, 0.05, 3)
        e = e + v * 0.001
        law._choose_impedance(e, v, rng.uniform(1.0, 5.0, 3), law.k, targets)
        lowest = min(lowest, law.tank.energy_J)
    if enabled:
        assert lowest >= law.tank.params.epsilon_J - 1e-12


class _Reference:
    K = np.eye(6) * 1000.0


def _bare_law(cls, **settings):
    """The law without an arm: `_choose_impedance` needs only the settings, the QP and the tank."""
    law = cls.__new__(cls)
    config = cls.Config(**settings)
    from skills.control.qp_stiffness import QpParams as _P

    law.config = config
    law.qp_params = _P(k_min_N_m=config.k_min_N_m, k_max_N_m=config.k_max_N_m,
                       xi_max=(config.xi_max_x, config.xi_max_y, config.xi_max_z))
    law.qp = StiffnessQp(law.qp_params)
    law.tank = EnergyTank(TankParams(config.tank_epsilon_J, config.tank_initial_J, config.tank_max_J), 0.001)
    law.xi_max = np.array(law.qp_params.xi_max)
    law.k = np.full(3, 100.0)
    law.context = type("Ctx", (), {"reference": _Reference()})()
    return law
