"""Damping designed critical for the actual task-space (or joint-space) inertia.

For the closed loop  Lambda e_ddot + D e_dot + K e = 0  with inertia Lambda and stiffness K (both
symmetric, Lambda positive definite), solve the generalised eigenproblem K v = w Lambda v with
V^T Lambda V = I. In modal coordinates the loop decouples into unit-mass oscillators with stiffness
w_i, so the modal damping 2 zeta sqrt(w_i) makes every mode damped with ratio zeta exactly:

    D = 2 zeta Lambda V diag(sqrt(w)) V^T Lambda

("double diagonalisation"; Albu-Schaeffer et al. 2003). It changes the damping only: the stiffness
the tool shows under a static force stays K (no operational-space gain scaling).
"""

from __future__ import annotations

import numpy as np

from skills.control import kernels


class CriticalDamping:
    """Reusable solver for D(K, Lambda, zeta); `floor_rad_s` keeps zero-stiffness modes damped.

    Compiled (`skills.control.kernels.critical_damping`): at 3x3 to 7x7 an eigen-solver call
    from Python costs more than its arithmetic."""

    def __init__(self, n: int, floor_rad_s: float = 0.0) -> None:
        self.n = n
        self.floor_sq = floor_rad_s * floor_rad_s

    def __call__(self, K: np.ndarray, Lambda: np.ndarray, zeta: float,
                 out: np.ndarray | None = None) -> np.ndarray:
        """D for K, Lambda and zeta, into `out` where given (e.g. a block of a larger damping matrix)."""
        D = np.empty((self.n, self.n)) if out is None else out
        damping_into(K, Lambda, float(zeta), self.floor_sq, D)
        return D


@kernels.jit
def damping_into(K, Lambda, zeta, floor_sq, D):
    """D critical for K and Lambda into `D`; NaN where the state is not finite or Lambda not positive
    definite (NaN torques, which the torque limiter replaces). Compiled law steps call it too."""
    if not kernels.critical_damping(K, Lambda, zeta, floor_sq, D):
        D[:, :] = np.nan


def critical_damping(K: np.ndarray, Lambda: np.ndarray, zeta: float = 1.0) -> np.ndarray:
    """One-off version of `CriticalDamping` (see module doc)."""
    return CriticalDamping(K.shape[0])(K, Lambda, zeta)
