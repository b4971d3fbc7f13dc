"""The cutting hook's compiled frame arithmetic against its numpy formulation, on random inputs."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from sim.tasks.cutting.hook_kernels import apply_wrench, edge_in_object

RNG = np.random.default_rng(5)
EDGE_FROM_TCP = np.diag([1.0, -1.0, -1.0])


def _rotation() -> np.ndarray:
    return Rotation.random(random_state=int(RNG.integers(1 << 30))).as_matrix()


def test_edge_in_object():
    for _ in range(20):
        nv = 9
        site_pos, origin, qvel = RNG.normal(size=3), RNG.normal(size=3), RNG.normal(size=nv)
        R_tcp, R = _rotation(), _rotation()
        jacp, jacr = RNG.normal(size=(3, nv)), RNG.normal(size=(3, nv))
        p, v, w, E, jt_u = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((1, nv))
        e = np.empty(3)
        check = edge_in_object(site_pos, R_tcp.reshape(9), jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e)
        E_ref = R.T @ R_tcp @ EDGE_FROM_TCP
        for got, expected in ((p, R.T @ (site_pos - origin)), (E, E_ref), (v, R.T @ jacp @ qvel),
                              (w, R.T @ jacr @ qvel), (jt_u[0], jacp.T @ (R @ E_ref[:, 0])),
                              (e, E_ref[:, 0])):
            assert np.abs(got - expected).max() <= 1e-12 * max(1.0, np.abs(expected).max())
        expected = p @ p + v @ v + w @ w + E[:, 0] @ E[:, 0]
        assert abs(check - expected) <= 1e-12 * expected
    p[:] = 0.0
    site_pos[0] = np.nan
    check = edge_in_object(site_pos, R_tcp.reshape(9), jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e)
    assert not np.isfinite(check)


def test_apply_wrench():
    for _ in range(20):
        R, f, t = _rotation(), RNG.normal(size=3), RNG.normal(size=3)
        site, com, applied = RNG.normal(size=3), RNG.normal(size=3), RNG.normal(size=6)
        xfrc = RNG.normal(size=6)
        before_xfrc, before_applied = xfrc.copy(), applied.copy()
        norm = apply_wrench(R, np.concatenate([f, t]), site, com, applied, xfrc)
        force = R @ f
        wrench = np.concatenate([force, R @ t + np.cross(site - com, force)])
        assert np.abs(applied - wrench).max() <= 1e-12 * np.abs(wrench).max()
        assert np.abs(xfrc - (before_xfrc + wrench - before_applied)).max() <= 1e-12 * np.abs(xfrc).max()
        assert abs(norm - np.linalg.norm(force)) <= 1e-12 * norm
