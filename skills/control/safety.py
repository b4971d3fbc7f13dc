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

from skills.control.kernels import filter_impedance, limit_torque, same_values, smooth_pose
from skills.control.rotations import wxyz_from_rotation

_FLOAT64 = np.dtype(np.float64)


class TorqueLimiter:
    """|tau_i| <= limit_i and |tau_i(k) - tau_i(k-1)| <= rate_limit * dt, every step.

    The per-step arithmetic is compiled (`skills.control.kernels.limit_torque`).
    """

    def __init__(self, limits_Nm: np.ndarray, rate_limit_Nm_s: float, dt_s: float) -> None:
        if rate_limit_Nm_s <= 0.0 or dt_s <= 0.0:
            raise ValueError("torque rate limit and control period must be positive")
        self.limits_Nm = np.asarray(limits_Nm, dtype=float).copy()
        self.step_Nm = float(rate_limit_Nm_s * dt_s)
        self.previous = np.zeros_like(self.limits_Nm)
        self.nonfinite_count = 0

    def reset(self, tau_Nm: np.ndarray) -> None:
        lim = self.limits_Nm
        self.previous = np.clip(np.asarray(tau_Nm, dtype=float), -lim, lim)

    def __call__(self, tau_Nm: np.ndarray) -> np.ndarray:
        result = np.empty_like(self.limits_Nm)
        if limit_torque(np.asarray(tau_Nm, dtype=float), self.previous, self.limits_Nm, self.step_Nm, result):
            self.nonfinite_count += 1
        self.previous = result
        return result

    def limit_in_place(self, tau_Nm: np.ndarray) -> np.ndarray:
        """`__call__` on a torque the caller hands over (a law's new array of the step): limited in
        place and kept as the last command, without a new array (in the control loop that allocation
        cost about 2 us a step). Anything but a writable float64 vector of the right size goes through
        `__call__`."""
        if (tau_Nm.__class__ is not np.ndarray or tau_Nm.dtype is not _FLOAT64
                or tau_Nm.shape != self.limits_Nm.shape or not tau_Nm.flags.writeable):
            return self(tau_Nm)
        if limit_torque(tau_Nm, self.previous, self.limits_Nm, self.step_Nm, tau_Nm):
            self.nonfinite_count += 1
        self.previous = tau_Nm
        return tau_Nm



def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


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
    reference sent at the tree rate gives a continuous target. The per-step arithmetic is compiled
    (`skills.control.kernels.smooth_pose`).

    What the control laws read: `p`, `R`, `twist`, `pose_error(...)`, `desired` (the compiled laws'
    input: p, quaternion w x y z, v, omega in one array), the smoothed stiffness `K`, feed-forward
    wrench `F` (`F_active`: not settled at zero) and acceleration `a_ff`; every underscored
    attribute is the filter's own state.
    """

    def __init__(self, dt_s: float, bandwidth_rad_s: float, stiffness_time_s: float,
                 extrapolate_max_s: float = 0.05, acceleration_max: float = 10.0) -> None:
        self.dt = dt_s
        self.w = bandwidth_rad_s
        self.acc_max = acceleration_max
        self.alpha_K = min(1.0, dt_s / stiffness_time_s)
        self.extrapolate_max_s = extrapolate_max_s
        self.desired = np.zeros(13)
        """Smoothed desired p (3), quaternion w, x, y, z (4), v (3), omega (3); read it, never write it."""
        self._target = np.zeros(19)
        """The reference: p (3), quaternion (4), v (3), omega (3), a (3), alpha (3)."""
        self.reset(0.0, np.zeros(3), np.eye(3), np.eye(6))

    def reset(self, t_s: float, p: np.ndarray, R: np.ndarray, K: np.ndarray) -> None:
        self.t_ref = t_s
        self._t_state = t_s
        target = self._target
        target[:] = 0.0
        target[0:3] = np.asarray(p, dtype=float)
        target[3:7] = wxyz_from_rotation(R)
        self._moving = False
        self.desired[:] = 0.0
        self.desired[0:7] = target[0:7]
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
        target = np.empty(19)
        target[0:3] = p
        target[3:7] = wxyz_from_rotation(R)
        target[7:10] = v
        target[10:13] = w
        target[13:16] = a
        target[16:19] = alpha
        self.set_target_vector(t_s, target, K, F)

    def set_target_vector(self, t_s: float, target: np.ndarray, K: np.ndarray, F: np.ndarray) -> None:
        """New target as one 19-vector (p, unit quaternion w x y z, v, omega, a, alpha), stiffness K
        (6x6) and wrench F (6); the smoother keeps `target` (the caller passes a new array)."""
        self.t_ref = t_s
        self._target = target
        self._moving = any(target[7:19].tolist())  # any twist or acceleration (cheaper than ndarray.any)
        self.a_ff = target[13:19].copy()
        if not (same_values(K, self.K_ref) and same_values(F, self.F_ref)):
            self.K_ref = np.array(K, dtype=float)
            self.F_ref = np.array(F, dtype=float)
            self._filtering = True
            self.F_active = True

    @property
    def p(self) -> np.ndarray:
        """Smoothed desired position (m)."""
        return self.desired[0:3].copy()

    @property
    def R(self) -> np.ndarray:
        """Smoothed desired orientation (rotation matrix)."""
        return quat_to_matrix(self.desired[3:7].tolist())

    @property
    def pose_floats(self) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Smoothed desired position and orientation quaternion (w, x, y, z) as Python floats."""
        d = self.desired.tolist()
        return (d[0], d[1], d[2]), (d[3], d[4], d[5], d[6])

    def pose_error(self, position: list[float], R: list[list[float]]) -> tuple[float, ...]:
        """(p_d - p, log(R_d R^T)) of a measured pose given as Python lists (6 floats)."""
        (sx, sy, sz), q_d = self.pose_floats
        q = _quat_from_rows(R)
        ex, ey, ez = _quat_log(_quat_mul(q_d, (q[0], -q[1], -q[2], -q[3])))
        return (sx - position[0], sy - position[1], sz - position[2], ex, ey, ez)

    @property
    def twist(self) -> list[float]:
        """Smoothed desired twist (v, omega) as 6 floats."""
        return self.desired[7:13].tolist()

    def step(self, t_s: float) -> None:
        """Advance the smoothed reference to time `t_s` (one control period after the last call)."""
        if t_s - self._t_state < 0.5 * self.dt:
            return  # already at t_s (e.g. the first step after a reset)
        self._t_state = t_s
        dt = self.dt
        # the target at the time of the current state (t_s - dt); integrating one period then lands
        # on the target at t_s (a consistent ramp is followed without lead or lag)
        te = t_s - dt - self.t_ref
        te = -dt if te < -dt else (self.extrapolate_max_s if te > self.extrapolate_max_s else te)
        smooth_pose(self.desired, self._target, self._moving, te, dt, self.w, self.acc_max)
        if self._filtering:  # new arrays: a law may tell a changed K by its identity
            K, F = np.empty_like(self.K), np.empty_like(self.F)
            if filter_impedance(self.K, self.K_ref, self.F, self.F_ref, self.alpha_K, K, F):
                K, F = self.K_ref.copy(), self.F_ref.copy()
                self._filtering = False
            self.K, self.F = K, F
            self.F_active = self._filtering or any(F.tolist())
