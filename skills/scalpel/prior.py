"""The behaviour prior of paper 002: GMR from (time, material) to the desired position, velocity,
force and the demonstration's progress.

Input U = [t, M] with M the material category (`MATERIALS.index(name)`: cork 0, pvc 1, penoplex 2);
output V = [x_d (3), v_d (3), F_d (3), s] with positions relative to the entry point on the sheet
surface (base axes, cut along +x) and s = t / T the progress through the demonstration (the cut
ends where s reaches 1). One GMM is fitted per material over [t, V]; the joint GMM over [t, M, V]
takes each material's components with M at its code (variance `CATEGORY_VARIANCE`, uncorrelated),
so conditioning on M selects that material's components and GMR on t does the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.learning.gmm import GMM
from skills.learning.gmr import GMR

MATERIALS: tuple[str, ...] = ("cork", "pvc", "penoplex")
CATEGORY_VARIANCE = 1e-4
OUTPUTS = 10  # x_d (3), v_d (3), F_d (3), s


def material_code(name: str) -> float:
    if name not in MATERIALS:
        raise ValueError(f"unknown material {name!r}; the prior knows {', '.join(MATERIALS)}")
    return float(MATERIALS.index(name))


def joint_gmm(per_material: dict[str, GMM]) -> GMM:
    """The GMM over [t, M, V] from one GMM over [t, V] per material (module doc)."""
    priors, means, covs = [], [], []
    share = 1.0 / len(per_material)
    for name, gmm in per_material.items():
        code = material_code(name)
        for k in range(gmm.n_components):
            mu, S = gmm.means[k], gmm.covariances[k]
            m = np.concatenate([[mu[0], code], mu[1:]])
            C = np.zeros((len(m), len(m)))
            C[0, 0], C[0, 2:], C[2:, 0], C[2:, 2:] = S[0, 0], S[0, 1:], S[1:, 0], S[1:, 1:]
            C[1, 1] = CATEGORY_VARIANCE
            priors.append(share * gmm.priors[k])
            means.append(m)
            covs.append(C)
    joint = GMM(np.array(priors), np.array(means), np.array(covs))
    joint.training_data_hash = "+".join(g.training_data_hash or "" for g in per_material.values())
    return joint


@dataclass
class PriorSample:
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    force_N: np.ndarray
    progress: float


class BehaviourPrior:
    """Queries of the trained GMR for one material."""

    def __init__(self, gmr: GMR, material: str) -> None:
        if gmr.n_inputs != 2 or gmr.n_outputs != OUTPUTS:
            raise ValueError(f"a scalpel behaviour prior maps 2 inputs to {OUTPUTS} outputs; this GMR maps "
                             f"{gmr.n_inputs} to {gmr.n_outputs} (retrain with `hybridtree train scalpel`)")
        self.gmr = gmr
        self.material = material
        self.code = material_code(material)

    def at(self, t_s: float) -> PriorSample:
        y = self.gmr.predict_one(np.array([t_s, self.code]))
        return PriorSample(y[0:3], y[3:6], y[6:9], float(y[9]))

    def batch(self, t_s: np.ndarray) -> np.ndarray:
        """(N, 10) outputs at times `t_s`."""
        t_s = np.asarray(t_s, dtype=float)
        return self.gmr.predict(np.c_[t_s, np.full(len(t_s), self.code)])

    def duration_s(self, t_max_s: float = 60.0, dt_s: float = 0.01) -> float:
        """The time where the progress output reaches 1 (the end of the demonstrated cut)."""
        t = np.arange(0.0, t_max_s, dt_s)
        s = self.batch(t)[:, 9]
        done = np.flatnonzero(s >= 1.0)
        return float(t[done[0]]) if done.size else t_max_s

    def force_bounds_N(self, duration_s: float, dt_s: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """Per axis min and max of F_d over the cut (paper 002: F_min = min F_d, F_max = max F_d)."""
        F = self.batch(np.arange(0.0, duration_s + dt_s, dt_s))[:, 6:9]
        return F.min(axis=0), F.max(axis=0)
