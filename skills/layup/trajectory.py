"""The layup trajectory: strokes (DMP rollouts) joined by minimum-jerk transitions, in the base frame.

Segments, sampled at the tree period: a transition from the current pose to the first stroke's
start (position and orientation, the roller turned normal to the plate), each stroke's rollout,
a transition at hover height to the next stroke's start, and a final lift along the normal. Every
segment starts and ends at rest, so the joins have continuous (zero) velocity and acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.layup.plate import Plate, Stroke
from skills.layup.stroke_model import StrokeModel


@dataclass(frozen=True)
class TransitionParams:
    speed_m_s: float = 0.1
    """Peak speed of a transition."""
    angular_speed_rad_s: float = 0.6
    min_duration_s: float = 0.6
    lift_m: float = 0.05


@dataclass
class Trajectory:
    t_s: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    stroke: np.ndarray
    """Index of the stroke each sample belongs to, -1 in transitions."""
    turn_s: float
    """Duration of the first transition, over which the orientation turns to the plate's."""


def minimum_jerk(
    p0: np.ndarray, p1: np.ndarray, duration_s: float, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities of the minimum-jerk path p0 -> p1 (rest to rest), end included."""
    n = max(1, int(np.ceil(duration_s / dt_s)))
    tau = np.linspace(0.0, 1.0, n + 1)[:, None]
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / (n * dt_s)
    return p0 + s * (p1 - p0), ds * (p1 - p0)


def plan(
    plate: Plate,
    strokes: list[Stroke],
    model: StrokeModel,
    start_m: np.ndarray,
    turn_rad: float,
    params: TransitionParams,
    dt_s: float,
) -> Trajectory:
    """The whole layup (module doc) from the tool position `start_m`."""
    P, V, S = [], [], []

    def transition(p0: np.ndarray, p1: np.ndarray, extra_s: float = 0.0) -> float:
        T = max(params.min_duration_s, 1.875 * np.linalg.norm(p1 - p0) / params.speed_m_s, extra_s)
        p, v = minimum_jerk(p0, p1, T, dt_s)
        P.append(p[1:])
        V.append(v[1:])
        S.append(np.full(len(p) - 1, -1))
        return T

    here = np.asarray(start_m, dtype=float)
    P.append(here[None, :])
    V.append(np.zeros((1, 3)))
    S.append(np.array([-1]))
    turn_s = 0.0
    for k, stroke in enumerate(strokes):
        roll = model.rollout(stroke, dt_s)
        p = plate.to_base(roll.uvw_m)
        v = roll.velocity_m_s @ plate.rotation.T
        t = transition(here, p[0], 1.875 * turn_rad / params.angular_speed_rad_s if k == 0 else 0.0)
        turn_s = t if k == 0 else turn_s
        P.append(p[1:])
        V.append(v[1:])
        S.append(np.full(len(p) - 1, k))
        here = p[-1]
    transition(here, here + params.lift_m * plate.rotation[:, 2])
    pos = np.concatenate(P)
    return Trajectory(np.arange(len(pos)) * dt_s, pos, np.concatenate(V), np.concatenate(S), turn_s)
