"""Reproducing a cut (paper 000 section 3.3): position by TP-GMR, stiffness by SPD-GMR, Eq. 15-21.

`CuttingModel` pairs the two trained parts of a cutting model. `reproduce` turns them into a
`CuttingProfile` for one cut: the position profile for the frames of this cut (start point = where
the tool is, end point = the detected cutting point on the board) and the stiffness profile mapped
into the robot frame by the camera rotation (Eq. 21, K_g = R K_O R^T), both on a time grid up to the
lowest point of the reproduced path (the demonstrations' press on the board; what the humans do
after that, lifting the knife, is not part of the cut).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from skills.control.kernels import jit
from skills.cutting.frames import task_frames
from skills.learning.tp_spd_gmm import TPSPDGMM
from skills.learning.tpgmm import TPGMM
from skills.motion.minimum_jerk import minimum_jerk

START_BLEND_S = 0.4
"""Time over which a reproduced profile is blended in from the tool's position at rest."""


@dataclass
class CuttingModel:
    position: TPGMM
    stiffness: TPSPDGMM

    @classmethod
    def load(cls, models: Any, name: str) -> CuttingModel:
        """Load `<name>_position` and `<name>_stiffness` through the run's model loader."""
        from skills.cutting.training import model_names

        pos_name, stiff_name = model_names(name)
        position, stiffness = models(pos_name), models(stiff_name)
        if not isinstance(position, TPGMM) or not isinstance(stiffness, TPSPDGMM):
            raise ValueError(f"model {name}: expected a TP-GMM position part and an SPD stiffness part, got "
                             f"{type(position).__name__} and {type(stiffness).__name__}")
        return cls(position, stiffness)

    def time_span_s(self) -> float:
        """End of the demonstrated time range: the last component's mean time plus two std."""
        gmm = self.position.gmm
        last = int(np.argmax(gmm.means[:, 0]))
        return float(gmm.means[last, 0] + 2.0 * np.sqrt(gmm.covariances[last, 0, 0]))


@dataclass
class CuttingProfile:
    """A reproduced cut on a time grid: t (N), x (N, 3), v (N, 3), K (N, 3, 3); t_bottom_s = t[-1]."""

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    K: np.ndarray

    @property
    def duration_s(self) -> float:
        return float(self.t[-1])

    @property
    def peak_stiffness_N_m(self) -> float:
        """The largest stiffness eigenvalue over the profile (joint_vs normalises Eq. 22 to it)."""
        return float(np.linalg.eigvalsh(self.K)[:, -1].max())

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and stiffness at time t_s (linear interpolation; clamped to the grid).
        Compiled (`interpolate_at`): a skill asks for it at every tick."""
        x, v, K = np.empty(3), np.empty(3), np.empty((3, 3))
        interpolate_at(self.t, self.x, self.v, self.K, float(t_s), x, v, K)
        return x, v, K


@jit
def interpolate_at(t, x, v, K, t_s, x_out, v_out, K_out):
    """x, v, K of a profile on the grid t at t_s into the outputs: t_s clamped to the grid, then the
    linear interpolation (1 - a) row_i + a row_i+1 on the grid interval holding it (the last one at
    its end). A convex combination of SPD matrices is SPD."""
    n = t.shape[0]
    s = t_s
    if t[0] > s:
        s = t[0]
    if t[n - 1] < s:
        s = t[n - 1]
    if s != s:  # NaN: the last interval, as a sorted search places NaN
        i = n - 2
    else:
        lo, hi = 0, n  # the number of grid times <= s
        while lo < hi:
            mid = (lo + hi) // 2
            if t[mid] <= s:
                lo = mid + 1
            else:
                hi = mid
        i = min(lo - 1, n - 2)
    a = (s - t[i]) / (t[i + 1] - t[i])
    b = 1.0 - a
    for r in range(3):
        x_out[r] = b * x[i, r] + a * x[i + 1, r]
        v_out[r] = b * v[i, r] + a * v[i + 1, r]
        for c in range(3):
            K_out[r, c] = b * K[i, r, c] + a * K[i + 1, r, c]


def reproduce(model: CuttingModel, start_m: np.ndarray, end_m: np.ndarray, R_cut: np.ndarray,
              R_camera: np.ndarray, dt_s: float = 0.01, stiffness_dt_s: float = 0.05) -> CuttingProfile:
    """The profile of one cut, up to the lowest point of the reproduced position (see module doc)."""
    span = model.time_span_s()
    t = np.arange(0.0, span + 0.5 * dt_s, dt_s)
    x = model.position.predict(t, task_frames(start_m, end_m, R_cut))
    # GMR at t = 0 is the first component's regression: a few mm off the tool and already moving.
    # The profile is blended in from the tool's position at rest over its first START_BLEND_S.
    s = minimum_jerk(t / START_BLEND_S)[0][:, None]
    start = np.asarray(start_m, dtype=float).reshape(1, 3)
    x = start + s * (x - start)
    bottom = int(np.argmin(x[:, 2]))
    bottom = max(bottom, 2)
    t, x = t[: bottom + 1], x[: bottom + 1]
    v = np.gradient(x, t, axis=0)
    v[-1] = 0.0
    t_K = np.linspace(0.0, t[-1], max(2, int(np.ceil(t[-1] / stiffness_dt_s)) + 1))
    K_coarse = model.stiffness.predict(t_K, [np.asarray(R_camera, float)])
    idx = np.clip(np.searchsorted(t_K, t, side="right") - 1, 0, t_K.size - 2)
    a = ((t - t_K[idx]) / (t_K[idx + 1] - t_K[idx]))[:, None, None]
    K = (1.0 - a) * K_coarse[idx] + a * K_coarse[idx + 1]
    return CuttingProfile(t, x, v, 0.5 * (K + np.swapaxes(K, 1, 2)))
