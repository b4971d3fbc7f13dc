"""Reference cuts: the cutting model driven at constant feed (and slice) speed through each vegetable.

    python -m sim.tasks.cutting.reference

prints, per vegetable and slice/push ratio xi, the peak and mean force against the feed, the
fracture energy (toughness x cut area), the part of it from the last ligaments torn on reaching the
bottom, and the work done by the fracture forces (push + slice) and by friction. The work of the
fracture forces equals the fracture energy less the torn part, up to the elastic energy left in the
foundation: a numerical check of the Atkins relation P v_n + S v_t = G_c w v_n.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

from sim.tasks.cutting.materials import Material, material, material_names
from sim.tasks.cutting.model import CuttingModel

EDGE_ACROSS = np.column_stack([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""Edge along the object's y axis, spine up: a blade cutting straight across the object."""


@dataclass(frozen=True)
class ReferenceCut:
    material: str
    slice_ratio: float
    cut_through: bool
    force_peak_N: float
    """Peak force against the feed (push + friction)."""
    force_mean_N: float
    """Mean force against the feed while in contact."""
    fracture_energy_J: float
    torn_energy_J: float
    """Part of the fracture energy from the last ligaments, torn without work."""
    fracture_work_J: float
    friction_work_J: float
    duration_s: float


def reference_cut(
    mat: Material,
    *,
    slice_ratio: float = 0.0,
    feed_m_s: float = 0.01,
    stroke_m: float = 0.04,
    x_m: float = 0.0,
    dt_s: float = 1e-3,
) -> ReferenceCut:
    """Cut `mat` at axial position x_m from above its top to below its bottom at constant feed speed.

    With slice_ratio > 0 the edge also moves along itself at slice_ratio * feed_m_s, back and forth
    over `stroke_m` (the reversals are instantaneous, so |xi| is constant).
    """
    model = CuttingModel(mat)
    section = mat.shape.section(x_m)
    if section is None:
        raise ValueError(f"x_m = {x_m} m is outside the {mat.name}")
    slice_m_s = slice_ratio * feed_m_s
    z, y, direction = section.z_top_m + 0.002, 0.0, 1.0
    fz, work, friction = [], 0.0, 0.0
    steps = 0
    while z > section.z_bottom_m - 0.002:
        if abs(y) >= stroke_m / 2.0 and y * direction > 0.0:
            direction = -direction  # back-and-forth strokes keep the edge over the section
        v = np.array([0.0, direction * slice_m_s, -feed_m_s])
        r = model.step([x_m, y, z], EDGE_ACROSS, v, np.zeros(3), dt_s)
        if r.in_contact:
            fz.append(r.force_N[2])
        work += (r.push_N * feed_m_s + r.slice_N * slice_m_s) * dt_s
        friction += r.friction_power_W * dt_s
        z -= feed_m_s * dt_s
        y += direction * slice_m_s * dt_s
        steps += 1
    fz = np.array(fz) if fz else np.zeros(1)
    return ReferenceCut(mat.name, slice_ratio, model.cut_through, float(fz.max()), float(fz.mean()),
                        model.fracture_energy_J, model.torn_energy_J, work, friction, steps * dt_s)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sim.tasks.cutting.reference",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--xi", default="0,1,3", help="comma-separated slice/push ratios (default 0,1,3)")
    parser.add_argument("--feed", type=float, default=0.01, help="feed speed in m/s (default 0.01)")
    parser.add_argument("--stroke", type=float, default=0.04, help="stroke length in m (default 0.04)")
    args = parser.parse_args(argv)
    ratios = [float(v) for v in args.xi.split(",")]
    print(f"{'material':10s} {'xi':>4s} {'through':>7s} {'F_peak_N':>9s} {'F_mean_N':>9s} {'E_frac_J':>9s} "
          f"{'E_torn_J':>9s} {'W_frac_J':>9s} {'W/(E-Et)':>9s} {'W_fric_J':>9s}")
    for name in material_names():
        for xi in ratios:
            c = reference_cut(material(name), slice_ratio=xi, feed_m_s=args.feed, stroke_m=args.stroke)
            ratio = c.fracture_work_J / (c.fracture_energy_J - c.torn_energy_J)
            print(f"{name:10s} {xi:4.1f} {str(c.cut_through):>7s} {c.force_peak_N:9.2f} "
                  f"{c.force_mean_N:9.2f} {c.fracture_energy_J:9.4f} {c.torn_energy_J:9.4f} "
                  f"{c.fracture_work_J:9.4f} {ratio:9.3f} {c.friction_work_J:9.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
