"""The sheet cutting model (energy balance of a steady cut), the demonstrator and the behaviour prior."""

import math

import numpy as np
import pytest

from sim.tasks.scalpel.materials import MATERIALS
from sim.tasks.scalpel.sheet_model import SheetCut


@pytest.mark.parametrize("name", list(MATERIALS))
def test_a_steady_cut_obeys_the_energy_balance(name):
    """Drawn at constant depth d and speed v: F_x = -G_c(v) d - friction, F_z = G_c(v) d cot(45 deg)
    (+ the vertical share of nothing: friction acts along the motion), once the edge is engaged."""
    mat = MATERIALS[name]
    cut = SheetCut(mat, x_min_m=-0.01, x_max_m=0.2, surface_z_m=0.0)
    edge = np.array([math.cos(cut.edge.edge_angle_rad), 0.0, math.sin(cut.edge.edge_angle_rad)])
    d, v, dt = 0.6 * mat.target_depth_m, 0.01, 0.001
    x = np.array([0.0, 0.0, -d])
    forces = []
    for _ in range(8000):
        forces.append(cut.step(x, edge, np.array([v, 0.0, 0.0])))
        x = x + np.array([v * dt, 0.0, 0.0])
    F = np.mean(forces[-2000:], axis=0)
    G = mat.cutting_toughness_J_m2 * (1.0 + v / cut.numerics.toughness_speed_m_s)
    depth_cut = d - G / (cut.numerics.line_stiffness_N_m2 * math.cos(math.radians(45)))  # elastic offset
    assert F[2] == pytest.approx(G * d, rel=0.05)
    friction = mat.friction * (F[2] / math.cos(math.radians(45)))
    assert -F[0] == pytest.approx(G * d + friction, rel=0.15)
    grooved = cut.groove_m[(cut.cell_x() > 0.02) & (cut.cell_x() < 0.06)]
    assert np.median(grooved) == pytest.approx(depth_cut, rel=0.05)


def test_no_force_above_the_surface_or_outside_the_sheet():
    cut = SheetCut(MATERIALS["cork"], x_min_m=0.0, x_max_m=0.1, surface_z_m=0.0)
    edge = np.array([math.sqrt(0.5), 0.0, math.sqrt(0.5)])
    assert not cut.step(np.array([0.05, 0.0, 0.001]), edge, np.zeros(3)).any()
    assert not cut.step(np.array([0.5, 0.0, -0.001]), edge, np.zeros(3)).any()


def test_the_demonstrator_reaches_the_target_depth():
    from sim.tasks.scalpel.demonstrator import demonstrate

    demo = demonstrate(MATERIALS["pvc"], np.random.default_rng(0))
    assert demo["meta"]["cut_depth_m"] >= 0.9 * MATERIALS["pvc"].target_depth_m
    # the commanded path is deeper than the reached one by the impedance's sag F_z / K_demo
    assert demo["x_d"][:, 2].min() < demo["x"][:, 2].min() - 1e-3


def test_the_shipped_prior_gives_each_material_its_own_force_profile():
    from skills.learning.io import load_model
    from skills.scalpel.prior import MATERIALS as PRIOR_MATERIALS
    from skills.scalpel.prior import BehaviourPrior
    from skills.tasks import get_task

    gmr = load_model(get_task("scalpel").models_dir / "prior.npz", expected_type="gmr")
    peaks = {}
    for name in PRIOR_MATERIALS:
        prior = BehaviourPrior(gmr, name)
        T = prior.duration_s()
        lo, hi = prior.force_bounds_N(T)
        assert 3.0 < T < 30.0
        assert lo[0] < -3.0 and hi[2] > 3.0  # drag against +x, the sheet pushes the blade up
        peaks[name] = hi[2]
    assert peaks["pvc"] > peaks["cork"] > peaks["penoplex"]


def test_the_prior_refuses_an_unknown_material():
    from skills.scalpel.prior import material_code

    with pytest.raises(ValueError, match="cork, pvc, penoplex"):
        material_code("oak")
