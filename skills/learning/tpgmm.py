"""Task-parameterised GMM/GMR (paper 000 Eq. 7-8, 15-18, 21; Calinon's TP-GMM).

Each demonstration comes with candidate frames (rotation R, origin d). Positions are expressed in
every frame, X^(r) = R^T (X - d), time passes through unchanged, and one GMM is fitted on the stacked
per-frame data with block-diagonal covariances, so all frames share one set of responsibilities.
Reproduction for new frames: GMR in each frame gives N(mu_r(t), S_r(t)), mapped to the world as
N(R mu_r + d, R S_r R^T), and the frames are fused by a product of Gaussians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.learning._checks import as_samples
from skills.learning.gaussian import product_of_gaussians
from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.io import data_hash


@dataclass(frozen=True)
class Frame:
    """A candidate reference frame: rotation (d x d, columns are the frame axes in the world) and
    origin (d,) in the world."""

    rotation: np.ndarray
    origin: np.ndarray

    def __post_init__(self):
        R = np.asarray(self.rotation, float)
        d = np.asarray(self.origin, float).ravel()
        if R.shape != (d.size, d.size):
            raise ValueError(f"frame rotation {R.shape} does not match origin of size {d.size}")
        if not np.allclose(R.T @ R, np.eye(d.size), atol=1e-6):
            raise ValueError("frame rotation must be orthonormal (R^T R = I)")
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "origin", d)

    def to_local(self, X: np.ndarray) -> np.ndarray:
        """World positions (N, d) -> frame coordinates R^T (X - d)."""
        return (X - self.origin) @ self.rotation

    def to_world(self, X: np.ndarray) -> np.ndarray:
        return X @ self.rotation.T + self.origin


def as_frame(frame, dim: int, where: str) -> Frame:
    """`frame` as a Frame of dimension `dim`: a Frame, or any object with a `rotation` and an `origin`
    (or `translation`), such as the task frames of `skills.learning.demonstration`."""
    if not isinstance(frame, Frame):
        rotation = getattr(frame, "rotation", None)
        origin = getattr(frame, "origin", getattr(frame, "translation", None))
        if rotation is None or origin is None:
            raise ValueError(f"{where} is a {type(frame).__name__}; expected a Frame(rotation, origin) or "
                             f"an object with 'rotation' and 'origin' (or 'translation') attributes")
        try:
            frame = Frame(rotation, origin)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    if frame.origin.size != dim:
        raise ValueError(f"{where} has dimension {frame.origin.size}, but the positions have dimension {dim}")
    return frame


def _check_frames(frames, n_frames: int | None, dim: int, where: str) -> list[Frame]:
    frames = list(frames)
    if n_frames is not None and len(frames) != n_frames:
        raise ValueError(f"{where}: expected {n_frames} frames, got {len(frames)}")
    return [as_frame(f, dim, f"{where}: frame {j}") for j, f in enumerate(frames)]


class TPGMM:
    """Task-parameterised GMM over [time, position] with F frames."""

    model_type = "tpgmm"

    def __init__(self, gmm: GMM, n_frames: int, dim: int):
        self.gmm = gmm
        self.n_frames = n_frames
        self.dim = dim
        self.training_data_hash = gmm.training_data_hash
        block = 1 + dim
        self.frame_gmr = [GMR(_block(gmm, j, block), [0]) for j in range(n_frames)]

    @classmethod
    def fit(cls, demos, frames, params: EMParams | int) -> TPGMM:
        """demos: list of (t (N,), x (N, d)); frames: one list of F frames per demo (Frame objects, or
        objects with rotation and origin/translation such as a Demonstration's frames)."""
        if not isinstance(params, EMParams):
            params = EMParams(n_components=params, init="time")
        if len(demos) == 0 or len(demos) != len(frames):
            raise ValueError(f"need one frame list per demonstration; got {len(demos)} demos, {len(frames)}")
        first = np.asarray(demos[0][1], float)
        dim = 1 if first.ndim == 1 else first.shape[1]
        n_frames = len(frames[0])
        rows, raw = [], []
        for i, ((t, x), fr) in enumerate(zip(demos, frames, strict=True)):
            t = np.asarray(t, float).ravel()
            x = as_samples(x, f"demo {i} positions", n_features=dim)
            if x.shape[0] != t.size:
                raise ValueError(f"demo {i}: {t.size} times but {x.shape[0]} positions")
            fr = _check_frames(fr, n_frames, dim, f"demo {i}")
            rows.append(np.hstack([np.hstack([t[:, None], f.to_local(x)]) for f in fr]))
            raw.append(np.hstack([t[:, None], x] + [np.r_[f.rotation.ravel(), f.origin][None].repeat(1, 0)
                                                     .repeat(t.size, 0) for f in fr]))
        Z = np.vstack(rows)
        block = 1 + dim  # [t, position in frame j]; a frame's position coordinates share a unit
        gmm = GMM.fit(Z, params, covariance_blocks=[block] * n_frames,
                      unit_groups=[range(j * block + 1, (j + 1) * block) for j in range(n_frames)])
        gmm.training_data_hash = data_hash(np.vstack(raw))
        return cls(gmm, n_frames, dim)

    def predict(self, t, frames, return_covariance: bool = False):
        """World positions (N, d) at times t for new frames (fused over frames)."""
        frames = _check_frames(frames, self.n_frames, self.dim, "predict")
        T = np.asarray(t, float).reshape(-1, 1)
        means, covs = [], []
        for f, reg in zip(frames, self.frame_gmr, strict=True):
            m, S = reg.predict(T, return_covariance=True)
            means.append(f.to_world(m))
            covs.append(f.rotation @ S @ f.rotation.T)
        mu, cov = product_of_gaussians(np.stack(means), np.stack(covs))
        return (mu, cov) if return_covariance else mu

    # ----- the per-frame layout (pbdlib / Calinon's TP-GMM) --------------------------------------
    def to_frame_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(priors (K,), means (D, F, K), covariances (D, D, F, K)) with D = 1 + dim ([time,
        position in frame j]): the layout of pbdlib's TP-GMM. Copies; the cross-frame blocks of
        the stacked GMM are zero by construction and are not part of it."""
        K, F, D = self.gmm.n_components, self.n_frames, 1 + self.dim
        means = self.gmm.means.reshape(K, F, D).transpose(2, 1, 0).copy()
        covs = np.empty((D, D, F, K))
        for j in range(F):
            sl = slice(j * D, (j + 1) * D)
            covs[:, :, j, :] = self.gmm.covariances[:, sl, sl].transpose(1, 2, 0)
        return self.gmm.priors.copy(), means, covs

    @classmethod
    def from_frame_layout(cls, priors, means, covariances) -> TPGMM:
        """A TPGMM from the per-frame layout: priors (K,), means (D, F, K), covariances (D, D, F, K)
        with D = 1 + dim and time first in every frame (restacked into one GMM with block-diagonal
        covariances, time repeated per frame, as `fit` builds it)."""
        priors = np.asarray(priors, float).ravel()
        means = np.asarray(means, float)
        covs = np.asarray(covariances, float)
        if means.ndim != 3 or covs.shape != means.shape[:1] + means.shape:
            raise ValueError(f"means must be (D, F, K) and covariances (D, D, F, K); got {means.shape} and "
                             f"{covs.shape}")
        D, F, K = means.shape
        if priors.shape != (K,):
            raise ValueError(f"priors must have {K} entries (one per component); got {priors.shape}")
        if D < 2:
            raise ValueError(f"each frame needs time and at least one position coordinate; got D = {D}")
        stacked = np.zeros((K, F * D, F * D))
        for j in range(F):
            sl = slice(j * D, (j + 1) * D)
            stacked[:, sl, sl] = covs[:, :, j, :].transpose(2, 0, 1)
        gmm = GMM(priors, means.transpose(2, 1, 0).reshape(K, F * D), stacked)
        return cls(gmm, F, D - 1)

    def to_arrays(self):
        header, arrays = self.gmm.to_arrays()
        header.update(n_frames=self.n_frames, dim=self.dim)
        return header, arrays

    @classmethod
    def from_arrays(cls, header, arrays):
        return cls(GMM.from_arrays(header, arrays), header["n_frames"], header["dim"])


def _block(gmm: GMM, j: int, block: int) -> GMM:
    """The marginal GMM of frame j's block (same priors: responsibilities are shared)."""
    sl = slice(j * block, (j + 1) * block)
    g = GMM(gmm.priors, gmm.means[:, sl], gmm.covariances[:, sl, sl])
    g.training_data_hash = gmm.training_data_hash
    return g
