"""Joint-space variable stiffness from a Cartesian stiffness (paper 000, Eq. 22).

K_jr = J^T K_g J maps the desired tool stiffness into joint space; Eq. 22 then maps the joint
stiffness into the robot's operational range [K_min, K_max]:

    K_j = K_min + (K_jr - K_min)^2 / (K_max - K_min)

The paper writes the map for a matrix and says the reproduced stiffness is "normalized and mapped to
a reasonable operational range" without saying how. We apply Eq. 22 to the stiffness *level* of
K_jr (its largest eigenvalue k) and scale the whole matrix by f(k) / k, so K_j keeps K_jr's shape:
the tool stiffness J K_j^-1 J^T keeps the learned principal axes and ratios, and only its level is
reshaped. (Mapping every eigenvalue instead crushes the small ones, the wrist's and the rotational
ones, to K_min: the knife then turns freely in the hand.) The normalisation: when the reference says
how stiff its profile gets at most (`peak_ratio` = current / peak Cartesian level), K_max is the
joint level the peak would have in the current configuration, k / peak_ratio, bounded by the robot's
K_max. The profile's peak then keeps its stiffness and lower levels are lowered quadratically; with
no peak given, K_max is the robot's. Eigenvalues below K_min (the null direction of J for the 7-joint
arm included) are raised to K_min, a soft null-space posture spring.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from skills.control import kernels


def map_level(k: float, k_min: float, k_max: float) -> float:
    """Eq. 22 on a stiffness level (N m/rad), after clipping it into [k_min, k_max]."""
    if not k_max > k_min:
        raise ValueError(f"joint stiffness bounds need k_max > k_min, got k_min={k_min}, k_max={k_max}")
    kc = min(max(k, k_min), k_max)
    return k_min + (kc - k_min) ** 2 / (k_max - k_min)


class JointStiffnessMap:
    """K_j(J, K_g) per Eq. 22 (level form, see the module doc) with a reusable eigen-solver."""

    def __init__(self, n: int, k_min: float, k_max: float) -> None:
        map_level(0.0, k_min, k_max)  # validates the bounds
        self.k_min = k_min
        self.k_max = k_max
        self._w = np.empty(n)
        self._V = np.empty((n, n))

    def operating_max(self, level: float, peak_ratio: float | None) -> float:
        """K_max of Eq. 22 for this level: the peak's joint level, within the robot's range."""
        if peak_ratio is None:
            return self.k_max
        return float(operating_max(level, peak_ratio, self.k_min, self.k_max))

    def __call__(self, J: np.ndarray, K_g: np.ndarray, peak_ratio: float | None = None,
                 handover: Callable[[float], float] | None = None) -> np.ndarray:
        """handover: filters the normalisation over time (the law's `NormalisationHandover`, given
        1 / peak_ratio, the peak's level relative to the current one), so that a change of reference
        (a new peak) reshapes the stiffness smoothly; None: unfiltered."""
        w, V = self._w, self._V
        kernels.stiffness_eigen(J, K_g, w, V)  # compiled: K_jr = J^T K_g J, ascending eigenvalues
        level = float(w[-1])
        if handover is not None:
            if peak_ratio is None:
                handover.reset()
            else:
                peak_ratio = 1.0 / handover(1.0 / peak_ratio)
        K_j = np.empty_like(V)
        kernels.stiffness_assemble(w, V, self.k_min, self.operating_max(level, peak_ratio), K_j)
        return K_j


@kernels.jit
def operating_max(level, peak_ratio, k_min, k_max):
    """K_max of Eq. 22 for a stiffness level and a peak ratio: min(k_max, max(level / peak_ratio,
    k_min (1 + 1e-9))), as Python's min and max take them (the first argument wins ties; compiled law
    steps call it too)."""
    x = level / peak_ratio
    lo = k_min * (1.0 + 1e-9)
    x = lo if lo > x else x
    return x if x < k_max else k_max
