"""The compiled per-step kernels against the straightforward numpy formulation, on random inputs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh as generalized_eigh
from scipy.spatial.transform import Rotation

from skills.control import kernels
from skills.control.safety import ReferenceSmoother, _quat_from_rows, _quat_log, _quat_mul
from skills.control.stiffness_mapping import map_level

RNG = np.random.default_rng(12)


def _spd(n: int, scale: float = 1.0) -> np.ndarray:
    A = RNG.normal(size=(n, n))
    return scale * (A @ A.T + n * np.eye(n))


def _pose() -> tuple[np.ndarray, np.ndarray]:
    H = np.eye(4)
    H[:3, :3] = Rotation.random(random_state=int(RNG.integers(1 << 30))).as_matrix()
    H[:3, 3] = RNG.normal(size=3)
    return H, H[:3, :3]


def _desired() -> np.ndarray:
    q = RNG.normal(size=4)
    return np.concatenate([RNG.normal(size=3), q / np.linalg.norm(q), RNG.normal(size=6)])


def _close(a, b, tol=1e-12):
    a, b = np.asarray(a), np.asarray(b)
    assert np.abs(a - b).max() <= tol * max(1.0, np.abs(b).max()), np.abs(a - b).max()


def _log_error(desired: np.ndarray, R: np.ndarray) -> np.ndarray:
    R_d = Rotation.from_quat(desired[[4, 5, 6, 3]]).as_matrix()
    return Rotation.from_matrix(R_d @ R.T).as_rotvec()


def test_compiled_where_numba_is_installed():
    pytest.importorskip("numba")
    assert kernels.COMPILED and hasattr(kernels.cartesian_step, "signatures")


@pytest.mark.parametrize("n", [3, 6, 7])
def test_cholesky_and_solve(n):
    for _ in range(20):
        A, B = _spd(n), RNG.normal(size=(n, 4))
        L = np.empty((n, n))
        assert kernels.cholesky(A, L)
        _close(L, np.linalg.cholesky(A))
        X = np.empty_like(B)
        kernels.cholesky_solve(L, B, X)
        _close(X, np.linalg.solve(A, B))
    assert not kernels.cholesky(-np.eye(n), np.empty((n, n)))


@pytest.mark.parametrize("n", [3, 6, 7])
def test_symmetric_eigen(n):
    for _ in range(50):
        A = RNG.normal(size=(n, n))
        A = A + A.T
        w, V = np.empty(n), np.empty((n, n))
        kernels.symmetric_eigen(A, w, V)
        _close(w, np.linalg.eigvalsh(A))
        _close(V.T @ V, np.eye(n))
        _close((V * w) @ V.T, A)
    w, V = np.empty(n), np.empty((n, n))
    kernels.symmetric_eigen(np.diag(np.arange(n, 0, -1.0)), w, V)  # already diagonal, unsorted
    _close(w, np.arange(1.0, n + 1))


def test_task_inertia():
    for _ in range(20):
        M, J = _spd(7), RNG.normal(size=(6, 7))
        X, Lam = np.empty((7, 6)), np.empty((6, 6))
        assert kernels.task_inertia(M, J, 1e-6, X, Lam)
        _close(X, np.linalg.solve(M, J.T))
        _close(Lam, np.linalg.inv(J @ np.linalg.solve(M, J.T) + 1e-6 * np.eye(6)), 1e-10)


@pytest.mark.parametrize("n", [3, 6, 7])
def test_critical_damping(n):
    for zeta, floor in ((1.0, 0.0), (0.7, 1.0), (2.0, 30.0)):
        K = _spd(n, 100.0)
        K[0] *= 0.0
        K[:, 0] *= 0.0  # a zero-stiffness mode: the floor keeps it damped
        Lam = _spd(n)
        w, V = generalized_eigh(K, Lam)  # V^T Lam V = I
        LV = Lam @ V
        expected = (LV * np.sqrt(np.maximum(w, floor * floor) * 4.0 * zeta * zeta)) @ LV.T
        D = np.empty((n, n))
        assert kernels.critical_damping(K, Lam, zeta, floor * floor, D)
        _close(D, expected, 1e-11)


def test_stiffness_map():
    for peak_ratio in (None, 0.5):
        J, K_g = RNG.normal(size=(6, 7)), _spd(6, 200.0)
        K_jr = J.T @ K_g @ J
        w_ref, V_ref = np.linalg.eigh(K_jr)
        level, k_min, k_max = w_ref[-1], 5.0, 1500.0
        if peak_ratio is not None:
            k_max = min(k_max, level / peak_ratio)
        scale = map_level(level, k_min, k_max) / level
        expected = (V_ref * np.maximum(k_min, scale * w_ref)) @ V_ref.T
        w, V = np.empty(7), np.empty((7, 7))
        kernels.stiffness_eigen(J, K_g, w, V)
        _close(w, w_ref)
        K_j = np.empty((7, 7))
        kernels.stiffness_assemble(w, V, k_min, k_max, K_j)
        _close(K_j, expected)


def test_pose_error_equals_the_smoothers():
    for _ in range(50):
        H, R = _pose()
        desired = _desired()
        e = np.empty(6)
        kernels.pose_error(H, desired, e)
        _close(e[:3], desired[:3] - H[:3, 3])
        _close(e[3:], _log_error(desired, R), 1e-9)
        q = _quat_from_rows(R.tolist())
        log = _quat_log(_quat_mul(tuple(desired[3:7]), (q[0], -q[1], -q[2], -q[3])))
        _close(e[3:], log)


def test_cartesian_step():
    for F_active in (False, True):
        M, nle, J, drift = _spd(7), RNG.normal(size=7), RNG.normal(size=(6, 7)), RNG.normal(size=6)
        H, R = _pose()
        q, dq, desired, a_ff = RNG.normal(size=7), RNG.normal(size=7), _desired(), RNG.normal(size=6)
        K, D, F = _spd(6, 100.0), _spd(6, 10.0), RNG.normal(size=6)
        posture, gain = RNG.normal(size=7), RNG.uniform(1.0, 30.0, 7)
        X = np.linalg.solve(M, J.T)
        Lam = np.linalg.inv(J @ X)
        tau = np.empty(7)
        kernels.cartesian_step(M, nle, J, drift, H, q, dq, desired, a_ff, K, F, F_active, D, X, Lam, posture,
                               gain, 10.0, tau)
        e = np.concatenate([desired[:3] - H[:3, 3], _log_error(desired, R)])
        tau_n = M @ (gain * (posture - q) - 10.0 * dq)
        wrench = K @ e + D @ (desired[7:] - J @ dq) + Lam @ (a_ff - drift - X.T @ tau_n)
        if F_active:
            wrench += F
        _close(tau, J.T @ wrench + tau_n + nle, 1e-9)


def test_joint_reference_step():
    H, R = _pose()
    Jd, desired, posture = RNG.normal(size=(6, 7)), _desired(), RNG.normal(size=7)
    q_min, q_max = -np.full(7, 2.5), np.full(7, 2.5)
    z, q_d, dq_d, ddq = RNG.normal(size=7), RNG.uniform(-2.0, 2.0, 7), RNG.normal(size=7), RNG.normal(size=7)
    k, lam, w_n, dt, alpha = 200.0, 1e-4, 5.0, 1e-3, 0.1
    e = np.concatenate([desired[:3] - H[:3, 3], _log_error(desired, R)])
    u = desired[7:] + k * e
    z_ref = z + w_n * dt * (w_n * (posture - q_d) - z)
    dq_ref = Jd.T @ np.linalg.solve(Jd @ Jd.T + lam * np.eye(6), u - Jd @ z_ref) + z_ref
    ddq_ref = ddq + alpha * ((dq_ref - dq_d) / dt - ddq)
    q_ref = np.clip(q_d + dt * dq_ref, q_min, q_max)
    kernels.joint_reference_step(H, Jd, desired, k, lam, posture, w_n, dt, alpha, q_min, q_max,
                                 z, q_d, dq_d, ddq)
    _close(z, z_ref)
    _close(dq_d, dq_ref, 1e-9)
    _close(ddq, ddq_ref, 1e-9)
    _close(q_d, q_ref)


def test_joint_and_position_torques():
    K_j, D_j, M = _spd(7, 100.0), _spd(7, 10.0), _spd(7)
    nle, J, F = RNG.normal(size=7), RNG.normal(size=(6, 7)), RNG.normal(size=6)
    q_d, dq_d, ddq, q, dq = (RNG.normal(size=7) for _ in range(5))
    tau = np.empty(7)
    kernels.joint_torque(K_j, D_j, M, nle, J, q_d, dq_d, ddq, q, dq, F, True, tau)
    _close(tau, K_j @ (q_d - q) + D_j @ (dq_d - dq) + M @ ddq + nle + J.T @ F)
    kernels.joint_torque(K_j, D_j, M, nle, J, q_d, dq_d, ddq, q, dq, F, False, tau)
    _close(tau, K_j @ (q_d - q) + D_j @ (dq_d - dq) + M @ ddq + nle)
    kernels.position_torque(M, nle, q_d, dq_d, ddq, q, dq, 30.0, tau)
    _close(tau, M @ (900.0 * (q_d - q) + 60.0 * (dq_d - dq) + ddq) + nle)


def test_limit_torque():
    limits, step = np.array([87.0] * 4 + [12.0] * 3), 1.0
    for _ in range(50):
        prev = RNG.uniform(-1.0, 1.0, 7) * limits  # the previous command is always within them
        tau = prev + RNG.normal(scale=2.0, size=7)
        tau[RNG.integers(7)] = np.nan
        out = np.empty(7)
        assert kernels.limit_torque(tau, prev, limits, step, out)
        safe = np.where(np.isfinite(tau), tau, prev)
        expected = np.clip(safe, np.maximum(prev - step, -limits), np.minimum(prev + step, limits))
        _close(out, expected, 0.0)


def test_smoother_step_follows_the_filter_equations():
    """One compiled period of the pose filter equals the filter written out in numpy."""
    sm = ReferenceSmoother(1e-3, 40.0, 0.05, acceleration_max=1e3)
    p0 = RNG.normal(size=3)
    sm.reset(0.0, p0, np.eye(3), np.eye(6))
    v, a = RNG.normal(size=3), RNG.normal(size=3)
    sm.set_target(0.001, p0 + 0.01, v, a, np.eye(3), np.zeros(3), np.zeros(3), np.eye(6), np.zeros(6))
    before = sm.desired.copy()
    sm.step(0.001)
    te = 0.001 - 0.001 - 0.001  # the target at the state's time, one period before the reference's
    p_t = p0 + 0.01 + (v + 0.5 * te * a) * te
    v_t = v + a * te
    g = a + 80.0 * (v_t - before[7:10]) + 1600.0 * (p_t - before[:3])
    v_new = before[7:10] + 1e-3 * g
    _close(sm.desired[7:10], v_new)
    _close(sm.desired[:3], before[:3] + 1e-3 * v_new)
    _close(sm.desired[3:7], [1.0, 0.0, 0.0, 0.0])


def test_applied_stiffness():
    for _ in range(20):
        K_j, J = _spd(7, 100.0), RNG.normal(size=(6, 7))
        K_t = np.empty((3, 3))
        assert kernels.applied_stiffness(K_j, J, K_t)
        _close(K_t, np.linalg.inv(J[:3] @ np.linalg.solve(K_j, J[:3].T)), 1e-10)


def test_filter_impedance():
    K, K_ref, F, F_ref = _spd(6), _spd(6), RNG.normal(size=6), RNG.normal(size=6)
    K_out, F_out = np.empty((6, 6)), np.empty(6)
    assert not kernels.filter_impedance(K, K_ref, F, F_ref, 0.02, K_out, F_out)
    _close(K_out, K + 0.02 * (K_ref - K), 0.0)
    _close(F_out, F + 0.02 * (F_ref - F), 0.0)
    assert kernels.filter_impedance(K_ref + 1e-12, K_ref, F_ref, F_ref, 0.5, K_out, F_out)


def test_bound_stiffness():
    for scale in (1.0, 1e4):
        K = np.zeros((6, 6))
        K[:3, :3], K[3:, 3:] = _spd(3, 300.0 * scale), _spd(3, 10.0 * scale)
        out = np.empty((6, 6))
        status, _ = kernels.bound_stiffness(K, 10_000.0, 500.0, out)
        expected = K.copy()
        for block, high in ((slice(0, 3), 10_000.0), (slice(3, 6), 500.0)):
            w, V = np.linalg.eigh(K[block, block])
            expected[block, block] = (V * np.minimum(w, high)) @ V.T
        assert status == (1 if scale > 1.0 else 0)
        _close(out, expected)
    K[0, 1] += 1.0
    assert kernels.bound_stiffness(K, 1e4, 500.0, out)[0] == -1
    status, smallest = kernels.bound_stiffness(-np.eye(6), 1e4, 500.0, out)
    assert status == -2 and smallest == -1.0


def _quat_exp(r):
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return (1.0, *(0.5 * r))
    return (np.cos(0.5 * angle), *(np.sin(0.5 * angle) / angle * r))


def test_smooth_pose_rotating_target():
    """The orientation half of the pose filter, with an extrapolated, rotating target."""
    for _ in range(20):
        desired, target = _desired(), np.concatenate([_desired(), RNG.normal(size=6)])
        w_bw, dt, te, acc_max = 40.0, 1e-3, 0.004, 10.0
        before = desired.copy()
        kernels.smooth_pose(desired, target, True, te, dt, w_bw, acc_max)
        w_t, alpha = target[10:13] + te * target[16:19], target[16:19]
        q_t = _quat_mul(_quat_exp((target[10:13] + 0.5 * te * alpha) * te), tuple(target[3:7]))
        q = tuple(before[3:7])
        e = np.array(_quat_log(_quat_mul(q_t, (q[0], -q[1], -q[2], -q[3]))))
        g = alpha + 2.0 * w_bw * (w_t - before[10:13]) + w_bw * w_bw * e
        if np.linalg.norm(g) > 4.0 * acc_max:
            g *= 4.0 * acc_max / np.linalg.norm(g)
        om = before[10:13] + dt * g
        q_new = np.array(_quat_mul(_quat_exp(dt * om), q))
        _close(desired[10:13], om)
        _close(desired[3:7], q_new / np.linalg.norm(q_new))
