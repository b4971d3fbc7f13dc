"""Run metrics computed from the backend's recorded timeseries (paper 000, Sec. 4 comparisons).

    force_mean_N, force_max_N   |F_contact| over samples in contact (|F| > CONTACT_THRESHOLD_N) / overall max
    torque_rms_Nm               per joint, RMS of the commanded torque
    energy_J                    integral of the weighted joint power sum_i pi_i |tau_i omega_i| dt,
                                pi = JOINT_POWER_WEIGHTS (paper 000); absolute power: braking costs energy too
    torque_rate_rms_Nm_s        RMS over joints and time of d tau / dt
    joint_acc_rms               RMS over joints and time of the joint acceleration (rad/s^2), from dq
    tracking_rms_m              RMS of |x - x_d| (tool position vs its reference)
A metric whose signals are missing is None.

The per-sample series behind these numbers (`weighted_power_W`, `cumulative_energy_J`,
`torque_rate_Nm_s`, `joint_acceleration_rad_s2`) are public too, so that plots show exactly the
quantities the metrics summarise.
"""

from __future__ import annotations

from typing import Any

import numpy as np

JOINT_POWER_WEIGHTS = np.array([0.1, 0.4, 0.2, 0.15, 0.05, 0.05, 0.05])
CONTACT_THRESHOLD_N = 0.5
METRIC_NAMES = (
    "force_mean_N",
    "force_max_N",
    "torque_rms_Nm",
    "energy_J",
    "torque_rate_rms_Nm_s",
    "joint_acc_rms",
    "tracking_rms_m",
)


def _signal(ts: dict[str, np.ndarray], name: str, n: int) -> np.ndarray | None:
    value = ts.get(name)
    if value is None:
        return None
    value = np.asarray(value, dtype=float)
    return value if len(value) == n and n > 0 else None


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values)))) if values.size else 0.0


def contact_force_N(F_contact: np.ndarray) -> np.ndarray:
    """|F| per sample from N, N x 3 or N x 6 (force first) contact-force records."""
    if F_contact.ndim == 1:
        return np.abs(F_contact)
    return np.linalg.norm(F_contact.reshape(len(F_contact), -1)[:, :3], axis=1)


def weighted_power_W(tau: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Per sample, the weighted joint power sum_i pi_i |tau_i omega_i| (paper 000, Fig. 9), N x 7 inputs."""
    return np.abs(np.asarray(tau, dtype=float) * np.asarray(dq, dtype=float)) @ JOINT_POWER_WEIGHTS


def cumulative_energy_J(t: np.ndarray, power_W: np.ndarray) -> np.ndarray:
    """Trapezoidal running integral of `power_W` over `t`, starting at 0 (its last value is energy_J)."""
    t, power_W = np.asarray(t, dtype=float), np.asarray(power_W, dtype=float)
    steps = 0.5 * (power_W[1:] + power_W[:-1]) * np.diff(t)
    return np.concatenate([[0.0], np.cumsum(steps)]) if len(t) else np.zeros(0)


def torque_rate_Nm_s(t: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Per joint, the joint torque variation rate d tau / dt by finite differences, (N - 1) x joints."""
    t, tau = np.asarray(t, dtype=float), np.asarray(tau, dtype=float)
    return np.diff(tau, axis=0) / np.diff(t)[:, None]


def joint_acceleration_rad_s2(t: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Per joint, the angular acceleration d omega / dt by finite differences, (N - 1) x joints."""
    t, dq = np.asarray(t, dtype=float), np.asarray(dq, dtype=float)
    return np.diff(dq, axis=0) / np.diff(t)[:, None]


def overall_rms(per_joint_rms: list[float] | None) -> float | None:
    """RMS over all joints from per-joint RMS values over the same samples (e.g. torque_rms_Nm)."""
    return None if per_joint_rms is None else _rms(np.asarray(per_joint_rms, dtype=float))


def compute_metrics(ts: dict[str, np.ndarray] | None) -> dict[str, Any]:
    """The report's metrics from timeseries t, q, dq, tau, x, x_d, F_contact (see module doc)."""
    metrics: dict[str, Any] = dict.fromkeys(METRIC_NAMES)
    if not ts or "t" not in ts:
        return metrics
    t = np.asarray(ts["t"], dtype=float)
    n = len(t)
    if n == 0:
        return metrics
    force = _signal(ts, "F_contact", n)
    if force is not None:
        magnitude = contact_force_N(force)
        in_contact = magnitude[magnitude > CONTACT_THRESHOLD_N]
        metrics["force_mean_N"] = float(in_contact.mean()) if in_contact.size else 0.0
        metrics["force_max_N"] = float(magnitude.max())
    tau, dq = _signal(ts, "tau", n), _signal(ts, "dq", n)
    if tau is not None:
        metrics["torque_rms_Nm"] = [_rms(tau[:, j]) for j in range(tau.shape[1])]
        metrics["torque_rate_rms_Nm_s"] = _rms(torque_rate_Nm_s(t, tau)) if n > 1 else 0.0
        if dq is not None and tau.shape[1] == len(JOINT_POWER_WEIGHTS) == dq.shape[1]:
            power_W = weighted_power_W(tau, dq)
            metrics["energy_J"] = float(cumulative_energy_J(t, power_W)[-1]) if n > 1 else 0.0
    if dq is not None:
        metrics["joint_acc_rms"] = _rms(joint_acceleration_rad_s2(t, dq)) if n > 1 else 0.0
    x, x_d = _signal(ts, "x", n), _signal(ts, "x_d", n)
    if x is not None and x_d is not None:
        metrics["tracking_rms_m"] = _rms(np.linalg.norm(x[:, :3] - x_d[:, :3], axis=1))
    return metrics
