"""The minimum-jerk time scaling (Flash and Hogan 1985), shared by the skills that start or blend a
motion: s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1], with zero velocity and acceleration at both
ends."""

from __future__ import annotations

import numpy as np


def minimum_jerk(tau):
    """s(tau) and its first two derivatives w.r.t. tau, tau clipped to [0, 1] (floats or arrays)."""
    # a skill calls this with one float every tick, where np.clip costs more than the polynomial
    t = min(max(float(tau), 0.0), 1.0) if isinstance(tau, float | int) else np.clip(tau, 0.0, 1.0)
    s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
    ds = 30.0 * t * t * (1.0 - t) * (1.0 - t)
    dds = 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t)
    return s, ds, dds
