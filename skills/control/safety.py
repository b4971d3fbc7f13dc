"""Always-on safety of the shared controller: reference smoothing and torque limiting.

`ReferenceSmoother` turns the latest (tree-rate, possibly stepping) reference into a smooth desired
pose at the control rate: a critically damped second-order filter with the reference's own velocity
and acceleration fed forward, so a smooth reference is followed without lag while a step in pose
becomes a motion with continuous velocity and bounded acceleration (no torque step).
`TorqueLimiter` saturates each joint torque and bounds its rate of change; non-finite torques are
replaced by the last safe command.
"""

from __future__ import annotations

import math

import numpy as np

from skills.control.rotations import wxyz_from_rotation


class TorqueLimiter:
    """|tau_i| <= limit_i and |tau_i(k) - tau_i(k-1)| <= rate_limit * dt, every step.

    Works on Python floats (7 joints are cheaper that way than as numpy calls).
    """

    def __init__(self, limits_Nm: np.ndarray, rate_limit_Nm_s: float, dt_s: float) -> None:
        if rate_limit_Nm_s <= 0.0 or dt_s <= 0.0:
            raise ValueError("torque rate limit and control period must be positive")
        self.limits_Nm = np.asarray(limits_Nm, dtype=float).copy()
        self._limits = self.limits_Nm.tolist()
        self.step_Nm = rate_limit_Nm_s * dt_s
        self._prev = [0.0] * len(self._limits)
        self.previous = np.zeros_like(self.limits_Nm)
        self.nonfinite_count = 0

    def reset(self, tau_Nm: np.ndarray) -> None:
        self._prev = [min(max(float(t), -lim), lim) for t, lim in zip(tau_Nm, self._limits, strict=True)]
        self.previous = np.array(self._prev)

    def __call__(self, tau_Nm: np.ndarray) -> np.ndarray:
        step = self.step_Nm
        out = []
        bad = False
        for t, p, lim in zip(tau_Nm.tolist(), self._prev, self._limits, strict=True):
            if not math.isfinite(t):  # NaN or +-inf: keep the last safe command
                t, bad = p, True
            lo = p - step
            if lo < -lim:
                lo = -lim
            hi = p + step
            if hi > lim:
                hi = lim
            out.append(lo if t < lo else (hi if t > hi else t))
        if bad:
            self.nonfinite_count += 1
        self._prev = out
        self.previous = result = np.array(out)
        return result


def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def _quat_exp(rx: float, ry: float, rz: float):
    """Unit quaternion (w, x, y, z) of the rotation vector r."""
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle < 1e-12:
        return (1.0, 0.5 * rx, 0.5 * ry, 0.5 * rz)
    s = math.sin(0.5 * angle) / angle
    return (math.cos(0.5 * angle), s * rx, s * ry, s * rz)


def _quat_log(q):
    """Rotation vector of the unit quaternion q (shortest rotation)."""
    w, x, y, z = q
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        return (2.0 * x, 2.0 * y, 2.0 * z)
    k = 2.0 * math.atan2(n, w) / n
    return (k * x, k * y, k * z)


def _quat_normalized(q):
    w, x, y, z = q
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    return (w * n, x * n, y * n, z * n)


def _quat_from_rows(R) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation given as 3 rows of Python floats (Shepperd's method)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    tr = r00 + r11 + r22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s)
    if r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        return ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s)
    if r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        return ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s)
    s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
    return ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s)


def quat_to_matrix(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ])


class ReferenceSmoother:
    """Second-order smoothing of pose, first-order smoothing of stiffness and feed-forward wrench.

    Pose:  p'' = a_t + 2 w (v_t - p') + w^2 (p_t - p), the same on SO(3) with the error
    log(R_t R^T), acceleration bounded. Between reference updates the target (p_t, v_t, a_t) is
    extrapolated with the reference's velocity and acceleration (at most `extrapolate_max_s`), so a
    reference sent at the tree rate gives a continuous target. The per-step arithmetic runs on
    Python floats (3- and 4-vectors are cheaper that way than as numpy arrays).

    What the control laws read: `p`, `R`, `twist`, `pose_error(...)`, the smoothed stiffness `K`,
    feed-forward wrench `F` (`F_active`: not settled at zero) and acceleration `a_ff`; every
    underscored attribute is the filter's own state.
    """

    def __init__(self, dt_s: float, bandwidth_rad_s: float, stiffness_time_s: float,
                 extrapolate_max_s: float = 0.05, acceleration_max: float = 10.0) -> None:
        self.dt = dt_s
        self.w = bandwidth_rad_s
        self.acc_max = acceleration_max
        self.alpha_K = min(1.0, dt_s / stiffness_time_s)
        self.extrapolate_max_s = extrapolate_max_s
        self.reset(0.0, np.zeros(3), np.eye(3), np.eye(6))

    def reset(self, t_s: float, p: np.ndarray, R: np.ndarray, K: np.ndarray) -> None:
        zero = (0.0, 0.0, 0.0)
        self.t_ref = t_s
        self._t_state = t_s
        self._p_ref = tuple(float(x) for x in p)
        self._q_ref = tuple(wxyz_from_rotation(R).tolist())
        self._v_ref = self._a_ref = self._w_ref = self._al_ref = zero
        self._moving = False
        self._p = self._p_ref
        self._q = self._q_ref
        self._v = self._om = zero
        self.K_ref = np.array(K, dtype=float)
        self.K = self.K_ref.copy()
        self.F_ref = np.zeros(6)
        self.F = np.zeros(6)
        self._filtering = False
        self.F_active = False
        """False when the feed-forward wrench is zero and settled (lets the controller skip it)."""
        self.a_ff = np.zeros(6)

    def set_target(self, t_s: float, p, v, a, R, w, alpha, K, F) -> None:
        """New target: pose (p, R), twist (v, w), acceleration (a, alpha), stiffness K (6x6), wrench F."""
        f = float
        self.t_ref = t_s
        self._p_ref = (f(p[0]), f(p[1]), f(p[2]))
        self._v_ref = (f(v[0]), f(v[1]), f(v[2]))
        self._a_ref = (f(a[0]), f(a[1]), f(a[2]))
        self._q_ref = tuple(wxyz_from_rotation(R).tolist())
        self._w_ref = (f(w[0]), f(w[1]), f(w[2]))
        self._al_ref = (f(alpha[0]), f(alpha[1]), f(alpha[2]))
        self._moving = any(self._v_ref) or any(self._a_ref) or any(self._w_ref) or any(self._al_ref)
        self.a_ff = np.array(self._a_ref + self._al_ref)
        K = np.asarray(K, dtype=float)
        F = np.asarray(F, dtype=float)
        if not (np.array_equal(K, self.K_ref) and np.array_equal(F, self.F_ref)):
            self.K_ref = K.copy()
            self.F_ref = F.copy()
            self._filtering = True
            self.F_active = True

    @property
    def p(self) -> np.ndarray:
        """Smoothed desired position (m)."""
        return np.array(self._p)

    @property
    def R(self) -> np.ndarray:
        """Smoothed desired orientation (rotation matrix)."""
        return quat_to_matrix(self._q)

    @property
    def pose_floats(self) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Smoothed desired position and orientation quaternion (w, x, y, z) as Python floats."""
        return self._p, self._q

    def pose_error(self, position: list[float], R: list[list[float]]) -> tuple[float, ...]:
        """(p_d - p, log(R_d R^T)) of a measured pose given as Python lists (6 floats)."""
        sx, sy, sz = self._p
        q = _quat_from_rows(R)
        ex, ey, ez = _quat_log(_quat_mul(self._q, (q[0], -q[1], -q[2], -q[3])))
        return (sx - position[0], sy - position[1], sz - position[2], ex, ey, ez)

    @property
    def twist(self) -> list[float]:
        """Smoothed desired twist (v, omega) as 6 floats."""
        return [*self._v, *self._om]

    def step(self, t_s: float) -> None:
        """Advance the smoothed reference to time `t_s` (one control period after the last call)."""
        if t_s - self._t_state < 0.5 * self.dt:
            return  # already at t_s (e.g. the first step after a reset)
        self._t_state = t_s
        dt, w = self.dt, self.w
        w2, c1 = w * w, 2.0 * w
        px, py, pz = self._p_ref
        ax, ay, az = self._a_ref
        bx, by, bz = self._al_ref
        q_t = self._q_ref
        if self._moving:
            # the target at the time of the current state (t_s - dt); integrating one period then
            # lands on the target at t_s (a consistent ramp is followed without lead or lag)
            te = t_s - dt - self.t_ref
            te = -dt if te < -dt else (self.extrapolate_max_s if te > self.extrapolate_max_s else te)
            vx, vy, vz = self._v_ref
            wx, wy, wz = self._w_ref
            h = 0.5 * te
            px += (vx + h * ax) * te
            py += (vy + h * ay) * te
            pz += (vz + h * az) * te
            q_t = _quat_mul(_quat_exp((wx + h * bx) * te, (wy + h * by) * te, (wz + h * bz) * te), q_t)
            vx += ax * te
            vy += ay * te
            vz += az * te
            wx += bx * te
            wy += by * te
            wz += bz * te
        else:
            vx = vy = vz = wx = wy = wz = 0.0
        sx, sy, sz = self._p
        ux, uy, uz = self._v
        gx = ax + c1 * (vx - ux) + w2 * (px - sx)
        gy = ay + c1 * (vy - uy) + w2 * (py - sy)
        gz = az + c1 * (vz - uz) + w2 * (pz - sz)
        n = math.sqrt(gx * gx + gy * gy + gz * gz)
        if n > self.acc_max:
            k = self.acc_max / n
            gx, gy, gz = gx * k, gy * k, gz * k
        ux, uy, uz = ux + dt * gx, uy + dt * gy, uz + dt * gz
        self._v = (ux, uy, uz)
        self._p = (sx + dt * ux, sy + dt * uy, sz + dt * uz)
        q = self._q
        qc = (q[0], -q[1], -q[2], -q[3])
        ex, ey, ez = _quat_log(_quat_mul(q_t, qc))  # log(R_t R^T), base frame
        ox, oy, oz = self._om
        gx = bx + c1 * (wx - ox) + w2 * ex
        gy = by + c1 * (wy - oy) + w2 * ey
        gz = bz + c1 * (wz - oz) + w2 * ez
        n = math.sqrt(gx * gx + gy * gy + gz * gz)
        if n > 4.0 * self.acc_max:
            k = 4.0 * self.acc_max / n
            gx, gy, gz = gx * k, gy * k, gz * k
        ox, oy, oz = ox + dt * gx, oy + dt * gy, oz + dt * gz
        self._om = (ox, oy, oz)
        self._q = _quat_normalized(_quat_mul(_quat_exp(dt * ox, dt * oy, dt * oz), q))
        if self._filtering:
            self.K = self.K + self.alpha_K * (self.K_ref - self.K)
            self.F = self.F + self.alpha_K * (self.F_ref - self.F)
            settled = float(np.abs(self.K_ref - self.K).max()) < 1e-9
            if settled and float(np.abs(self.F_ref - self.F).max()) < 1e-9:
                self.K = self.K_ref.copy()
                self.F = self.F_ref.copy()
                self._filtering = False
            self.F_active = self._filtering or bool(self.F.any())
