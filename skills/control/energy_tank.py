"""Energy tank (Ferraguti et al. 2013 style) paying for stiffness variations (paper 002: T >= epsilon).

The storage of a variable spring is V = 1/2 e^T K e with e = x - x_d. Changing K from K_prev to K at
the error e adds 1/2 e^T (K - K_prev) e to V without any power entering through the ports: that
energy is drawn from the tank. The tank is filled by the power the damping dissipates,
sigma e_dot^T D e_dot (sigma = 1 while T < T_max), and by the spring energy released when the
stiffness decreases; energy above T_max is not stored (it stays dissipated). With the tank state
x_t, T(x_t) = 1/2 x_t^2, one control period of length dt gives

    T_next = min(T_max, T + dt sigma sum_i d_i v_i^2 - 1/2 sum_i (k_i - k_prev,i) e_i^2)

which is linear in the next step's stiffness k and damping d, so `T_next >= epsilon` is a linear
constraint of the stiffness QP (`skills.control.qp_stiffness`). With the tank disabled (ablation)
the same bookkeeping runs without the constraint and without the floor: the tank then shows the
energy that would have been injected (T below epsilon, or negative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FLOOR_BAND_J = 1e-6
"""Energy above epsilon that still counts as the tank being at its floor (its constraint binding)."""


@dataclass(frozen=True)
class TankParams:
    """Tank energies in J: the floor epsilon, the start value and the cap."""

    epsilon_J: float = 0.05
    initial_J: float = 0.5
    max_J: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 < self.epsilon_J < self.initial_J <= self.max_J:
            raise ValueError(f"tank energies need 0 < epsilon_J < initial_J <= max_J, got "
                             f"{self.epsilon_J}, {self.initial_J}, {self.max_J}")


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """a . b of two 3-vectors on Python floats (numpy's dot costs more than the arithmetic here)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return a0 * b0 + a1 * b1 + a2 * b2


class EnergyTank:
    """Tank energy T (J) and state x_t = sqrt(2 T); `budget` and `update` per control period."""

    def __init__(self, params: TankParams, dt_s: float) -> None:
        self.params = params
        self.dt_s = dt_s
        self.energy_J = params.initial_J
        self.drawn_J = 0.0
        """Energy the stiffness increases drew so far (what a variable stiffness without a tank injects)."""
        self.overdrawn_J = 0.0
        self.held_s = 0.0
        """The most the energy fell below epsilon so far: what the stiffness variations injected beyond
        what the tank held (0 while the floor holds; the ablation's figure with the tank disabled)."""
        self.held_s = 0.0
        """Time in which the tank held the stiffness back (booked by the law that applies the floor)."""

    def reset(self) -> None:
        self.energy_J = self.params.initial_J
        self.drawn_J = 0.0
        self.overdrawn_J = 0.0

    @property
    def state(self) -> float:
        """x_t with T = 1/2 x_t^2 (negative energy, possible only with the tank disabled: -sqrt(2|T|))."""
        T = self.energy_J
        return math.copysign(math.sqrt(2.0 * abs(T)), T)

    @property
    def sigma(self) -> float:
        """1 while the tank may store the dissipated energy, 0 when full."""
        return 1.0 if self.energy_J < self.params.max_J else 0.0

    def next_energy(self, k: np.ndarray, k_prev: np.ndarray, d: np.ndarray, e: np.ndarray,
                    v: np.ndarray) -> float:
        """T after one period with stiffness k (was k_prev) and damping d at error e, error rate v."""
        dissipated = self.dt_s * self.sigma * _dot(d, v * v)
        drawn = 0.5 * _dot(k - k_prev, e * e)
        return min(self.params.max_J, self.energy_J + dissipated - drawn)

    def update(self, k: np.ndarray, k_prev: np.ndarray, d: np.ndarray, e: np.ndarray, v: np.ndarray) -> float:
        """Book one period (see `next_energy`); returns the new energy."""
        self.drawn_J += max(0.0, 0.5 * _dot(k - k_prev, e * e))
        self.energy_J = T = self.next_energy(k, k_prev, d, e, v)
        self.overdrawn_J = max(self.overdrawn_J, self.params.epsilon_J - T)
        return T
