"""The `chop` skill: press the blade straight down through the object, without a slicing motion.

There are no chopping demonstrations, so chop is not learned: the profile is a minimum-jerk descent
from where the tool is to the detected cutting point on the board, at `speed_m_s`, with a constant
stiffness given in the cutting frame (along the edge, across the blade, vertical) and rotated to the
robot frame, R diag(k) R^T. Playback beyond the profile (pressing on), cut-through recognition and
stall detection are those of `skills.cutting.skill`.
"""

from __future__ import annotations

import numpy as np

from skills.base import Param, register_skill
from skills.cutting.profile import CuttingProfile
from skills.cutting.skill import COMMON_PARAMS, CuttingSkill
from skills.motion.minimum_jerk import minimum_jerk


@register_skill
class Chop(CuttingSkill):
    name = "chop"
    style = "chop"
    doc = "Chop: press straight down through the detected object with a constant (cutting-frame) stiffness."
    params = (
        Param("speed_m_s", "float", default=0.02, unit="m/s", min=0.001, max=0.2,
              doc="mean descent speed of the reference"),
        Param("stiffness_N_m", "vec3", default=(800.0, 1500.0, 2500.0), unit="N/m", min=1.0, max=10000.0,
              doc="stiffness along the edge, across the blade and vertically"),
        *COMMON_PARAMS,
    )

    def make_profile(self, start_m: np.ndarray, end_m: np.ndarray, R_cut: np.ndarray) -> CuttingProfile:
        k = np.asarray(self.p.get("stiffness_N_m"), dtype=float).reshape(-1)
        if k.shape != (3,) or not (k > 0).all():
            raise ValueError(f"chop stiffness_N_m must be 3 positive numbers (N/m), got {k.tolist()}")
        # first over the cutting point at the current height, then straight down to the board
        above = np.array([end_m[0], end_m[1], start_m[2]])
        way = [np.asarray(start_m, float), above, np.asarray(end_m, float)]
        speed = float(self.p["speed_m_s"])
        pairs = list(zip(way, way[1:], strict=False))
        durations = [max(0.3, float(np.linalg.norm(b - a)) / speed) for a, b in pairs]
        dt = 0.01
        ts, xs = [], []
        t0 = 0.0
        for (a, b), d in zip(pairs, durations, strict=True):
            tau = np.arange(0.0, d, dt)
            u = tau / d
            s = minimum_jerk(u)[0]
            ts.append(t0 + tau)
            xs.append(a + s[:, None] * (b - a))
            t0 += d
        t = np.concatenate(ts + [[t0]])
        x = np.vstack(xs + [way[-1][None]])
        v = np.gradient(x, t, axis=0)
        v[-1] = 0.0
        K = R_cut @ np.diag(k) @ R_cut.T
        return CuttingProfile(t, x, v, np.repeat(K[None], t.size, axis=0))
