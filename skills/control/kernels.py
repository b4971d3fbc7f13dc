"""The controller's per-step arithmetic (reference smoother, control laws, torque limiter) as plain
loops, compiled by numba where it is installed (a runtime dependency; the uncompiled loops are the
fallback and give the same numbers). With 6- and 7-vectors a numpy or eigenpy call costs more than
its arithmetic, so each law does its whole step after the pinocchio terms in one compiled call.

What is here (the numpy formulation each one equals, checked in tests/control/test_kernels.py):
- `cholesky`, `cholesky_solve`: A = L L^T and A^-1 B for small SPD matrices;
- `symmetric_eigen`: cyclic Jacobi eigendecomposition A = V diag(w) V^T, ascending w (accurate to
  a few ulps for the 3x3 to 7x7 matrices the laws use, and cheaper than LAPACK's call at that size;
  compiled with the size a constant at 3, 6 and 7);
- `task_inertia`: M^-1 J^T and Lambda = (J M^-1 J^T + guard I)^-1;
- `critical_damping`: D = 2 zeta Lambda V diag(sqrt(w)) V^T Lambda of K v = w Lambda v
  (`skills.control.damping`);
- `stiffness_eigen`, `stiffness_assemble`: the two halves of Eq. 22's level map
  (`skills.control.stiffness_mapping`); the operating K_max between them is the caller's;
- `applied_stiffness`: (J_v K_j^-1 J_v^T)^-1, a joint stiffness seen at the tool;
- `pose_error`: (p_d - p, log(R_d R^T)) with the smoother's quaternion arithmetic;
- `cartesian_step`, `joint_reference_step`, `joint_torque`, `position_torque`: one step of each law
  after the rigid-body terms (`skills.control.law_steps` runs them with the terms in one call);
- `bound_stiffness`: a reference stiffness's blocks saturated at the robot's bounds;
- `limit_torque`: the torque saturation and torque-rate limit (`skills.control.safety`);
- `reference_target`, `bound_feedforward`: a reference's checked pose, twist and acceleration
  estimate, and its feed-forward wrench within the robot's bounds (`skills.control.controller`);
- `symmetrised_smallest_eigenvalue`: a stiffness block's symmetric part and the check that it is
  positive semi-definite (`skills.control.stiffness_sources`);
- `smooth_pose`, `filter_impedance`: one period of the reference smoother's pose filter and of its
  stiffness and feed-forward wrench filter (`skills.control.safety`).

The smoothed desired pose is one array `desired` = (p (3), quaternion w, x, y, z (4), v (3),
omega (3)), so that the twist is `desired[7:13]`.
"""

from __future__ import annotations

import math

import numpy as np

from skills.learning.small_eigh import jacobi_eigh

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

COMPILED = njit is not None


def same_values(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two float arrays hold the same numbers bit for bit (shape and bytes): a cheap test of
    "seen before" for small arrays, where `np.array_equal` costs several microseconds. Stricter than
    ==: 0.0 and -0.0 differ, which only costs a recomputation."""
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def jit(fn):
    """`fn` compiled by numba (cached, without the GIL), or `fn` itself where numba is missing."""
    return njit(cache=True, nogil=True)(fn) if COMPILED else fn


@jit
def cholesky(A, L):
    """L (lower) with A = L L^T; False if A is not positive definite."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / d
        for i in range(j):
            L[i, j] = 0.0
    return True


@jit
def cholesky_solve(L, B, X):
    """X = (L L^T)^-1 B for a lower-triangular L (B and X may be the same array)."""
    n, m = B.shape
    for c in range(m):
        for i in range(n):
            s = B[i, c]
            for k in range(i):
                s -= L[i, k] * X[k, c]
            X[i, c] = s / L[i, i]
        for i in range(n - 1, -1, -1):
            s = X[i, c]
            for k in range(i + 1, n):
                s -= L[k, i] * X[k, c]
            X[i, c] = s / L[i, i]


symmetric_eigen = jacobi_eigh
"""Eigenvalues `w` (ascending) and orthonormal eigenvectors (columns of `V`) of the symmetric A (its
lower triangle is read), by cyclic Jacobi rotations (`skills.learning.small_eigh`)."""


@jit
def task_inertia(M, J, guard, MinvJt, Lambda):
    """M^-1 J^T and Lambda = (J M^-1 J^T + guard I)^-1, in place; False if M or J M^-1 J^T + guard I
    is not positive definite (the outputs are then unchanged)."""
    n, m = M.shape[0], J.shape[0]
    L = np.empty((n, n))
    if not cholesky(M, L):
        return False
    X = np.empty((n, m))
    for i in range(n):
        for c in range(m):
            X[i, c] = J[c, i]
    cholesky_solve(L, X, X)
    Linv = np.empty((m, m))
    for i in range(m):
        for c in range(m):
            s = 0.0
            for k in range(n):
                s += J[i, k] * X[k, c]
            Linv[i, c] = s
        Linv[i, i] += guard
    Lm = np.empty((m, m))
    if not cholesky(Linv, Lm):
        return False
    Lam = np.zeros((m, m))
    for i in range(m):
        Lam[i, i] = 1.0
    cholesky_solve(Lm, Lam, Lam)
    MinvJt[:, :] = X
    Lambda[:, :] = Lam
    return True


@jit
def critical_damping(K, Lambda, zeta, floor_sq, D):
    """D = 2 zeta Lambda V diag(sqrt(max(w, floor_sq))) V^T Lambda with K V = Lambda V diag(w),
    V^T Lambda V = I; computed as L U diag(.) U^T L^T with Lambda = L L^T and
    L^-1 K L^-T = U diag(w) U^T. False if Lambda is not positive definite (D unchanged)."""
    n = K.shape[0]
    L = np.empty((n, n))
    if not cholesky(Lambda, L):
        return False
    # C = L^-1 K L^-T: forward substitution on K's columns, then on the rows of the result
    Y = np.empty((n, n))
    for c in range(n):
        for i in range(n):
            s = K[i, c]
            for k in range(i):
                s -= L[i, k] * Y[k, c]
            Y[i, c] = s / L[i, i]
    C = np.empty((n, n))
    for r in range(n):
        for i in range(n):
            s = Y[r, i]
            for k in range(i):
                s -= L[i, k] * C[r, k]
            C[r, i] = s / L[i, i]
    w = np.empty(n)
    U = np.empty((n, n))
    symmetric_eigen(C, w, U)
    four_zeta_sq = 4.0 * zeta * zeta
    LU = np.empty((n, n))
    for i in range(n):
        for c in range(n):
            s = 0.0
            for k in range(i + 1):
                s += L[i, k] * U[k, c]
            LU[i, c] = s
    g = np.empty(n)
    for k in range(n):
        wk = w[k] if w[k] > floor_sq else floor_sq
        g[k] = math.sqrt(wk * four_zeta_sq)
    for i in range(n):
        for j in range(i + 1):
            s = 0.0
            for k in range(n):
                s += LU[i, k] * g[k] * LU[j, k]
            D[i, j] = s
            D[j, i] = s
    return True


@jit
def stiffness_eigen(J, K_g, w, V):
    """Eigen-decomposition (ascending) of K_jr = J^T K_g J (Eq. 22's joint stiffness before the map)."""
    m, n = J.shape
    KJ = np.empty((m, n))
    for i in range(m):
        for c in range(n):
            s = 0.0
            for k in range(m):
                s += K_g[i, k] * J[k, c]
            KJ[i, c] = s
    A = np.empty((n, n))
    for i in range(n):
        for c in range(i + 1):
            s = 0.0
            for k in range(m):
                s += J[k, i] * KJ[k, c]
            A[i, c] = s
            A[c, i] = s
    symmetric_eigen(A, w, V)


@jit
def stiffness_assemble(w, V, k_min, k_max, K_j):
    """K_j = V diag(max(k_min, f(k) / k * w)) V^T, with k = max(w) and f Eq. 22's map onto
    [k_min, k_max] (scale 1 when k <= k_min)."""
    n = w.shape[0]
    level = w[n - 1]
    scale = 1.0
    if level > k_min:
        kc = min(max(level, k_min), k_max)
        scale = (k_min + (kc - k_min) ** 2 / (k_max - k_min)) / level
    k = np.empty(n)
    for i in range(n):
        k[i] = max(k_min, scale * w[i])
    for i in range(n):
        for j in range(i + 1):
            s = 0.0
            for c in range(n):
                s += V[i, c] * k[c] * V[j, c]
            K_j[i, j] = s
            K_j[j, i] = s


@jit
def applied_stiffness(K_j, J, K_t):
    """K_t = (J_v K_j^-1 J_v^T)^-1 with J_v = J[:3]: a joint stiffness seen at the tool (rotations
    free). False if K_j or the compliance is not positive definite (K_t unchanged)."""
    n = K_j.shape[0]
    L = np.empty((n, n))
    if not cholesky(K_j, L):
        return False
    X = np.empty((n, 3))
    for i in range(n):
        for c in range(3):
            X[i, c] = J[c, i]
    cholesky_solve(L, X, X)
    C = np.empty((3, 3))
    for i in range(3):
        for c in range(3):
            s = 0.0
            for k in range(n):
                s += J[i, k] * X[k, c]
            C[i, c] = s
    Lc = np.empty((3, 3))
    if not cholesky(C, Lc):
        return False
    out = np.zeros((3, 3))
    for i in range(3):
        out[i, i] = 1.0
    cholesky_solve(Lc, out, out)
    K_t[:, :] = out
    return True


@jit
def pose_error(H, desired, e):
    """e = (p_d - p, log(R_d R^T)) of the pose H (4x4) against the position p_d = desired[0:3] and
    quaternion q_d = desired[3:7] (w, x, y, z); the same arithmetic as `ReferenceSmoother.pose_error`."""
    r00, r01, r02 = H[0, 0], H[0, 1], H[0, 2]
    r10, r11, r12 = H[1, 0], H[1, 1], H[1, 2]
    r20, r21, r22 = H[2, 0], H[2, 1], H[2, 2]
    tr = r00 + r11 + r22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        bw, bx, by, bz = 0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        bw, bx, by, bz = (r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        bw, bx, by, bz = (r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        bw, bx, by, bz = (r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s
    bx, by, bz = -bx, -by, -bz
    aw, ax, ay, az = desired[3], desired[4], desired[5], desired[6]
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(x * x + y * y + z * z)
    k = 2.0 if n < 1e-12 else 2.0 * math.atan2(n, w) / n
    e[0] = desired[0] - H[0, 3]
    e[1] = desired[1] - H[1, 3]
    e[2] = desired[2] - H[2, 3]
    e[3] = k * x
    e[4] = k * y
    e[5] = k * z


@jit
def cartesian_step(M, nle, J, drift, H, q, dq, desired, a_ff, K, F, F_active, D,
                   MinvJt, Lambda, posture, posture_gain, null_damping, tau):
    """One step of the Cartesian impedance law (`skills.control.laws.cartesian`) into `tau`:

        tau_n = M (gain (q_post - q) - d_n dq)
        F = K e + D (v_d - J dq) [+ F_ff] + Lambda (a_ff - J_dot dq - M^-1 J^T^T tau_n)
        tau = J^T F + tau_n + C dq + g
    """
    n, m = J.shape[1], J.shape[0]
    inner = np.empty(n)
    for i in range(n):
        inner[i] = posture_gain[i] * (posture[i] - q[i]) - null_damping * dq[i]
    tau_n = np.empty(n)
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += M[i, k] * inner[k]
        tau_n[i] = s
    ee = np.empty(2 * m)
    pose_error(H, desired, ee)
    for i in range(m):
        s = 0.0
        for k in range(n):
            s += J[i, k] * dq[k]
        ee[m + i] = desired[7 + i] - s
    acc = np.empty(m)
    for i in range(m):
        s = 0.0
        for k in range(n):
            s += MinvJt[k, i] * tau_n[k]
        acc[i] = a_ff[i] - drift[i] - s
    W = np.empty(m)
    for i in range(m):
        s = 0.0
        for k in range(m):
            s += K[i, k] * ee[k] + D[i, k] * ee[m + k] + Lambda[i, k] * acc[k]
        if F_active:
            s += F[i]
        W[i] = s
    for i in range(n):
        s = 0.0
        for k in range(m):
            s += J[k, i] * W[k]
        tau[i] = s + tau_n[i] + nle[i]


@jit
def joint_reference_step(H, Jd, desired, ik_gain, ik_damping, posture, w_n, dt, ddq_alpha,
                         q_min, q_max, z_null, q_des, dq_des, ddq_ff):
    """One period of closed-loop IK (paper 000 Eq. 24, `skills.control.laws.joint_reference`),
    updating z_null, q_des, dq_des and ddq_ff in place; H and Jd are the TCP pose and Jacobian at q_des:

        u = v_d + k_ik e(q_des),  z += w_n dt (w_n (q_post - q_des) - z)
        dq_des = Jd^T (Jd Jd^T + l I)^-1 (u - Jd z) + z,  ddq_ff += alpha ((dq_des - dq_prev) / dt - ddq_ff)
        q_des = clip(q_des + dt dq_des, q_min, q_max)
    """
    m, n = Jd.shape
    u = np.empty(m)
    pose_error(H, desired, u)
    for i in range(m):
        u[i] = desired[7 + i] + ik_gain * u[i]
    c = w_n * dt
    for i in range(n):
        z_null[i] += c * (w_n * (posture[i] - q_des[i]) - z_null[i])
    A = np.empty((m, m))
    for i in range(m):
        for j in range(i + 1):
            s = 0.0
            for k in range(n):
                s += Jd[i, k] * Jd[j, k]
            A[i, j] = s
            A[j, i] = s
        A[i, i] += ik_damping
    L = np.empty((m, m))
    cholesky(A, L)
    r = np.empty((m, 1))
    for i in range(m):
        s = 0.0
        for k in range(n):
            s += Jd[i, k] * z_null[k]
        r[i, 0] = u[i] - s
    cholesky_solve(L, r, r)
    for i in range(n):
        s = 0.0
        for k in range(m):
            s += Jd[k, i] * r[k, 0]
        v = s + z_null[i]
        ddq_ff[i] += ddq_alpha * ((v - dq_des[i]) / dt - ddq_ff[i])
        dq_des[i] = v
        qi = q_des[i] + dt * v
        q_des[i] = q_min[i] if qi < q_min[i] else (q_max[i] if qi > q_max[i] else qi)


@jit
def joint_torque(K_j, D_j, M, nle, J, q_des, dq_des, ddq_ff, q, dq, F, F_active, tau):
    """Eq. 23: tau = K_j (q_d - q) + D_j (dq_d - dq) + M ddq_d + C dq + g [+ J^T F_ff]."""
    n = M.shape[0]
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += K_j[i, k] * (q_des[k] - q[k]) + D_j[i, k] * (dq_des[k] - dq[k]) + M[i, k] * ddq_ff[k]
        if F_active:
            for k in range(J.shape[0]):
                s += J[k, i] * F[k]
        tau[i] = s + nle[i]


@jit
def position_torque(M, nle, q_des, dq_des, ddq_ff, q, dq, w, tau):
    """Computed torque: tau = M (w^2 (q_d - q) + 2 w (dq_d - dq) + ddq_d) + C dq + g."""
    n = M.shape[0]
    a = np.empty(n)
    w2, c = w * w, 2.0 * w
    for i in range(n):
        a[i] = w2 * (q_des[i] - q[i]) + c * (dq_des[i] - dq[i]) + ddq_ff[i]
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += M[i, k] * a[k]
        tau[i] = s + nle[i]


@jit
def limit_torque(tau, prev, limits, step, out):
    """out_i = clip(tau_i, max(prev_i - step, -limit_i), min(prev_i + step, limit_i)); a non-finite
    tau_i is replaced by prev_i first. Returns True if any was non-finite. `prev` or `tau` may be `out`."""
    bad = False
    for i in range(tau.shape[0]):
        t, p, lim = tau[i], prev[i], limits[i]
        if not math.isfinite(t):
            t = p
            bad = True
        lo = p - step
        if lo < -lim:
            lo = -lim
        hi = p + step
        if hi > lim:
            hi = lim
        out[i] = lo if t < lo else (hi if t > hi else t)
    return bad


@jit
def reference_target(position, orientation, velocity, omega, last_twist, dt_ref, acc_max, target):
    """A reference's pose and twist as the smoother's 19-vector `target` (p, unit quaternion with
    w >= 0, v, omega, a, alpha): the acceleration is (twist - last_twist) / dt_ref clipped at
    +-acc_max when 1e-9 < dt_ref <= 0.05 s, else zero; `last_twist` becomes the twist. Returns 0, or
    1 (position not finite), 2 (orientation not finite or of zero norm), 3 (twist not finite), in
    which case nothing is written."""
    for i in range(3):
        if not math.isfinite(position[i]):
            return 1
    n2 = 0.0
    for i in range(4):
        if not math.isfinite(orientation[i]):
            return 2
        n2 += orientation[i] * orientation[i]
    n = math.sqrt(n2)
    if not n > 1e-9:
        return 2
    for i in range(3):
        if not (math.isfinite(velocity[i]) and math.isfinite(omega[i])):
            return 3
    if orientation[0] < 0.0:
        n = -n
    for i in range(3):
        target[i] = position[i]
        target[7 + i] = velocity[i]
        target[10 + i] = omega[i]
    for i in range(4):
        target[3 + i] = orientation[i] / n
    estimate = 1e-9 < dt_ref <= 0.05
    for i in range(6):
        vw = target[7 + i]
        a = 0.0
        if estimate:
            a = (vw - last_twist[i]) / dt_ref
            a = -acc_max if a < -acc_max else (acc_max if a > acc_max else a)
        target[13 + i] = a
        last_twist[i] = vw
    return 0


@jit
def symmetrised_smallest_eigenvalue(K, out):
    """out = (K + K^T) / 2 of a square K; returns out's smallest eigenvalue, or NaN (out unset) if
    K is not finite."""
    n = K.shape[0]
    for i in range(n):
        for j in range(n):
            if not math.isfinite(K[i, j]):
                return math.nan
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.5 * (K[i, j] + K[j, i])
    w = np.empty(n)
    V = np.empty((n, n))
    symmetric_eigen(out, w, V)
    return w[0]


@jit
def bound_feedforward(F, force_max, torque_max, out):
    """out = F with its force and its torque each scaled down to at most their bound (direction kept);
    False (nothing written) if F is not finite."""
    f2 = 0.0
    t2 = 0.0
    for i in range(6):
        if not math.isfinite(F[i]):
            return False
    for i in range(3):
        f2 += F[i] * F[i]
        t2 += F[3 + i] * F[3 + i]
    f, t = math.sqrt(f2), math.sqrt(t2)
    kf = force_max / f if f > force_max else 1.0
    kt = torque_max / t if t > torque_max else 1.0
    for i in range(3):
        out[i] = F[i] * kf
        out[3 + i] = F[3 + i] * kt
    return True


@jit
def _quat_mul(aw, ax, ay, az, bw, bx, by, bz):
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@jit
def _quat_exp(rx, ry, rz):
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle < 1e-12:
        return (1.0, 0.5 * rx, 0.5 * ry, 0.5 * rz)
    s = math.sin(0.5 * angle) / angle
    return (math.cos(0.5 * angle), s * rx, s * ry, s * rz)


@jit
def _quat_log(w, x, y, z):
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        return (2.0 * x, 2.0 * y, 2.0 * z)
    k = 2.0 * math.atan2(n, w) / n
    return (k * x, k * y, k * z)


@jit
def smooth_pose(desired, target, moving, te, dt, w, acc_max):
    """One period of the pose filter of `ReferenceSmoother` (see its doc), `desired` in place.

    `target` = (p (3), quaternion (4), v (3), omega (3), a (3), alpha (3)) of the reference; when
    `moving`, it is extrapolated by `te` seconds first."""
    w2, c1 = w * w, 2.0 * w
    px, py, pz = target[0], target[1], target[2]
    tw, tx, ty, tz = target[3], target[4], target[5], target[6]
    ax, ay, az = target[13], target[14], target[15]
    bx, by, bz = target[16], target[17], target[18]
    if moving:
        vx, vy, vz = target[7], target[8], target[9]
        wx, wy, wz = target[10], target[11], target[12]
        h = 0.5 * te
        px += (vx + h * ax) * te
        py += (vy + h * ay) * te
        pz += (vz + h * az) * te
        ew, ex, ey, ez = _quat_exp((wx + h * bx) * te, (wy + h * by) * te, (wz + h * bz) * te)
        tw, tx, ty, tz = _quat_mul(ew, ex, ey, ez, tw, tx, ty, tz)
        vx += ax * te
        vy += ay * te
        vz += az * te
        wx += bx * te
        wy += by * te
        wz += bz * te
    else:
        vx = vy = vz = wx = wy = wz = 0.0
    sx, sy, sz = desired[0], desired[1], desired[2]
    ux, uy, uz = desired[7], desired[8], desired[9]
    gx = ax + c1 * (vx - ux) + w2 * (px - sx)
    gy = ay + c1 * (vy - uy) + w2 * (py - sy)
    gz = az + c1 * (vz - uz) + w2 * (pz - sz)
    n = math.sqrt(gx * gx + gy * gy + gz * gz)
    if n > acc_max:
        k = acc_max / n
        gx, gy, gz = gx * k, gy * k, gz * k
    ux, uy, uz = ux + dt * gx, uy + dt * gy, uz + dt * gz
    desired[7], desired[8], desired[9] = ux, uy, uz
    desired[0], desired[1], desired[2] = sx + dt * ux, sy + dt * uy, sz + dt * uz
    qw, qx, qy, qz = desired[3], desired[4], desired[5], desired[6]
    mw, mx, my, mz = _quat_mul(tw, tx, ty, tz, qw, -qx, -qy, -qz)
    ex, ey, ez = _quat_log(mw, mx, my, mz)  # log(R_t R^T), base frame
    ox, oy, oz = desired[10], desired[11], desired[12]
    gx = bx + c1 * (wx - ox) + w2 * ex
    gy = by + c1 * (wy - oy) + w2 * ey
    gz = bz + c1 * (wz - oz) + w2 * ez
    n = math.sqrt(gx * gx + gy * gy + gz * gz)
    if n > 4.0 * acc_max:
        k = 4.0 * acc_max / n
        gx, gy, gz = gx * k, gy * k, gz * k
    ox, oy, oz = ox + dt * gx, oy + dt * gy, oz + dt * gz
    desired[10], desired[11], desired[12] = ox, oy, oz
    ew, ex, ey, ez = _quat_exp(dt * ox, dt * oy, dt * oz)
    rw, rx, ry, rz = _quat_mul(ew, ex, ey, ez, qw, qx, qy, qz)
    r = 1.0 / math.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
    desired[3], desired[4], desired[5], desired[6] = rw * r, rx * r, ry * r, rz * r


@jit
def filter_impedance(K, K_ref, F, F_ref, alpha, K_out, F_out):
    """One first-order step of the smoother's stiffness and feed-forward wrench filter:
    K_out = K + alpha (K_ref - K), F_out likewise. Returns True when both are within 1e-9 of
    their references (settled)."""
    err = 0.0
    for i in range(K.shape[0]):
        for j in range(K.shape[1]):
            k = K[i, j] + alpha * (K_ref[i, j] - K[i, j])
            K_out[i, j] = k
            err = max(err, abs(K_ref[i, j] - k))
    settled = err < 1e-9
    err = 0.0
    for i in range(F.shape[0]):
        f = F[i] + alpha * (F_ref[i] - F[i])
        F_out[i] = f
        err = max(err, abs(F_ref[i] - f))
    return settled and err < 1e-9


@jit
def bound_stiffness(K, high_t, high_r, out):
    """Each 3x3 diagonal block of the 6x6 K with its eigenvalues saturated at high_t (translation)
    and high_r (rotation), into `out` (a copy of K first). Returns (status, value): 0 within the
    bounds, 1 saturated, -1 a block not symmetric (numpy.allclose, rtol = atol = 1e-9), -2 a block
    not positive semi-definite (value: its smallest eigenvalue)."""
    for i in range(6):
        for j in range(6):
            out[i, j] = K[i, j]
    status = 0
    B = np.empty((3, 3))
    w = np.empty(3)
    V = np.empty((3, 3))
    for b in range(2):
        o = 3 * b
        high = high_t if b == 0 else high_r
        for i in range(3):
            for j in range(3):
                a, t = K[o + i, o + j], K[o + j, o + i]
                if not abs(a - t) <= 1e-9 + 1e-9 * abs(t):
                    return -1, 0.0
                B[i, j] = 0.5 * (a + t)
        symmetric_eigen(B, w, V)
        if w[0] < -1e-9 * max(1.0, abs(w[2])):
            return -2, w[0]
        if w[2] > high:
            status = 1
            for i in range(3):
                for j in range(3):
                    s = 0.0
                    for k in range(3):
                        s += V[i, k] * min(w[k], high) * V[j, k]
                    out[o + i, o + j] = s
    return status, 0.0
