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

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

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


# The tank's numbers in one array (so that compiled code books a step in place): its energy T (J),
# the energy drawn so far, the most it fell below epsilon, and the time it held the stiffness back.
ENERGY, DRAWN, OVERDRAWN, HELD = range(4)


def _next_energy(T, max_J, dt_s, k, k_prev, d, e, v):
    """T after one period with stiffness k (was k_prev) and damping d at error e, error rate v."""
    sigma = 1.0 if T < max_J else 0.0
    dissipated = dt_s * sigma * (d[0] * (v[0] * v[0]) + d[1] * (v[1] * v[1]) + d[2] * (v[2] * v[2]))
    drawn = 0.5 * ((k[0] - k_prev[0]) * (e[0] * e[0]) + (k[1] - k_prev[1]) * (e[1] * e[1])
                   + (k[2] - k_prev[2]) * (e[2] * e[2]))
    T_next = T + dissipated - drawn
    return T_next if T_next < max_J else max_J


def _book(values, epsilon_J, max_J, dt_s, k, k_prev, d, e, v):
    """Book one period (see `_next_energy`) in `values`; returns the new energy."""
    drawn = 0.5 * ((k[0] - k_prev[0]) * (e[0] * e[0]) + (k[1] - k_prev[1]) * (e[1] * e[1])
                   + (k[2] - k_prev[2]) * (e[2] * e[2]))
    values[DRAWN] += drawn if drawn > 0.0 else 0.0
    T = next_energy(values[ENERGY], max_J, dt_s, k, k_prev, d, e, v)
    values[ENERGY] = T
    lack = epsilon_J - T
    if lack > values[OVERDRAWN]:
        values[OVERDRAWN] = lack
    return T


if njit is not None:
    # numba's cache of the law's step (`qp_kernels.impedance_step_w`), which calls these, is keyed
    # on qp_kernels.py: after changing them here, touch that file so that it is compiled anew
    next_energy = njit(cache=True)(_next_energy)
    book = njit(cache=True)(_book)
else:  # pragma: no cover
    next_energy, book = _next_energy, _book


class EnergyTank:
    """Tank energy T (J) and state x_t = sqrt(2 T); `next_energy` and `update` per control period.

    The numbers live in `values` (indices `ENERGY`, `DRAWN`, `OVERDRAWN`, `HELD`), which the
    compiled step of the `qp` law books in place; the properties read and write them."""

    def __init__(self, params: TankParams, dt_s: float) -> None:
        self.params = params
        self.dt_s = dt_s
        self.values = np.zeros(4)
        self.values[ENERGY] = params.initial_J

    def reset(self) -> None:
        """Energy back to its start value, drawn and overdrawn energy to 0 (the held time stays)."""
        self.values[ENERGY] = self.params.initial_J
        self.values[DRAWN] = 0.0
        self.values[OVERDRAWN] = 0.0

    @property
    def energy_J(self) -> float:
        return float(self.values[ENERGY])

    @property
    def drawn_J(self) -> float:
        """Energy the stiffness increases drew so far (what a variable stiffness without a tank injects)."""
        return float(self.values[DRAWN])

    @property
    def overdrawn_J(self) -> float:
        """The most the energy fell below epsilon so far: what the stiffness variations injected beyond
        what the tank held (0 while the floor holds; the ablation's figure with the tank disabled)."""
        return float(self.values[OVERDRAWN])

    @property
    def held_s(self) -> float:
        """Time in which the tank held the stiffness back (booked by the law that applies the floor)."""
        return float(self.values[HELD])

    @held_s.setter
    def held_s(self, value: float) -> None:
        self.values[HELD] = value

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
        return float(next_energy(self.energy_J, self.params.max_J, self.dt_s, k, k_prev, d, e, v))

    def update(self, k: np.ndarray, k_prev: np.ndarray, d: np.ndarray, e: np.ndarray, v: np.ndarray) -> float:
        """Book one period (see `next_energy`); returns the new energy."""
        p = self.params
        return float(book(self.values, p.epsilon_J, p.max_J, self.dt_s, k, k_prev, d, e, v))
