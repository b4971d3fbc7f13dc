"""The stroke model's training: a demonstration in plate coordinates, cut to the stroke, fitted by a DMP.

The plate frame comes from the demonstration's own record of the plate (`meta.object_values.plate`,
its four vertices); the stroke is cut from the last rest at hover height before the roller first
pressed the plate (commanded pose below the surface and estimated external force along the normal
above `contact_N`) to the first rest at
hover height after it last did. The DMP has paper 001's Table 1 parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.layup.plate import Plate
from skills.learning.demonstration import Demonstration
from skills.learning.dmp import DMP, DMPParams


@dataclass(frozen=True)
class StrokeCut:
    contact_N: float = 2.0
    rest_speed_m_s: float = 1e-4


def plate_of(demo: Demonstration, where: str) -> Plate:
    record = ((demo.meta.get("object_values") or {}).get("plate")) or {}
    if "vertices_m" not in record:
        raise ValueError(
            f"{where}: the demonstration does not record the plate's vertices "
            "(meta.object_values.plate.vertices_m); record it with hybridtree teleop --object PLATE"
        )
    return Plate.from_vertices(record["vertices_m"], where)


def stroke_samples(
    demo: Demonstration, where: str, cut: StrokeCut = StrokeCut()
) -> tuple[np.ndarray, np.ndarray]:
    """(t from 0, (u, v, w) of the commanded pose) over the demonstrated stroke."""
    plate = plate_of(demo, where)
    uvw = plate.to_plate(demo.x)
    if demo.F is None:
        raise ValueError(f"{where}: the demonstration has no force F to find the contact in")
    normal_force = demo.F @ plate.rotation[:, 2]
    touching = np.flatnonzero((normal_force > cut.contact_N) & (uvw[:, 2] < 0.0))  # pressing the plate
    if touching.size == 0:
        raise ValueError(
            f"{where}: the roller never pressed the plate (normal force above {cut.contact_N} N)"
        )
    speed = np.r_[0.0, np.linalg.norm(np.diff(uvw, axis=0), axis=1) / np.diff(demo.t)]
    rest = speed < cut.rest_speed_m_s
    before = np.flatnonzero(rest[: touching[0]])
    after = np.flatnonzero(rest[touching[-1] :])
    if before.size == 0 or after.size == 0:
        raise ValueError(f"{where}: the stroke must start and end at rest (hover before and after pressing)")
    # the rest just before the descent, and the first rest after the lift that is as high again
    i0 = int(before[-1])
    hover = uvw[i0, 2]
    high = np.flatnonzero(rest[touching[-1] :] & (uvw[touching[-1] :, 2] >= hover - 1e-4))
    i1 = int(touching[-1] + (high[0] if high.size else after[0]))
    return demo.t[i0 : i1 + 1] - demo.t[i0], uvw[i0 : i1 + 1]


def fit_stroke(
    demos: list[Demonstration], names: list[str], params: DMPParams | None = None
) -> tuple[DMP, float]:
    """The stroke DMP and the RMS distance (m) of its rollout to the first demonstration."""
    samples = [stroke_samples(d, n) for d, n in zip(demos, names, strict=True)]
    dmp = DMP.fit(samples if len(samples) > 1 else samples[0], params or DMPParams())
    t, y = samples[0]
    _, y_hat, _ = dmp.rollout(y0=y[0], goal=y[-1], duration_s=float(t[-1]), dt_s=float(np.median(np.diff(t))))
    n = min(len(y), len(y_hat))
    return dmp, float(np.sqrt(np.mean(np.sum((y_hat[:n] - y[:n]) ** 2, axis=1))))
