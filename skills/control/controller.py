"""The shared impedance controller host: reference intake, smoothing, always-on safety, one law.

Skills call `set_reference(ImpedanceReference)`, `hold()` and `release()`; the backend calls
`reset(t, q, dq)` once and `compute(t, q, dq) -> tau` every control period (1 kHz).

The mode (`skills.control.modes`) is a stiffness source (`skills.control.stiffness_sources`: the
reference's, constant high, constant low, configured) and a control law (`skills.control.laws`:
Cartesian impedance with null-space posture, joint variable stiffness, joint position), so
aic / hic / lic / fixed x law is a product, not a switch. Settings: `skills.control.config`.

Per reference the host validates it, replaces its stiffness by the source's, estimates its
acceleration from consecutive references, and hands pose, twist, acceleration, stiffness and
feed-forward wrench to the `ReferenceSmoother`; damping ratio, null-space posture and stiffness peak
ratio go to the law's `ReferenceTargets`. Per control period it advances the smoother, calls the
law once and applies the `TorqueLimiter` (joint torque saturation and torque-rate limit, from the
robot model). `hold()` moves the target smoothly to the measured pose with zero velocity and no
feed-forward wrench.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from skills.control.config import ControllerConfig
from skills.control.dynamics import ArmDynamics, ArmModel
from skills.control.kernels import bound_feedforward, bound_stiffness, reference_target, same_values
from skills.control.kinematics import IkResult, solve_ik
from skills.control.laws import LawContext, ReferenceTargets
from skills.control.limits import ROBOT_LIMITS as LIMITS
from skills.control.reference import ImpedanceReference
from skills.control.registry import controller_mode, law_class, source_class
from skills.control.rotations import rotation_from_wxyz
from skills.control.safety import ReferenceSmoother, TorqueLimiter

_LAST_DAMPING: list = [None, None]
"""The last explicit damping checked and its checked value (skills resend the same one every tick)."""


def _explicit_damping(D: np.ndarray | None) -> np.ndarray | None:
    """A reference's explicit translational damping, checked (3x3, symmetric PSD, finite)."""
    if D is None:
        return None
    D = np.asarray(D, dtype=float)
    last, checked = _LAST_DAMPING
    if last is not None and same_values(last, D):
        return checked
    _LAST_DAMPING[0] = D.copy()
    _LAST_DAMPING[1] = _check_damping(D)
    return _LAST_DAMPING[1]


def _check_damping(D: np.ndarray) -> np.ndarray:
    if D.shape != (3, 3) or not np.isfinite(D).all():
        raise ValueError("reference damping_translational_N_s_m must be a finite 3x3 matrix, "
                         f"got shape {D.shape}")
    D = 0.5 * (D + D.T)
    if np.linalg.eigvalsh(D).min() < 0.0:
        raise ValueError("reference damping_translational_N_s_m must be positive semi-definite "
                         "(hint: diag(100, 100, 150) N s/m as in paper 001)")
    return D


def _remembers_last(bound: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """`bound` (a float array -> the array itself when within bounds, else a bounded copy) computed
    once per distinct value: skills resend the same stiffness and wrench at every tick. Errors are
    raised, and remembered never."""
    last: list = [None, None]  # the last value bounded, and its bounded value

    @functools.wraps(bound)
    def remembering(value: np.ndarray) -> np.ndarray:
        value = np.asarray(value, dtype=float)
        seen, bounded = last
        if seen is not None and same_values(seen, value):
            return value if bounded is seen else bounded.copy()
        out = bound(value)
        last[0] = seen = value.copy()
        last[1] = seen if out is value else out.copy()  # the caller may write into `out`
        return out

    return remembering


@_remembers_last
def bounded_stiffness(K: np.ndarray) -> np.ndarray:
    """The 6x6 stiffness `K` with each block's eigenvalues saturated at the robot's bounds
    (`skills.control.limits`); `K` itself when it is within them. Non-finite, asymmetric or
    negative-definite stiffness is refused with a ValueError."""
    if K.shape != (6, 6) or not np.isfinite(K).all():
        raise ValueError(f"reference stiffness must be a finite 6x6 matrix, got shape {K.shape}")
    out = np.empty((6, 6))
    status, smallest = bound_stiffness(K, LIMITS.stiffness_max_N_m, LIMITS.stiffness_rot_max_Nm_rad, out)
    if status == -1:
        raise ValueError("reference stiffness must be symmetric")
    if status == -2:
        raise ValueError(f"reference stiffness must be positive semi-definite, smallest eigenvalue "
                         f"{smallest:g}")
    return out if status == 1 else K


@_remembers_last
def bounded_feedforward(F: np.ndarray) -> np.ndarray:
    """The feed-forward wrench with its force and its torque each saturated at the robot's bound
    (|F| <= 150 N, |T| <= 20 N m for the Panda; direction kept); `F` itself when within them.
    ValueError if it is not finite. Compiled (`kernels.bound_feedforward`)."""
    out = np.empty(6)
    if not bound_feedforward(np.ascontiguousarray(F).reshape(6), LIMITS.feedforward_force_max_N,
                             LIMITS.feedforward_torque_max_Nm, out):
        raise ValueError("reference velocity and feed-forward wrench must be finite")
    return F if same_values(out, F) else out


class ImpedanceController:
    """The shared controller hosted by a robot backend (see module doc)."""

    def __init__(self, arm: ArmModel, config: ControllerConfig | None = None, dt_s: float = 0.001) -> None:
        self.arm = arm
        self.config = config = config or ControllerConfig()
        self.dt_s = dt_s
        self.dyn = ArmDynamics(arm)
        n = arm.model.nv
        self.n = n
        sm = config.smoothing
        self.smoother = ReferenceSmoother(dt_s, sm.bandwidth_rad_s, sm.stiffness_time_s,
                                          acceleration_max=sm.acceleration_max_m_s2)
        rate_limit = arm.torque_rate_limit_Nm_s if config.torque_rate_limit_Nm_s is None \
            else min(config.torque_rate_limit_Nm_s, arm.torque_rate_limit_Nm_s)  # lowered, never raised
        self.limiter = TorqueLimiter(arm.torque_limits_Nm, rate_limit, dt_s)
        self._q_mid = 0.5 * (arm.q_min + arm.q_max)
        self.targets = ReferenceTargets(posture_q=self._q_mid.copy())
        self.mode = config.mode
        self.source = source_class(config.mode_source)(config.section(config.mode_source))
        law = law_class(config.mode_law)
        self.law = law(LawContext(arm, self.dyn, self.smoother, self.targets, dt_s), config.section(law.name))
        self._law_compute = self.law.compute
        self._reference: ImpedanceReference | None = None
        self._last_ref_t = -np.inf
        self._last_ref_v = np.zeros(6)
        self.t_s = 0.0
        self.tau = np.zeros(n)
        self._q = self._q_mid.copy()

    # ----------------------------------------------------------------- skill-facing API
    def set_reference(self, ref: ImpedanceReference) -> None:
        """Adopt `ref` as the new target (smoothed; the mode's stiffness source may replace its stiffness)."""
        target, twist = np.empty(19), self._last_ref_v.copy()  # kept only if the whole reference is valid
        status = reference_target(_array(ref.position_m, 3), _array(ref.orientation_wxyz, 4),
                                  _array(ref.linear_velocity_m_s, 3), _array(ref.angular_velocity_rad_s, 3),
                                  twist, self.t_s + self.dt_s - self._last_ref_t,
                                  self.config.acceleration_max_m_s2, target)
        if status:
            raise ValueError(_REFERENCE_ERRORS[status](ref))
        K = bounded_stiffness(self.source.stiffness(ref))
        F = bounded_feedforward(ref.feedforward_wrench)
        t = self.t_s + self.dt_s  # references are set between steps: they hold from the next step on
        zeta = float(ref.damping_ratio) if self.config.damping_ratio is None else self.config.damping_ratio
        if not LIMITS.damping_ratio_min <= zeta <= LIMITS.damping_ratio_max:
            raise ValueError(f"reference damping_ratio must be in [{LIMITS.damping_ratio_min:g}, "
                             f"{LIMITS.damping_ratio_max:g}], got {ref.damping_ratio}")
        targets = self.targets
        targets.damping_ratio = zeta
        if ref.nullspace_posture_q is not None:
            posture = np.asarray(ref.nullspace_posture_q, dtype=float).reshape(self.n)
            if not np.isfinite(posture).all():
                raise ValueError("reference nullspace_posture_q must be finite")
            targets.set_posture(np.clip(posture, self.arm.q_min, self.arm.q_max))
        else:
            targets.set_posture(self._q_mid.copy())
        targets.stiffness_peak_ratio = self.source.peak_ratio(ref, K)
        targets.damping_translational = _explicit_damping(ref.damping_translational_N_s_m)
        targets.desired_force_N = _optional_vector(ref.desired_force_N, "desired_force_N")
        targets.force_min_N = _optional_vector(ref.force_min_N, "force_min_N")
        targets.force_max_N = _optional_vector(ref.force_max_N, "force_max_N")
        targets.selection_lambda = _selection_lambda(ref.selection_lambda)
        targets.selection_frame_R = _selection_frame(ref.selection_frame_R)
        self.smoother.set_target_vector(t, target, K, F)
        self._last_ref_t, self._last_ref_v = t, twist
        self._reference = ref

    def hold(self) -> None:
        """Safe hold: target = the measured pose, zero velocity, no feed-forward wrench (smoothed)."""
        sm = self.smoother
        p = self.dyn.position.copy()
        R = self.dyn.rotation.copy()
        z = np.zeros(3)
        sm.set_target(self.t_s + self.dt_s, p, z, z, R, z, z, sm.K_ref.copy(), np.zeros(6))
        self._last_ref_t = -np.inf
        self._last_ref_v = np.zeros(6)

    def release(self) -> None:
        """A skill lets go of the controller: same as `hold()`."""
        self.hold()

    @property
    def replays_demonstration(self) -> bool:
        """Whether the mode replays a recorded demonstration (`ControllerMode.replays_demonstration`):
        skills then follow their recorded segment instead of their learned model."""
        return controller_mode(self.mode).replays_demonstration

    @property
    def reference(self) -> ImpedanceReference | None:
        """The last reference a skill set (None before the first)."""
        return self._reference

    def solve_ik(self, position_m: np.ndarray, orientation_wxyz: np.ndarray, q0: np.ndarray | None = None,
                 **kwargs) -> IkResult:
        """IK of a TCP pose within joint limits (used for workspace checks)."""
        R = rotation_from_wxyz(np.asarray(orientation_wxyz, dtype=float))
        start = self._q if q0 is None else np.asarray(q0, dtype=float)
        return solve_ik(self.arm, np.asarray(position_m, dtype=float), R, start, chain=self.dyn.chain_packed,
                        **kwargs)

    # ----------------------------------------------------------------- backend-facing API
    def reset(self, t_s: float, q: np.ndarray, dq: np.ndarray) -> None:
        """Start holding the current pose with gravity compensation already applied."""
        self.t_s = t_s
        self._q = np.array(q, dtype=float)
        self.dyn.update(self._q, np.asarray(dq, dtype=float))
        K = self.source.stiffness(ImpedanceReference(position_m=self.dyn.position.copy(),
                                                     orientation_wxyz=np.array([1.0, 0.0, 0.0, 0.0])))
        self.smoother.reset(t_s, self.dyn.position.copy(), self.dyn.rotation.copy(), K)
        self.limiter.reset(self.dyn.nle.copy())
        self.tau = self.limiter.previous.copy()
        self.law.reset(self._q)
        self._last_ref_t = -np.inf
        self._reference = None

    def compute(self, t_s: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Joint torques (N m) for this control period, within torque and torque-rate limits."""
        self.t_s = t_s
        self._q = q
        self.smoother.step(t_s)
        self.tau = self.limiter.limit_in_place(self._law_compute(q, dq))  # the law's new array
        return self.tau

    # ----------------------------------------------------------------- diagnostics
    @property
    def desired_position_m(self) -> np.ndarray:
        return self.smoother.p

    @property
    def desired_rotation(self) -> np.ndarray:
        return self.smoother.R

    @property
    def stiffness_translational_N_m(self) -> np.ndarray:
        return self.smoother.K[:3, :3]

    @property
    def applied_stiffness_N_m(self) -> np.ndarray:
        """The translational stiffness the tool sees (see `ControlLaw.applied_stiffness_N_m`)."""
        return self.law.applied_stiffness_N_m()


def _array(value, n: int) -> np.ndarray:
    """`value` as a contiguous float n-vector (what the compiled intake reads)."""
    return np.ascontiguousarray(value, dtype=float).reshape(n)


_REFERENCE_ERRORS = {
    1: lambda ref: f"reference position must be finite, got {np.asarray(ref.position_m, dtype=float)}",
    2: lambda ref: f"orientation quaternion {np.asarray(ref.orientation_wxyz, dtype=float).tolist()} "
                   "has zero norm or is not finite",
    3: lambda ref: "reference velocity and feed-forward wrench must be finite",
}
"""What a `reference_target` status other than 0 says about the reference."""


def _optional_vector(value, name: str) -> np.ndarray | None:
    """A finite 3-vector, or None."""
    if value is None:
        return None
    v = np.asarray(value, dtype=float).reshape(3).copy()
    if not np.isfinite(v).all():
        raise ValueError(f"reference {name} must be finite, got {v}")
    return v


def _selection_lambda(value) -> np.ndarray | None:
    """A reference's per-axis lambda: 3 finite values in [0, 1], or None."""
    if value is None:
        return None
    lam = np.asarray(value, dtype=float).reshape(-1)
    if lam.shape != (3,) or not np.isfinite(lam).all() or lam.min() < 0.0 or lam.max() > 1.0:
        raise ValueError(f"reference selection_lambda must be 3 values in [0, 1], got {value!r}")
    return lam.copy()


def _selection_frame(value) -> np.ndarray | None:
    """A reference's selection frame: a proper 3x3 rotation, or None."""
    if value is None:
        return None
    R = np.asarray(value, dtype=float)
    if R.shape != (3, 3) or not np.isfinite(R).all() or not np.allclose(R.T @ R, np.eye(3), atol=1e-6) \
            or np.linalg.det(R) < 0.0:
        raise ValueError("reference selection_frame_R must be a 3x3 rotation (orthonormal columns, "
                         "det +1: the frame's axes in the base frame)")
    return R.copy()
