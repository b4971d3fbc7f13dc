"""The ply's contact model (Winkler foundation) and its cells."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tasks.layup.ply import PlyGrid, PlyParams, contact_patch


def test_the_patch_pressure_integrates_to_the_normal_force():
    p = PlyParams()
    R, w, N = 0.025, 0.04, 15.0
    a, pressure = contact_patch(N, R, w, p)
    # Winkler: p(x) = k_f (delta - x^2 / 2R), delta = a^2 / 2R; its integral over [-a, a] times w is N
    x = np.linspace(-a, a, 20001)
    delta = a * a / (2 * R)
    force = np.trapezoid(p.foundation_modulus_Pa_m * (delta - x * x / (2 * R)), x) * w
    assert force == pytest.approx(N, rel=1e-6)
    assert pressure == pytest.approx(N / (2 * a * w))
    assert 50e3 < pressure < 400e3  # the press the demonstration makes is inside the band


def test_cells_under_the_patch_are_consolidated_or_damaged_by_the_pressure():
    grid = PlyGrid(np.array([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]]), PlyParams())
    roll, axle = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    grid.press(np.array([0.0525, 0.05]), roll, axle, 0.001, 0.04, 100e3)
    assert grid.consolidated.sum() == 8 and grid.coverage == pytest.approx(8 / 400)
    grid.press(np.array([0.0125, 0.05]), roll, axle, 0.001, 0.04, 10e3)  # too soft: nothing
    assert grid.consolidated.sum() == 8
    grid.press(np.array([0.0525, 0.05]), roll, axle, 0.001, 0.04, 900e3)  # too hard: damaged
    assert grid.damaged_fraction == pytest.approx(8 / 400) and grid.coverage == 0.0
