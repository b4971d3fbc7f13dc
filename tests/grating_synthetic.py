"""Test double: synthetic whole-task grating demonstrations with a known segmentation (pure numpy).

Reach the grater's top from a varied start (minimum jerk), five passes pressing along the grater's
normal with a varying force while moving along its length, carry the remains to the bowl. The
grater frame is yawed and tilted per layout, so its normal is not the base z axis. The held length
(tool height above the grater while in contact) varies between demonstrations, as the vegetables do.
"""

from __future__ import annotations

import numpy as np

from skills.learning.demonstration import Demonstration, Frame

RATE_HZ = 100.0
TOP_X, BOTTOM_X = -0.06, 0.06
"""Pass start and end along the grater's x (m, grater frame)."""


def _rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


LAYOUTS = (  # grater (x, y, z, yaw, tilt), bowl (x, y, yaw): three placements far apart
    ((0.45, -0.30, 0.08, 0.6, -0.3), (0.30, 0.35, 0.5)),
    ((0.62, 0.00, 0.10, -0.4, -0.25), (0.55, 0.40, 2.0)),
    ((0.50, 0.25, 0.06, 1.2, -0.35), (0.35, -0.35, -1.5)),
)


def layout(k: int) -> dict[str, Frame]:
    """Grater and bowl frames of object layout k (different positions and orientations)."""
    (gx, gy, gz, yaw, tilt), (bx, by, byaw) = LAYOUTS[k % len(LAYOUTS)]
    return {"grater": Frame(_rot_z(yaw) @ _rot_y(tilt), np.array([gx, gy, gz])),
            "bowl": Frame(_rot_z(byaw), np.array([bx, by, 0.08]))}


def _min_jerk(p0, p1, n):
    s = np.linspace(0.0, 1.0, n)[:, None]
    s = 10 * s**3 - 15 * s**4 + 6 * s**5
    return p0 + s * (p1 - p0)


def demonstration(seed: int, layout_index: int, *, paused: bool = False, passes: int = 5,
                  obj: str = "carrot") -> Demonstration:
    """One whole-task demonstration (x, q, F in the base frame; frames grater and bowl)."""
    rng = np.random.default_rng(seed)
    frames = layout(layout_index)
    Rg, dg = frames["grater"].rotation, frames["grater"].translation
    Rb, db = frames["bowl"].rotation, frames["bowl"].translation
    held = rng.uniform(0.06, 0.16)  # tool height above the blades while in contact
    start = np.array([rng.uniform(0.3, 0.45), rng.uniform(-0.3, 0.3), rng.uniform(0.35, 0.5)])
    top = np.array([TOP_X, 0.0, held + 0.01])  # grater frame, just above the blades

    x_g, f_g = [], []  # grater-frame position and force (None: base-frame segment)
    n_reach = int(RATE_HZ * rng.uniform(3.0, 5.0))
    start_g = (start - dg) @ Rg
    via = start_g + 0.5 * (top - start_g) + np.array([0.0, rng.uniform(-0.05, 0.05), 0.05])
    path = np.vstack([_min_jerk(start_g, via, n_reach // 2), _min_jerk(via, top, n_reach - n_reach // 2)])
    if paused:
        stop = len(path) // 2
        hold = np.repeat(path[stop:stop + 1], int(RATE_HZ * 2.5), axis=0)
        path = np.vstack([path[:stop], hold, path[stop:]])
    x_g.append(path)
    f_g.append(np.zeros_like(path))
    reach_end = len(path)
    z = held
    force_scale = rng.uniform(0.8, 1.2)
    for _ in range(passes):
        n_press = int(RATE_HZ * rng.uniform(0.3, 0.5))
        press = _min_jerk(x_g[-1][-1], np.array([TOP_X, 0.0, z]), n_press)
        fn_press = np.linspace(0.0, 1.0, n_press) * 12.0 * force_scale
        n_stroke = int(RATE_HZ * rng.uniform(1.2, 1.8))
        stroke = _min_jerk(np.array([TOP_X, 0.0, z]), np.array([BOTTOM_X, 0.0, z - 0.002]), n_stroke)
        u = np.linspace(0.0, 1.0, n_stroke)
        fn_stroke = force_scale * (12.0 + 4.0 * np.sin(np.pi * u)) + rng.normal(0, 0.5, n_stroke)
        z -= 0.002
        n_lift = int(RATE_HZ * rng.uniform(0.3, 0.5))
        lift = _min_jerk(stroke[-1], stroke[-1] + np.array([0.0, 0.0, 0.015]), n_lift)
        fn_lift = np.linspace(1.0, 0.0, n_lift) * fn_stroke[-1]
        n_back = int(RATE_HZ * rng.uniform(0.7, 1.0))
        back = _min_jerk(lift[-1], np.array([TOP_X, 0.0, z + 0.015]), n_back)
        for seg, fn, friction in ((press, fn_press, 0.0), (stroke, fn_stroke, -0.4),
                                  (lift, fn_lift, -0.4), (back, np.zeros(n_back), 0.0)):
            x_g.append(seg)
            f_g.append(np.column_stack([friction * fn, np.zeros(len(fn)), fn]))
    x_all = np.vstack(x_g) @ Rg.T + dg
    grating_end = len(x_all)
    F_all = np.vstack(f_g) @ Rg.T
    n_bowl = int(RATE_HZ * rng.uniform(2.0, 3.0))
    bowl = db + Rb @ np.array([0.0, 0.0, 0.12])
    x_all = np.vstack([x_all, _min_jerk(x_all[-1], bowl, n_bowl), np.repeat(bowl[None], 50, axis=0)])
    F_all = np.vstack([F_all, np.zeros((n_bowl + 50, 3))])
    F_all = F_all + rng.normal(0.0, 0.2, F_all.shape)
    x_all = x_all + rng.normal(0.0, 2e-4, x_all.shape)
    n = len(x_all)
    q = np.tile([0.0, 1.0, 0.0, 0.0], (n, 1))
    meta = {"task": "grating", "object": obj, "source": "synthetic", "seed": seed, "layout": layout_index,
            "passes": passes, "paused": paused, "vegetable_length_m": float(held),
            "phase_starts": [0, reach_end, grating_end]}
    return Demonstration(t=np.arange(n) / RATE_HZ, x=x_all, q=q, F=F_all, frames=frames, meta=meta)


def demonstrations(n_per_layout: int = 2, layouts: int = 3, paused: bool = True) -> list[Demonstration]:
    """Regular demonstrations (n_per_layout per layout and vegetable) plus one paused one."""
    demos = []
    seed = 0
    for obj in ("carrot", "cucumber", "zucchini"):
        for k in range(layouts):
            for _ in range(n_per_layout):
                demos.append(demonstration(seed, k, obj=obj))
                seed += 1
    if paused:
        demos.append(demonstration(999, 1, paused=True))
    return demos
