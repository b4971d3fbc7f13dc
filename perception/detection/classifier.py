"""Object classes from colour and shape features, with an explicit "unknown".

Features of one segmented object (all measured, none from the simulator):
  length_m, width_m, height_m       the board-plane box and the height above the board
  hue_cos, hue_sin                  circular mean hue (saturation-weighted) of the object's pixels
  saturation, value                 mean HSV saturation and value (0..1)
  taper                             |ridge height at +0.3 L - at -0.3 L| / height (carrot, eggplant)
  roundness                         1 - mean ridge height at +-0.4 L / height (peaked: potato)

`GaussianClassifier`: one Gaussian per class with a diagonal covariance whose standard deviations
have a floor per feature (what a real vegetable of that kind may vary by), trained on rendered
images. An object whose squared Mahalanobis distance to every class exceeds the chi-square quantile
`reject_quantile` is "unknown"; otherwise the class of highest likelihood, with its posterior as
confidence. Saved as .npz with a JSON header.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from perception.detection.localisation import Placement
from perception.detection.result import UNKNOWN

__all__ = ["FEATURE_NAMES", "FEATURE_STD_FLOOR", "GaussianClassifier", "object_features"]

FEATURE_NAMES: tuple[str, ...] = (
    "length_m",
    "width_m",
    "height_m",
    "hue_cos",
    "hue_sin",
    "saturation",
    "value",
    "taper",
    "roundness",
)
FEATURE_STD_FLOOR = np.array([0.012, 0.006, 0.006, 0.08, 0.08, 0.06, 0.06, 0.06, 0.06])
"""Smallest standard deviation per feature: natural size and colour variation of produce."""

_FORMAT = "hybridtree.perception.gaussian_classifier"
_VERSION = 1


def object_features(rgb: np.ndarray, mask: np.ndarray, placement: Placement) -> dict[str, float]:
    """The feature vector of one object (see module docstring) as a name -> value mapping."""
    m = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    if m.sum() < 10:
        m = mask.astype(bool)
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV_FULL).reshape(-1, 3)[m.ravel()] / 255.0
    ang = hsv[:, 0] * 2 * np.pi
    wsat = hsv[:, 1] + 1e-6
    hc, hs = float(np.sum(wsat * np.cos(ang)) / wsat.sum()), float(np.sum(wsat * np.sin(ang)) / wsat.sum())
    norm = max(np.hypot(hc, hs), 1e-9)
    b = placement.box_board_m
    H = max(placement.height_m, 1e-6)
    L = b.w
    z = placement.ridge_height_at
    taper = abs(float(z(np.array([0.3 * L]))[0] - z(np.array([-0.3 * L]))[0])) / H
    roundness = 1.0 - 0.5 * float(z(np.array([0.4 * L]))[0] + z(np.array([-0.4 * L]))[0]) / H
    return {
        "length_m": float(b.w),
        "width_m": float(b.h),
        "height_m": float(H),
        "hue_cos": hc / norm,
        "hue_sin": hs / norm,
        "saturation": float(hsv[:, 1].mean()),
        "value": float(hsv[:, 2].mean()),
        "taper": taper,
        "roundness": roundness,
    }


@dataclass
class GaussianClassifier:
    classes: tuple[str, ...]
    mean: np.ndarray
    """C x D."""
    std: np.ndarray
    """C x D, floored."""
    reject_quantile: float = 0.999
    n_train: tuple[int, ...] = ()

    @staticmethod
    def fit(features: np.ndarray, labels: list[str], reject_quantile: float = 0.999) -> GaussianClassifier:
        X = np.asarray(features, dtype=float)
        classes = tuple(sorted(set(labels)))
        lab = np.array(labels)
        mean = np.stack([X[lab == c].mean(axis=0) for c in classes])
        std = np.stack([X[lab == c].std(axis=0) for c in classes])
        std = np.maximum(std, FEATURE_STD_FLOOR[None, :])
        return GaussianClassifier(
            classes, mean, std, reject_quantile, tuple(int((lab == c).sum()) for c in classes)
        )

    @functools.cached_property
    def rejection_limit(self) -> float:
        """The chi-square quantile `reject_quantile` for the number of features (squared distance)."""
        from scipy.special import chdtri  # what scipy.stats.chi2.ppf evaluates, without importing scipy.stats

        return float(chdtri(self.mean.shape[1], 1.0 - self.reject_quantile))

    def mahalanobis_sq(self, x: np.ndarray) -> np.ndarray:
        return np.sum(((np.asarray(x)[None, :] - self.mean) / self.std) ** 2, axis=1)

    def predict(self, x: np.ndarray) -> tuple[str, float, dict[str, float]]:
        """(class or "unknown", confidence, squared Mahalanobis distance per class)."""
        d2 = self.mahalanobis_sq(x)
        scores = {c: float(v) for c, v in zip(self.classes, d2, strict=True)}
        limit = self.rejection_limit
        loglik = -0.5 * d2 - np.sum(np.log(self.std), axis=1)
        post = np.exp(loglik - loglik.max())
        post /= post.sum()
        k = int(np.argmin(d2))
        if d2[k] > limit:
            return UNKNOWN, float(1.0 - np.exp(-0.5 * (d2[k] - limit))), scores
        return self.classes[int(np.argmax(loglik))], float(post.max()), scores

    def save(self, path: str | Path, extra: dict | None = None) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        header = {
            "format": _FORMAT,
            "version": _VERSION,
            "classes": list(self.classes),
            "features": list(FEATURE_NAMES),
            "reject_quantile": self.reject_quantile,
            "n_train": list(self.n_train),
            **(extra or {}),
        }
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "wb") as f:  # written aside and renamed: a crash never leaves half a file
            np.savez(f, header=np.array(json.dumps(header)), mean=self.mean, std=self.std)
        tmp.replace(path)
        return path

    @staticmethod
    def load(path: str | Path) -> GaussianClassifier:
        path = Path(path)
        if not path.is_file():
            raise ValueError(
                f"classifier file {path} not found; "
                f"train it with `hybridtree bench perception --train --out {path}`"
            )
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
            if header.get("format") != _FORMAT:
                raise ValueError(f"{path}: not a perception classifier (format {header.get('format')!r})")
            if tuple(header["features"]) != FEATURE_NAMES:
                raise ValueError(
                    f"{path}: trained on features {header['features']}, this code uses "
                    f"{list(FEATURE_NAMES)}; retrain it"
                )
            return GaussianClassifier(
                tuple(header["classes"]),
                z["mean"],
                z["std"],
                float(header["reject_quantile"]),
                tuple(header.get("n_train", ())),
            )
