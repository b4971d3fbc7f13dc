"""Task-parameterised SPD-GMM: stiffness rotated into frames (R^T K R) and back (R K R^T)."""

import numpy as np
import pytest

from skills.learning import spd
from skills.learning.gmm import EMParams
from skills.learning.io import load_model, save_model
from skills.learning.tp_spd_gmm import (
    TPSPDGMM,
    rotate_stiffness,
    rotation_coords_map,
    spd_product_of_gaussians,
    spd_products_of_gaussians,
)


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def local_profile(t):
    """Stiffness in the tool frame: stiff along x early, along y late (N/m)."""
    return np.stack([np.diag([800 - 600 * s, 200 + 600 * s, 400]) for s in t])


def test_rotation_conventions_and_coordinate_map():
    R = rot_z(0.7)
    K = np.diag([100.0, 200.0, 300.0])
    local = rotate_stiffness(K, R)
    np.testing.assert_allclose(R @ local @ R.T, K, atol=1e-12)
    A = rotation_coords_map(R)
    np.testing.assert_allclose(A @ A.T, np.eye(6), atol=1e-12)
    U = spd.symmetrise(np.random.default_rng(0).normal(size=(3, 3)))
    np.testing.assert_allclose(A @ spd.mandel(U), spd.mandel(R @ U @ R.T), atol=1e-12)


def test_spd_product_of_identical_gaussians_is_the_point():
    K = np.diag([1.0, 2.0, 3.0])
    X, cov = spd_product_of_gaussians(np.stack([K, K]), np.stack([np.eye(6), np.eye(6)]))
    np.testing.assert_allclose(X, K, atol=1e-10)
    np.testing.assert_allclose(cov, 0.5 * np.eye(6), atol=1e-10)


def test_tp_spd_gmr_generalises_to_a_new_frame_rotation(tmp_path):
    t = np.linspace(0, 1, 60)
    angles = [0.0, 0.5, -0.8, 1.2]
    demos = [(t, np.stack([R @ K @ R.T for K in local_profile(t)])) for R in map(rot_z, angles)]
    rotations = [[rot_z(a), np.eye(3)] for a in angles]  # frame 0: tool (moves), frame 1: base (fixed)
    model = TPSPDGMM.fit(demos, rotations, EMParams(4, init="time"))
    R_new = rot_z(2.0)
    truth = np.stack([R_new @ K @ R_new.T for K in local_profile(t)])
    K_hat = model.predict(t, [R_new, np.eye(3)])
    assert np.linalg.eigvalsh(K_hat).min() > 0
    err = spd.distance(truth, K_hat).mean()
    print(f"TP-SPD-GMR affine-invariant error at a new frame rotation: {err:.4f}")
    assert err < 0.1
    loaded = load_model(save_model(model, tmp_path / "tp"), expected_type="tp_spd_gmm")
    np.testing.assert_allclose(loaded.predict(t[:5], [R_new, np.eye(3)]), K_hat[:5], atol=1e-9)
    with pytest.raises(ValueError, match="expected 2 frame rotations"):
        model.predict(t, [R_new])


def test_spd_products_at_many_points_are_each_points_product_to_the_bit():
    rng = np.random.default_rng(4)
    A = rng.normal(size=(30, 2, 3, 3))
    means = A @ np.swapaxes(A, -1, -2) + 0.2 * np.eye(3)
    C = rng.normal(size=(30, 2, 6, 6))
    covs = C @ np.swapaxes(C, -1, -2) + 0.1 * np.eye(6)
    X, cov = spd_products_of_gaussians(means, covs)
    for b in range(len(means)):
        X_b, cov_b = spd_product_of_gaussians(means[b], covs[b])
        assert X[b].tobytes() == X_b.tobytes() and cov[b].tobytes() == cov_b.tobytes()
