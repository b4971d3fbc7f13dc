"""Training of the scalpel behaviour prior from the demonstrations (paper 002, GMR behaviour prior).

Per material, a GMM over [t, x_d, v_d, F, s] (`COMPONENTS` components, time-slice initialisation,
25 Hz samples),
joined into one GMM over [t, M, ...] (`skills.scalpel.prior`) and saved as the GMR
`scalpel/prior`. `leave_one_out` fits on all but one demonstration of a material and reproduces
the held-out one: RMS errors of position, velocity and force.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.io import save_model
from skills.scalpel.prior import MATERIALS, BehaviourPrior, joint_gmm

DEFAULT_DATA_DIR = Path(__file__).resolve().parent / "demonstrations"
COMPONENTS = 10
EVERY = 4
"""Fit on every 4th sample of the 100 Hz demonstrations (25 Hz)."""


@dataclass
class Demonstration:
    material: str
    t: np.ndarray
    x_d: np.ndarray
    v_d: np.ndarray
    F: np.ndarray
    meta: dict

    def samples(self) -> np.ndarray:
        s = self.t / self.t[-1]
        return np.c_[self.t, self.x_d, self.v_d, self.F, s]


def load_demonstrations(data_dir: Path, material: str) -> list[Demonstration]:
    paths = sorted(Path(data_dir).glob(f"{material}_*.npz"))
    if not paths:
        raise FileNotFoundError(f"no demonstrations {material}_*.npz in {data_dir} (hint: write them with "
                                f"`python -m sim.tasks.scalpel.demonstrator --out {data_dir}`)")
    demos = []
    for path in paths:
        with np.load(path, allow_pickle=False) as f:
            meta = json.loads(str(f["meta"]))
            demos.append(Demonstration(material, f["t"], f["x_d"], f["v_d"], f["F"], meta))
    return demos


def fit_material(demos: list[Demonstration]) -> GMM:
    X = np.concatenate([d.samples()[::EVERY] for d in demos])
    return GMM.fit(X, EMParams(n_components=COMPONENTS, init="time", reg_covar=1e-4, tol=1e-4, max_iter=100))


def fit_prior(demos_by_material: dict[str, list[Demonstration]]) -> GMR:
    gmm = joint_gmm({m: fit_material(d) for m, d in demos_by_material.items()})
    return GMR(gmm, in_idx=[0, 1])


def train(data_dir: Path, out_dir: Path) -> tuple[Path, GMR, dict[str, list[Demonstration]]]:
    demos = {m: load_demonstrations(data_dir, m) for m in MATERIALS}
    gmr = fit_prior(demos)
    out_dir.mkdir(parents=True, exist_ok=True)
    return save_model(gmr, out_dir / "prior.npz"), gmr, demos


@dataclass
class FitQuality:
    position_rms_mm: float
    velocity_rms_mm_s: float
    force_rms_N: float


def reproduction_error(prior: BehaviourPrior, demo: Demonstration) -> FitQuality:
    y = prior.batch(demo.t)
    rms = lambda a, b: float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))  # noqa: E731
    return FitQuality(1e3 * rms(y[:, 0:3], demo.x_d), 1e3 * rms(y[:, 3:6], demo.v_d), rms(y[:, 6:9], demo.F))


def leave_one_out(demos_by_material: dict[str, list[Demonstration]], material: str) -> FitQuality:
    """Mean errors over the material's demonstrations, each reproduced by a prior fitted without it
    (the other materials' components do not affect this material's regression: M selects them)."""
    errors = []
    demos = demos_by_material[material]
    for i, held in enumerate(demos):
        gmm = joint_gmm({material: fit_material([d for j, d in enumerate(demos) if j != i])})
        errors.append(reproduction_error(BehaviourPrior(GMR(gmm, in_idx=[0, 1]), material), held))
    return FitQuality(*(float(np.mean([getattr(e, f) for e in errors]))
                        for f in ("position_rms_mm", "velocity_rms_mm_s", "force_rms_N")))
