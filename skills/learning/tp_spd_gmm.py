"""Task-parameterised GMM/GMR for stiffness on the SPD manifold (paper 000 Eq. 7, 20-21).

Stiffness goes into frame r as K^(r) = R^T K R and comes back as R K R^T. One SPD-GMM per frame
(time input, SPD output) is fitted with shared responsibilities (the E-step adds the frames' log
densities); reproduction runs SPD-GMR in each new frame, maps each result and its covariance to
the world, and fuses them by a product of Gaussians on the manifold.
"""

from __future__ import annotations

import numpy as np

from skills.learning import spd
from skills.learning._checks import as_samples
from skills.learning.gaussian import product_of_gaussians
from skills.learning.gmm import EMParams, initial_responsibilities, regularisation
from skills.learning.io import data_hash
from skills.learning.log_domain import logsumexp_rows
from skills.learning.manifolds import SPDSpace
from skills.learning.spd import rotation_coords_map
from skills.learning.spd_gmm import ManifoldGMM, ManifoldGMR, _m_step


def rotate_stiffness(K, R):
    """K^(r) = R^T K R (world -> frame)."""
    return spd.symmetrise(np.swapaxes(R, -1, -2) @ K @ R)


def spd_product_of_gaussians(means, covariances, *, tol=1e-10, max_iter=50):
    """Product of Gaussians on the SPD manifold: the point X with sum_j Lambda_j Log_X(K_j) = 0, where
    Lambda_j are the precisions transported from K_j to X. Returns X and the fused covariance at X."""
    X, cov = spd_products_of_gaussians(np.asarray(means, float)[None], np.asarray(covariances, float)[None],
                                       tol=tol, max_iter=max_iter)
    return X[0], cov[0]


def spd_products_of_gaussians(means, covariances, *, tol=1e-10, max_iter=50):
    """`spd_product_of_gaussians` at B points at once: means (B, F, n, n), covariances (B, F, m, m)
    -> X (B, n, n), covariances (B, m, m). Each point iterates from the Karcher mean of its factors
    until its own update is below tol, exactly as it would alone; the matrix work of all points still
    iterating is done together."""
    means = np.asarray(means, float)
    covariances = np.asarray(covariances, float)
    B, F = means.shape[:2]
    X = spd.karcher_means(means)
    cov = np.empty((B, covariances.shape[-1], covariances.shape[-1]))
    active = np.arange(B)
    for _ in range(max_iter):
        Xa, Ka = X[active], means[active]
        u = np.stack([spd.log_coords(Xa, Ka[:, j]) for j in range(F)])
        T = np.stack([spd.coords_transport(Ka[:, j], Xa) for j in range(F)])
        covs = T @ np.swapaxes(covariances[active], 0, 1) @ np.swapaxes(T, -1, -2)
        step, cov[active] = product_of_gaussians(u, covs)
        X[active] = spd.exp_coords(Xa, step)
        active = active[~(np.abs(step).max(-1) < tol)]
        if active.size == 0:
            break
    return X, cov


class TPSPDGMM:
    """Per-frame SPD-GMMs over (time, stiffness) with shared responsibilities."""

    model_type = "tp_spd_gmm"

    def __init__(self, frame_models: list[ManifoldGMM]):
        self.frame_models = frame_models
        self.frame_gmr = [ManifoldGMR(m) for m in frame_models]
        self.training_data_hash = frame_models[0].training_data_hash

    @property
    def n_frames(self) -> int:
        return len(self.frame_models)

    @classmethod
    def fit(cls, demos, rotations, params: EMParams | int) -> TPSPDGMM:
        """demos: list of (t (N,), K (N, n, n)); rotations: per demo, a list of F frame rotations."""
        if not isinstance(params, EMParams):
            params = EMParams(n_components=params, init="time")
        if len(demos) == 0 or len(demos) != len(rotations):
            raise ValueError("need one list of frame rotations per demonstration")
        n = np.asarray(demos[0][1]).shape[-1]
        space = SPDSpace(n)
        F = len(rotations[0])
        T = np.concatenate([np.asarray(t, float).ravel() for t, _ in demos])[:, None]
        Ks = space.check(np.concatenate([np.asarray(K, float) for _, K in demos]))
        T = as_samples(T, "times", min_samples=2 * params.n_components)
        local = []
        for j in range(F):
            parts = []
            for i, ((_, K), Rs) in enumerate(zip(demos, rotations, strict=True)):
                if len(Rs) != F:
                    raise ValueError(f"demo {i}: expected {F} frame rotations, got {len(Rs)}")
                parts.append(rotate_stiffness(np.asarray(K, float), np.asarray(Rs[j], float)))
            local.append(np.concatenate(parts))
        coords = [space.to_coords_world(Y) for Y in local]
        resp = initial_responsibilities(np.hstack([T] + coords), params)
        # per frame, on its own [t, tangent coordinates] (the coordinates share a unit)
        tangent = [range(1, 1 + space.coord_dim)]
        regs = [regularisation(np.hstack([T, u]), params, tangent) for u in coords]
        steps = [_m_step(space, T, Y, resp, reg, 1) for Y, reg in zip(local, regs, strict=True)]
        models = [ManifoldGMM(space, *s.parameters) for s in steps]
        prev = -np.inf
        for _ in range(params.max_iter):
            log_p = sum(m.component_log_densities(T, Y, s.residuals)
                        for m, Y, s in zip(models, local, steps, strict=True))
            weighted = log_p + np.log(np.maximum(models[0].priors, 1e-300))
            norm = logsumexp_rows(weighted)
            ll = float(norm.mean())
            converged = params.stops(ll, prev)
            if converged and params.stopping == "gain":
                break
            prev = ll
            resp = np.exp(weighted - norm)
            steps = [_m_step(space, T, Y, resp, reg, 1, s)
                     for s, Y, reg in zip(steps, local, regs, strict=True)]
            models = [ManifoldGMM(space, *s.parameters) for s in steps]
            if converged:
                break
        digest = data_hash(T, Ks, np.asarray(rotations, float))
        for m in models:
            m.em_params, m.training_data_hash = params, digest
        return cls(models)

    def predict(self, t, rotations):
        """World stiffness (N, n, n) at times t for new frame rotations (one per frame)."""
        if len(rotations) != self.n_frames:
            raise ValueError(f"expected {self.n_frames} frame rotations, got {len(rotations)}")
        Tq = np.asarray(t, float).reshape(-1, 1)
        means, covs = [], []
        for R, reg in zip(rotations, self.frame_gmr, strict=True):
            R = np.asarray(R, float)
            K_local, S_local = reg.predict(Tq, return_covariance=True)
            A = rotation_coords_map(R)
            means.append(spd.symmetrise(R @ K_local @ R.T))
            covs.append(A @ S_local @ A.T)
        return spd_products_of_gaussians(np.stack(means, 1), np.stack(covs, 1))[0]

    def to_arrays(self):
        header, arrays = {"n_frames": self.n_frames}, {}
        for j, m in enumerate(self.frame_models):
            h, a = m.to_arrays()
            header[f"frame{j}"] = h
            arrays.update({f"frame{j}_{k}": v for k, v in a.items()})
        return header, arrays

    @classmethod
    def from_arrays(cls, header, arrays):
        models = []
        for j in range(header["n_frames"]):
            prefix = f"frame{j}_"
            sub = {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}
            models.append(ManifoldGMM.from_arrays(header[f"frame{j}"], sub))
        return cls(models)
