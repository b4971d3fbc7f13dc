"""Joint-space variable stiffness from a Cartesian stiffness (paper 000, Eq. 22).

K_jr = J^T K_g J maps the desired tool stiffness into joint space; Eq. 22 then keeps the joint
stiffness inside the robot's range [K_min, K_max]:

    K_j = K_min + (K_jr - K_min)^2 / (K_max - K_min)

The paper writes the map for a matrix without saying how; we apply it to the eigenvalues of K_jr
(a matrix function, so K_j keeps K_jr's principal axes and stays SPD), after clipping them into
[K_min, K_max]: the map is monotone there and fixes both ends. K_jr is rank 6 for the 7-joint arm;
its null direction gets K_min, i.e. a soft null-space posture spring.
"""

from __future__ import annotations

import eigenpy
import numpy as np


def map_eigenvalues(k: np.ndarray, k_min: float, k_max: float) -> np.ndarray:
    """Eq. 22 on stiffness values (N m/rad), after clipping into [k_min, k_max]."""
    if not k_max > k_min:
        raise ValueError(f"joint stiffness bounds need k_max > k_min, got k_min={k_min}, k_max={k_max}")
    kc = np.clip(k, k_min, k_max)
    return k_min + (kc - k_min) ** 2 / (k_max - k_min)


class JointStiffnessMap:
    """K_j(J, K_g) per Eq. 22 with a reusable eigen-solver; also returns the eigenbasis."""

    def __init__(self, n: int, k_min: float, k_max: float) -> None:
        map_eigenvalues(np.zeros(1), k_min, k_max)  # validates the bounds
        self.k_min = k_min
        self.k_max = k_max
        self._solver = eigenpy.SelfAdjointEigenSolver(np.eye(n))

    def __call__(self, J: np.ndarray, K_g: np.ndarray) -> np.ndarray:
        s = self._solver
        s.compute(J.T.dot(K_g.dot(J)))
        V = s.eigenvectors()
        lo, hi = self.k_min, self.k_max
        scale = 1.0 / (hi - lo)
        k = [lo + (min(max(w, lo), hi) - lo) ** 2 * scale for w in s.eigenvalues().tolist()]
        return (V * k).dot(V.T)
