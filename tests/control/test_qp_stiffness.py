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


def lbfgsb_reference(prob: QpProblem, p: QpParams = PARAMS) -> tuple[np.ndarray, np.ndarray, float]:
    """(k, xi, cost) of paper 002's problem by L-BFGS-B (`_lbfgsb`). Without the tank row the problem
    separates by axis, and each axis is solved on its own (so that the tiny R terms that decide
    among equally good forces are resolved to the precision of that axis's cost, not of the sum); if
    those solutions together meet the tank row they are the optimum with it too; otherwise the
    three axes are solved at once."""
    k, xi = np.zeros(3), np.zeros(3)
    for i in range(3):
        keep = np.arange(3) == i
        big = np.full(3, 1e9)
        k_i, xi_i, _ = _lbfgsb(QpProblem(
            e=np.where(keep, prob.e, 0.0), v=np.where(keep, prob.v, 0.0), F_d=np.where(keep, prob.F_d, 0.0),
            F_min=None if prob.F_min is None else np.where(keep, prob.F_min, -big),
            F_max=None if prob.F_max is None else np.where(keep, prob.F_max, big), mass_kg=prob.mass_kg,
            k_prev=prob.k_prev, tank_headroom_J=None), p)
        k[i], xi[i] = k_i[i], xi_i[i]
    d = 2.0 * xi * np.sqrt(k * prob.mass_kg)
    if prob.tank_headroom_J is not None:
        k_prev = np.clip(prob.k_prev, p.k_min_N_m, p.k_max_N_m)
        drawn = 0.5 * np.dot(prob.e ** 2, k - k_prev) - prob.dt_s * prob.sigma * np.dot(prob.v ** 2, d)
        if drawn > prob.tank_headroom_J + 1e-12:
            return _lbfgsb(prob, p)
    return k, xi, _cost(prob, k, d, p)


def _lbfgsb(prob: QpProblem, p: QpParams = PARAMS) -> tuple[np.ndarray, np.ndarray, float]:
    """(k, xi, cost) of paper 002's problem in its own variables (k, xi), the three axes at once, by
    scipy's L-BFGS-B (the paper's optimiser): the k and xi bounds are its native box bounds; the force
    bounds and the tank row enter through an augmented-Lagrangian (PHR) outer loop, run until they are
    met to 1e-11. The same objective as the QP, tie-break included; from several starts, as the problem
    is not convex in (k, xi)."""
    e, v, F_d, m = (np.asarray(a, dtype=float) for a in (prob.e, prob.v, prob.F_d, prob.mass_kg))
    S_k = p.k_max_N_m
    xi_max = np.asarray(p.xi_max)
    k_prev = np.clip(prob.k_prev, p.k_min_N_m, p.k_max_N_m)
    d_ref = 2.0 * xi_max * np.sqrt(m * k_prev)
    root_m = np.sqrt(m)
    scale = 1.0 + float(np.dot(F_d, F_d))
    credit = prob.dt_s * prob.sigma
    tank = prob.tank_headroom_J is not None
    tank_scale = 1.0 / max(prob.tank_headroom_J, 1e-3) if tank else 1.0

    def parts(z):
        k = z[:3] * S_k
        root_k = np.sqrt(k)
        d = 2.0 * z[3:] * root_k * root_m
        return k, d, e * k + v * d, z[3:] * root_m * S_k / root_k, 2.0 * root_k * root_m

    def constraints(z):
        """g(z) <= 0 and its Jacobian."""
        k, d, F, dd_du, dd_dxi = parts(z)
        g, J = [], []
        for i in range(3):
            row = np.zeros(6)
            row[i], row[3 + i] = e[i] * S_k + v[i] * dd_du[i], v[i] * dd_dxi[i]
            if prob.F_max is not None:
                g.append(F[i] - prob.F_max[i])
                J.append(row)
            if prob.F_min is not None:
                g.append(prob.F_min[i] - F[i])
                J.append(-row)
        if tank:
            row = np.concatenate([0.5 * e * e * S_k - credit * v * v * dd_du, -credit * v * v * dd_dxi])
            g.append(tank_scale * (0.5 * float(np.dot(e * e, k - k_prev)) - credit * float(np.dot(v * v, d))
                                   - prob.tank_headroom_J))
            J.append(tank_scale * row)
        return np.array(g), np.array(J).reshape(len(g), 6)

    def objective(z):
        k, d, F, dd_du, dd_dxi = parts(z)
        r, rk, rd = F - F_d, k - p.k_min_N_m, d - d_ref
        f = (p.weight_force * float(r @ r) + p.weight_stiffness * float(rk @ rk)
             + p.weight_damping * float(rd @ rd))
        g_u = (2 * p.weight_force * r * (e * S_k + v * dd_du) + 2 * p.weight_stiffness * rk * S_k
               + 2 * p.weight_damping * rd * dd_du)
        g_xi = (2 * p.weight_force * r * v + 2 * p.weight_damping * rd) * dd_dxi
        return f / scale, np.concatenate([g_u, g_xi]) / scale

    bounds = [(p.k_min_N_m / S_k, 1.0)] * 3 + list(zip(p.xi_min, p.xi_max, strict=True))
    options = {"ftol": 1e-17, "gtol": 1e-14, "maxiter": 50000, "maxfun": 100000, "maxls": 50}
    best = None
    for u0 in (0.005, 0.1, 0.7):
        for x0 in (0.0, 1.0):
            z = np.concatenate([np.full(3, u0), x0 * xi_max])
            n_g = len(constraints(z)[0])
            lam, rho, violation_before = np.zeros(n_g), 10.0, math.inf
            for _ in range(60):
                def augmented(zz, lam=lam, rho=rho, n_g=n_g):
                    f, grad = objective(zz)
                    if n_g == 0:
                        return f, grad
                    g, J = constraints(zz)
                    s = np.maximum(0.0, lam + rho * g)
                    return f + (float(s @ s) - float(lam @ lam)) / (2.0 * rho), grad + J.T @ s

                z = minimize(augmented, z, jac=True, method="L-BFGS-B", bounds=bounds, options=options).x
                if n_g == 0:
                    break
                g, _ = constraints(z)
                violation = float(np.max(np.abs(np.maximum(g, -lam / rho))))
                lam = np.maximum(0.0, lam + rho * g)
                if violation < 1e-11:
                    break
                if violation > 0.25 * violation_before:
                    rho = min(10.0 * rho, 1e12)
                violation_before = violation
            g, _ = constraints(z)
            f = objective(z)[0] * scale
            if (n_g == 0 or g.max() <= 1e-9) and (best is None or f < best[1]):
                best = (z, f)
    z, f = best
    return z[:3] * S_k, z[3:], f


def _cost(prob: QpProblem, k: np.ndarray, d: np.ndarray, p: QpParams = PARAMS) -> float:
    k_prev = np.clip(prob.k_prev, p.k_min_N_m, p.k_max_N_m)
    d_ref = 2.0 * np.asarray(p.xi_max) * np.sqrt(prob.mass_kg * k_prev)
    r = prob.e * k + prob.v * d - prob.F_d
    return float(p.weight_force * r @ r + p.weight_stiffness * ((k - p.k_min_N_m) ** 2).sum()
                 + p.weight_damping * ((d - d_ref) ** 2).sum())


def _constrained_instance(rng: np.random.Generator) -> QpProblem:
    """Random step data where the constraints bind: desired forces for stiffnesses from below k_min
    to above k_max, force bounds often tighter than F_d, a tank with little headroom."""
    e = rng.uniform(0.002, 0.015, 3) * rng.choice([-1.0, 1.0], 3)
    v = rng.uniform(-0.05, 0.05, 3)
    k_wanted = np.exp(rng.uniform(math.log(3.0), math.log(12000.0), 3))
    F_d = k_wanted * e + rng.normal(0.0, 2.0, 3)
    F_min = F_max = None
    if rng.random() < 0.6:
        F_max = np.maximum(F_d, 0.0) * rng.uniform(0.3, 1.2, 3) + rng.uniform(0.0, 1.0, 3)
        F_min = np.minimum(F_d, 0.0) * rng.uniform(0.3, 1.2, 3) - rng.uniform(0.0, 1.0, 3)
    headroom = float(rng.uniform(0.0, 0.01)) if rng.random() < 0.6 else None
    return QpProblem(e=e, v=v, F_d=F_d, F_min=F_min, F_max=F_max, mass_kg=rng.uniform(1.0, 5.0, 3),
                     k_prev=np.exp(rng.uniform(math.log(10.0), math.log(5000.0), 3)),
                     tank_headroom_J=headroom)


def _active_kinds(prob: QpProblem, sol, p: QpParams = PARAMS) -> set[str]:
    """Which kinds of constraint bind at the QP's solution."""
    def near(a, b):
        return np.abs(a - b) <= 1e-7 * (1.0 + np.abs(b))

    kinds = set()
    if (prob.F_max is not None and near(sol.F_ext, prob.F_max).any()) or \
            (prob.F_min is not None and near(sol.F_ext, prob.F_min).any()):
        kinds.add("force bound")
    if (sol.xi <= 1e-9).any() or near(sol.xi, np.asarray(p.xi_max)).any():
        kinds.add("xi bound")
    if near(sol.k, p.k_min_N_m).any() or near(sol.k, p.k_max_N_m).any():
        kinds.add("k bound")
    if prob.tank_headroom_J is not None:
        k_prev = np.clip(prob.k_prev, p.k_min_N_m, p.k_max_N_m)
        credit = prob.dt_s * prob.sigma
        drawn = 0.5 * np.dot(prob.e ** 2, sol.k - k_prev) - credit * np.dot(prob.v ** 2, sol.d)
        if abs(drawn - prob.tank_headroom_J) <= 1e-9:
            kinds.add("tank row")
    return kinds


def _compare_with_lbfgsb(seed: int, instances: int) -> None:
    rng = np.random.default_rng(seed)
    counts = dict.fromkeys(("force bound", "xi bound", "k bound", "tank row"), 0)
    worst_k = worst_xi = 0.0
    used = 0
    while used < instances:
        prob = _constrained_instance(rng)
        sol = StiffnessQp(PARAMS).solve(prob)
        if sol.force_bounds_dropped:  # infeasible force bounds: not the problem L-BFGS-B solves
            continue
        used += 1
        for kind in _active_kinds(prob, sol):
            counts[kind] += 1
        k_ref, xi_ref, cost_ref = lbfgsb_reference(prob)
        assert _cost(prob, sol.k, sol.d) <= cost_ref * (1 + 1e-6) + 1e-12  # never worse than the reference
        worst_k = max(worst_k, float(np.max(np.abs(sol.k - k_ref) / k_ref)))
        worst_xi = max(worst_xi, float(np.max(np.abs(sol.xi - xi_ref) / np.asarray(PARAMS.xi_max))))
    assert worst_k <= 1e-6 and worst_xi <= 1e-6, (worst_k, worst_xi)
    for kind, n in counts.items():  # every kind of constraint binds in a good share of the instances
        assert n >= 0.2 * instances, (kind, counts)


def test_qp_matches_lbfgsb_with_every_constraint():
    _compare_with_lbfgsb(seed=11, instances=8)


@pytest.mark.slow
def test_qp_matches_lbfgsb_with_every_constraint_many():
    _compare_with_lbfgsb(seed=12, instances=40)


def _instance(rng, reachable=True):
    """Random step data; with `reachable`, F_d has the sign of the error (the usual case in contact)."""
    e = rng.uniform(-0.01, 0.01, 3)
    v = rng.uniform(-0.05, 0.05, 3)
    F_d = rng.uniform(0.5, 25.0, 3) * (np.sign(e) if reachable else rng.choice([-1.0, 1.0], 3))
    return QpProblem(e=e, v=v, F_d=F_d, F_min=None, F_max=None, mass_kg=rng.uniform(1.0, 5.0, 3),
                     k_prev=rng.uniform(10.0, 5000.0, 3), tank_headroom_J=None)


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
