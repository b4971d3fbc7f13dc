"""Training the decoupled cutting model (paper 000 section 4.2) and its fit quality.

Per vegetable and cutting style: position by TP-GMM over [t, x] with 4 components and 2 candidate
frames (start point, end point), stiffness by GMM/GMR on the SPD manifold over [t, K] with 6
components and 1 frame (the camera). A pooled model per style (all vegetables cut in that style)
serves strategies tried on a vegetable that was never demonstrated in that style.

Fit quality is measured leave-one-out over the demonstrations of a group: fit on the others,
reproduce the held-out one from its own frames and compare (position RMS and the end point on the
board; stiffness by the affine-invariant distance and the relative Frobenius error).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skills.learning import spd
from skills.learning.demonstration import Demonstration, load_demonstration
from skills.learning.gmm import EMParams
from skills.learning.io import save_model
from skills.learning.tp_spd_gmm import TPSPDGMM
from skills.learning.tpgmm import TPGMM, Frame

CUTTING_STYLES: dict[str, str] = {"potato": "slice", "cucumber": "slice", "carrot": "saw", "eggplant": "saw"}
"""Cutting style demonstrated for each vegetable (paper 000 section 4)."""
POSITION_COMPONENTS = 4
STIFFNESS_COMPONENTS = 6
POSITION_FRAMES = ("start", "end")
STIFFNESS_FRAMES = ("camera",)
DEFAULT_DATA_DIR = Path(__file__).resolve().parent / "demonstrations"
"""The committed demonstrations (written by `sim.tasks.cutting.demonstrator`)."""


def load_group(data_dir: Path, vegetable: str, style: str) -> list[Demonstration]:
    """The demonstrations `<vegetable>_<style>_*.npz` in `data_dir`, in index order."""
    if not Path(data_dir).is_dir():
        raise FileNotFoundError(f"the demonstration folder {data_dir} does not exist (hint: --data names a "
                                f"folder of <vegetable>_<style>_<n>.npz files)")
    files = sorted(Path(data_dir).glob(f"{vegetable}_{style}_*.npz"))
    if not files:
        raise FileNotFoundError(
            f"no demonstrations {vegetable}_{style}_*.npz in {data_dir} (hint: generate them there with "
            f"python -m sim.tasks.cutting.demonstrator --seed 0 --out {data_dir})"
        )
    demos = [load_demonstration(f) for f in files]
    for f, d in zip(files, demos, strict=True):
        missing = [n for n in POSITION_FRAMES + STIFFNESS_FRAMES if n not in d.frames]
        if missing or d.K is None:
            raise ValueError(f"{f}: a cutting demonstration needs stiffness K and frames "
                             f"{POSITION_FRAMES + STIFFNESS_FRAMES}; missing {missing or ['K']}")
    return demos


def position_frames(demo: Demonstration) -> list[Frame]:
    return [Frame(demo.frames[n].rotation, demo.frames[n].translation) for n in POSITION_FRAMES]


def stiffness_rotations(demo: Demonstration) -> list[np.ndarray]:
    return [demo.frames[n].rotation for n in STIFFNESS_FRAMES]


def fit_position(demos: list[Demonstration], n_components: int = POSITION_COMPONENTS) -> TPGMM:
    params = EMParams(n_components=n_components, init="time", reg_covar=1e-4)
    return TPGMM.fit([(d.t, d.x) for d in demos], [position_frames(d) for d in demos], params)


STIFFNESS_SUBSAMPLE = 4
"""The stiffness profiles vary slowly (EMG co-activation): fitted on every 4th sample (25 Hz)."""


def fit_stiffness(demos: list[Demonstration], n_components: int = STIFFNESS_COMPONENTS,
                  subsample: int = STIFFNESS_SUBSAMPLE) -> TPSPDGMM:
    params = EMParams(n_components=n_components, init="time", reg_covar=1e-4)
    return TPSPDGMM.fit([(d.t[::subsample], d.K[::subsample]) for d in demos],
                        [stiffness_rotations(d) for d in demos], params)


@dataclass(frozen=True)
class FitQuality:
    """Leave-one-out errors of one group (means over the held-out demonstrations)."""

    position_rms_mm: float
    position_rms_mm_max: float
    end_point_error_mm: float
    stiffness_distance: float
    stiffness_rel_error: float


@dataclass(frozen=True)
class FoldErrors:
    """Errors on one held-out demonstration (one leave-one-out fold)."""

    position_rms_m: float
    end_point_error_m: float
    stiffness_distance: float
    stiffness_rel_error: float


def _end_point_error_m(demo: Demonstration, x_hat: np.ndarray) -> float:
    """Distance between the lowest reproduced point and the lowest demonstrated point."""
    return float(np.linalg.norm(x_hat[np.argmin(x_hat[:, 2])] - demo.x[np.argmin(demo.x[:, 2])]))


def fold_errors(demos: list[Demonstration], i: int, n_position: int = POSITION_COMPONENTS,
                n_stiffness: int = STIFFNESS_COMPONENTS) -> FoldErrors:
    """Fit on all demonstrations but `demos[i]` and reproduce that one from its own frames.

    The folds are independent of each other, so they can run in any order or process."""
    held, rest = demos[i], demos[:i] + demos[i + 1:]
    x_hat = fit_position(rest, n_position).predict(held.t, position_frames(held))
    step = max(1, held.t.size // 100)  # SPD-GMR on 100 samples is enough for the statistics
    t_s, K_s = held.t[::step], held.K[::step]
    K_hat = fit_stiffness(rest, n_stiffness).predict(t_s, stiffness_rotations(held))
    rel = np.linalg.norm(K_hat - K_s, axis=(1, 2)) / np.linalg.norm(K_s, axis=(1, 2))
    return FoldErrors(float(np.sqrt(np.mean(np.sum((x_hat - held.x) ** 2, axis=1)))),
                      _end_point_error_m(held, x_hat), float(np.mean(spd.distance(K_s, K_hat))),
                      float(np.mean(rel)))


def fit_quality(folds: list[FoldErrors]) -> FitQuality:
    """A group's leave-one-out quality from its folds (in demonstration order)."""
    pos_rms = [f.position_rms_m for f in folds]
    return FitQuality(1e3 * float(np.mean(pos_rms)), 1e3 * float(np.max(pos_rms)),
                      1e3 * float(np.mean([f.end_point_error_m for f in folds])),
                      float(np.mean([f.stiffness_distance for f in folds])),
                      float(np.mean([f.stiffness_rel_error for f in folds])))


def leave_one_out(demos: list[Demonstration], n_position: int = POSITION_COMPONENTS,
                  n_stiffness: int = STIFFNESS_COMPONENTS) -> FitQuality:
    return fit_quality([fold_errors(demos, i, n_position, n_stiffness) for i in range(len(demos))])


MODEL_PARTS = ("position", "stiffness")
"""The two files of a cutting model NAME: NAME_position.npz and NAME_stiffness.npz."""


def model_names(name: str) -> tuple[str, str]:
    """File stems of a cutting model's two parts: (position, stiffness)."""
    return f"{name}_{MODEL_PARTS[0]}", f"{name}_{MODEL_PARTS[1]}"


def fit_group(demos: list[Demonstration]) -> tuple[TPGMM, TPSPDGMM]:
    """A group's two models, fitted on all its demonstrations: (position, stiffness)."""
    return fit_position(demos), fit_stiffness(demos)


def save_group(models: tuple[TPGMM, TPSPDGMM], name: str, out_dir: Path) -> list[Path]:
    """Write a group's models as `<name>_position.npz` and `<name>_stiffness.npz`."""
    return [save_model(m, Path(out_dir) / f"{stem}.npz")
            for m, stem in zip(models, model_names(name), strict=True)]


def train_group(demos: list[Demonstration], name: str, out_dir: Path) -> list[Path]:
    """Fit on all demonstrations of a group and write `<name>_position.npz`, `<name>_stiffness.npz`."""
    return save_group(fit_group(demos), name, out_dir)


def groups(vegetables: list[str] | None = None) -> dict[str, list[tuple[str, str]]]:
    """Model name -> (vegetable, style) groups it is trained on: one per vegetable, one pooled per style."""
    chosen = list(vegetables or CUTTING_STYLES)
    unknown = [v for v in chosen if v not in CUTTING_STYLES]
    if unknown:
        raise ValueError(f"unknown vegetable(s) {unknown}; known: {', '.join(CUTTING_STYLES)}")
    out = {f"{v}_{CUTTING_STYLES[v]}": [(v, CUTTING_STYLES[v])] for v in chosen}
    if vegetables is None:
        for style in sorted(set(CUTTING_STYLES.values())):
            out[style] = [(v, s) for v, s in CUTTING_STYLES.items() if s == style]
    return out
