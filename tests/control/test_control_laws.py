"""Building blocks of the control laws against analytic answers."""

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg

from skills.control.damping import critical_damping
from skills.control.dynamics import ArmDynamics
from skills.control.robot import build_pinocchio, get_tool
from skills.control.stiffness_mapping import JointStiffnessMap, map_level


def _spd(rng, n, low, high):
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Q @ np.diag(rng.uniform(low, high, n)) @ Q.T


def test_scalar_critical_damping_is_two_sqrt_mk():
    D = critical_damping(np.array([[400.0]]), np.array([[2.5]]), zeta=1.0)
    assert D[0, 0] == pytest.approx(2.0 * np.sqrt(400.0 * 2.5))


def test_every_mode_of_the_matrix_design_has_the_requested_damping_ratio():
    rng = np.random.default_rng(3)
    for _ in range(10):
        K, Lam = _spd(rng, 6, 10.0, 3000.0), _spd(rng, 6, 0.2, 8.0)
        zeta = rng.uniform(0.3, 0.95)
        D = critical_damping(K, Lam, zeta)
        # modal coordinates of (K, Lambda): D is diagonal there with 2 zeta sqrt(w_i)
        w, V = scipy.linalg.eigh(K, Lam)
        expected = np.diag(2.0 * zeta * np.sqrt(w))
        np.testing.assert_allclose(V.T @ D @ V, expected, atol=1e-6 * np.sqrt(w.max()))
        # and the closed loop  Lam s^2 + D s + K = 0  has damping ratio zeta in every mode
        Li = np.linalg.inv(Lam)
        s = np.linalg.eigvals(np.block([[np.zeros((6, 6)), np.eye(6)], [-Li @ K, -Li @ D]]))
        np.testing.assert_allclose(-s.real / np.abs(s), zeta, rtol=1e-6)


def test_eq22_on_a_level_fixes_the_bounds():
    assert map_level(1.0, 5.0, 1500.0) == pytest.approx(5.0)  # clipped up to K_min
    assert map_level(1500.0, 5.0, 1500.0) == pytest.approx(1500.0)
    assert map_level(4000.0, 5.0, 1500.0) == pytest.approx(1500.0)  # clipped down to K_max
    assert map_level(750.0, 5.0, 1500.0) == pytest.approx(5.0 + 745.0**2 / 1495.0)  # Eq. 22
    levels = np.linspace(0.0, 2000.0, 50)
    assert np.all(np.diff([map_level(k, 5.0, 1500.0) for k in levels]) >= 0)
    with pytest.raises(ValueError, match="k_max > k_min"):
        map_level(1.0, 10.0, 10.0)


def _random_arm(seed):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(6, 7)) * 0.5


def test_joint_stiffness_map_keeps_the_shape_of_jt_k_j():
    J = _random_arm(0)
    K_g = np.diag([2000.0, 1500.0, 800.0, 50.0, 60.0, 70.0])
    K_jr = J.T @ K_g @ J
    w, V = np.linalg.eigh(K_jr)
    # no peak given: Eq. 22 on the level with the robot's K_max, the matrix scaled by f(k)/k
    K_j = JointStiffnessMap(7, 5.0, 1500.0)(J, K_g)
    np.testing.assert_allclose(K_j, K_j.T, atol=1e-9)
    scale = map_level(w[-1], 5.0, 1500.0) / w[-1]
    expected = np.maximum(5.0, scale * w)
    np.testing.assert_allclose(V.T @ K_j @ V, np.diag(expected), atol=1e-6 * w[-1])
    null = np.linalg.svd(J)[2][-1]  # J null = 0: the null direction gets K_min
    assert null @ K_j @ null == pytest.approx(5.0)
    # the tool compliance keeps the learned principal axes where no eigenvalue is raised to K_min
    if expected[1] > 5.0:
        C = J @ np.linalg.pinv(K_j - 5.0 * np.outer(null, null)) @ J.T
        np.testing.assert_allclose(C, np.linalg.inv(K_g) / scale, rtol=1e-6, atol=1e-12)


def test_joint_stiffness_map_normalised_to_the_profile_peak():
    J = _random_arm(1)
    K_peak = np.diag([900.0, 900.0, 600.0, 150.0, 150.0, 150.0])
    kmap = JointStiffnessMap(7, 5.0, 1500.0)
    level_peak = np.linalg.eigvalsh(J.T @ K_peak @ J)[-1]
    assert level_peak < 1500.0
    # at the peak the stiffness is kept as it is: K_j = J^T K J (up to the K_min floor)
    K_j = kmap(J, K_peak, peak_ratio=1.0)
    w, V = np.linalg.eigh(J.T @ K_peak @ J)
    np.testing.assert_allclose(V.T @ K_j @ V, np.diag(np.maximum(5.0, w)), atol=1e-6 * w[-1])
    # at half the peak (same shape) Eq. 22 on [K_min, level at the peak] lowers it quadratically
    K_half = kmap(J, 0.5 * K_peak, peak_ratio=0.5)
    level = 0.5 * level_peak
    scale = (5.0 + (level - 5.0) ** 2 / (level_peak - 5.0)) / level
    np.testing.assert_allclose(V.T @ K_half @ V, np.diag(np.maximum(5.0, scale * 0.5 * w)),
                               atol=1e-6 * w[-1])
    assert scale == pytest.approx(0.5, abs=0.01)
    # a peak beyond the robot's range is bounded by its K_max
    K_j = kmap(J, 10.0 * K_peak, peak_ratio=1.0)
    assert np.linalg.eigvalsh(K_j)[-1] == pytest.approx(1500.0)


def test_arm_dynamics_terms_match_direct_pinocchio_calls():
    arm = build_pinocchio(get_tool("knife"))
    dyn = ArmDynamics(arm)
    model, data = arm.model, arm.model.createData()
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, dq = rng.uniform(arm.q_min, arm.q_max), rng.normal(size=7)
        dyn.update(q, dq)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(dyn.M, M, atol=1e-12)
        np.testing.assert_allclose(dyn.nle, pin.nonLinearEffects(model, data, q, dq), atol=1e-10)
        J = pin.computeFrameJacobian(model, data, q, arm.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(dyn.J, J, atol=1e-12)
        Lam = np.linalg.inv(J @ np.linalg.solve(M, J.T) + 1e-6 * np.eye(6))  # with the singularity guard
        np.testing.assert_allclose(dyn.Lambda, Lam, rtol=1e-7, atol=1e-7)
        np.testing.assert_allclose(dyn.twist, J @ dq, atol=1e-12)
        # drift J_dot dq by central differences of J(q + t dq) dq
        h = 1e-6
        Jp = pin.computeFrameJacobian(model, data, q + h * dq, arm.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED)
        Jm = pin.computeFrameJacobian(model, data, q - h * dq, arm.tcp_frame_id, pin.LOCAL_WORLD_ALIGNED)
        drift = (Jp - Jm) @ dq / (2 * h)
        # classical (not spatial) acceleration: linear part adds omega x v
        np.testing.assert_allclose(dyn.drift, drift, atol=1e-5)


def test_eq22_normalisation_hands_over_smoothly_between_references():
    from skills.control.laws.joint_vs import NormalisationHandover

    J = _random_arm(2)
    K = np.diag([140.0, 140.0, 100.0, 30.0, 30.0, 30.0])
    kmap = JointStiffnessMap(7, 5.0, 1500.0)
    assert np.linalg.eigvalsh(J.T @ K @ J)[-1] < 1000.0  # within the robot's range
    handover = NormalisationHandover(time_constant_s=0.05, step_s=0.002)

    def level(K_j):
        return np.linalg.eigvalsh(K_j)[-1]

    # a cut at 0.9 of its profile's peak, then a lift at a constant stiffness (its own peak): the
    # unfiltered map steps by about 10 % in one refresh
    cut = [level(kmap(J, K, 0.9, handover)) for _ in range(50)]
    assert cut[-1] == pytest.approx(level(kmap(J, K, 0.9)), rel=1e-12)  # a constant factor: no lag
    lift = [level(kmap(J, K, 1.0, handover)) for _ in range(200)]
    unfiltered_step = level(kmap(J, K, 1.0)) - level(kmap(J, K, 0.9))
    assert unfiltered_step > 0.09 * cut[-1]
    steps = np.diff([cut[-1], *lift])
    assert steps.max() < 0.05 * unfiltered_step  # spread over many refreshes
    assert np.all(steps >= 0.0)  # monotone: no overshoot
    assert lift[-1] == pytest.approx(level(kmap(J, K, 1.0)), rel=1e-3)  # settled after 0.4 s (8 tau)
    # a reference without a peak resets the filter: the robot's range, unfiltered
    np.testing.assert_allclose(kmap(J, K, None, handover), kmap(J, K), rtol=1e-12)
    assert handover.value is None
