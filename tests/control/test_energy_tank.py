"""The energy tank's bookkeeping of what it cannot pay (overdrawn energy)."""

import numpy as np
import pytest

from skills.control.energy_tank import EnergyTank, TankParams


def test_a_stiffness_step_beyond_the_tank_is_overdrawn_by_what_it_lacks():
    tank = EnergyTank(TankParams(epsilon_J=0.05, initial_J=0.5, max_J=1.0), dt_s=0.001)
    e, v, d = np.array([0.0, 0.03, 0.0]), np.zeros(3), np.zeros(3)
    k_prev, k = np.full(3, 10.0), np.array([10.0, 2000.0, 10.0])
    tank.update(k, k_prev, d, e, v)  # draws 1/2 * 1990 * 0.03^2 = 0.8955 J from 0.5 J
    assert tank.energy_J == pytest.approx(0.5 - 0.8955)
    assert tank.overdrawn_J == pytest.approx(0.05 - (0.5 - 0.8955))
    tank.update(k_prev, k, d, e, v)  # the stiffness back down gives the energy back: overdrawn stays
    assert tank.energy_J == pytest.approx(0.5)
    assert tank.overdrawn_J == pytest.approx(0.05 - (0.5 - 0.8955))
    tank.reset()
    assert tank.overdrawn_J == 0.0


def test_a_tank_that_never_reaches_its_floor_is_not_overdrawn():
    tank = EnergyTank(TankParams(), dt_s=0.001)
    e, v = np.full(3, 0.001), np.full(3, 0.01)
    for _ in range(100):
        tank.update(np.full(3, 600.0), np.full(3, 500.0), np.full(3, 10.0), e, v)
    assert tank.energy_J > tank.params.epsilon_J
    assert tank.overdrawn_J == 0.0


def test_the_law_books_the_time_the_tank_holds_the_stiffness_back():
    """A step to the reference's stiffness at a 40 mm error (position holding after a force-tracking
    phase at k_min) costs more than the tank holds: with the tank, the law holds k back and books the
    time; without it, the tank is overdrawn."""
    from skills.control.laws.base import ReferenceTargets
    from skills.control.laws.qp import QpImpedance, QpImpedanceWithoutTank
    from tests.control.test_qp_stiffness import _bare_law

    e, v, mass = np.array([0.0, 0.04, 0.0]), np.zeros(3), np.ones(3)
    targets = ReferenceTargets(posture_q=np.zeros(7))  # no desired force: hold at the reference's K
    for cls, enabled in ((QpImpedance, True), (QpImpedanceWithoutTank, False)):
        law = _bare_law(cls)
        law.k = np.full(3, 10.0)
        for _ in range(5):
            law._choose_impedance(e, v, mass, law.k, targets)
        if enabled:
            assert law.tank.energy_J >= law.tank.params.epsilon_J
            assert law.tank.held_s == pytest.approx(0.005)
            assert law.k[1] < 1000.0  # the reference's 1000 N/m would need 0.79 J of 0.45
            assert law.tank.overdrawn_J == 0.0
        else:
            assert law.k[1] == 1000.0
            assert law.tank.held_s == 0.0
            assert law.tank.overdrawn_J == pytest.approx(0.05 - (0.5 - 0.5 * 990.0 * 0.04 ** 2))
