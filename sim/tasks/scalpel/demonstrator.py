"""Synthetic teleoperated demonstrations of straight scalpel cuts, one set per sheet material.

An operator drives a tool of mass `tool_mass_kg` through a Cartesian impedance of stiffness K_demo
(isotropic, critically damped; drawn per demonstration in [1500, 2500] N/m, a typical teleoperation
setting) on the same sheet model the simulator uses (`sim.tasks.scalpel.sheet_model`). The operator
commands x_c(t): rest on the surface at the entry point, sink to the target depth (minimum jerk),
draw the blade along +x over the cut length, lift out. Watching the cut, the operator deepens the
command by the sag the impedance shows, F_z / K_demo (low-passed with 0.3 s), so that the blade
reaches the target depth. Per demonstration: speed, K_demo, timing and the material's toughness
(+-10 %) vary, and the force reading has 0.2 N of noise.

Recorded per demonstration (`.npz`): t, x (actual tool position), x_d (the commanded position),
v_d (its velocity), F (the external force on the tool, sensor convention), and JSON metadata with
the material and K_demo. Positions are relative to the entry point on the sheet surface.

    python -m sim.tasks.scalpel.demonstrator --out skills/scalpel/demonstrations
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sim.tasks.scalpel.materials import MATERIALS, SheetMaterial
from sim.tasks.scalpel.sheet_model import SheetCut

SPEED_M_S = {"cork": 0.012, "pvc": 0.008, "penoplex": 0.02}
"""The operators' drawing speed per material (slower on harder sheets)."""


@dataclass(frozen=True)
class DemoPlan:
    cut_length_m: float = 0.08
    rest_s: float = 0.3
    sink_s: float = 1.0
    lift_s: float = 0.6
    lift_m: float = 0.01
    tool_mass_kg: float = 2.5
    dt_s: float = 0.001


def _min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def demonstrate(material: SheetMaterial, rng: np.random.Generator, plan: DemoPlan = DemoPlan()) -> dict:
    """One demonstration on `material` (see module doc)."""
    mat = replace(material, cutting_toughness_J_m2=material.cutting_toughness_J_m2 * rng.uniform(0.9, 1.1))
    K = rng.uniform(1500.0, 2500.0)
    m = plan.tool_mass_kg
    D = 2.0 * math.sqrt(K * m)
    speed = SPEED_M_S[mat.name] * rng.uniform(0.9, 1.1)
    rest, sink = plan.rest_s * rng.uniform(0.8, 1.2), plan.sink_s * rng.uniform(0.9, 1.1)
    draw = plan.cut_length_m / speed
    total = rest + sink + draw + plan.lift_s
    n = int(round(total / plan.dt_s))
    sheet = SheetCut(mat, x_min_m=-0.02, x_max_m=plan.cut_length_m + 0.04, surface_z_m=0.0)
    edge = np.array([math.cos(sheet.edge.edge_angle_rad), 0.0, math.sin(sheet.edge.edge_angle_rad)])
    x = np.zeros(3)
    v = np.zeros(3)
    sag = 0.0
    out = {k: np.zeros((n, 3)) for k in ("x", "x_d", "v_d", "F")}
    t = np.arange(n) * plan.dt_s
    target = mat.target_depth_m
    alpha = plan.dt_s / 0.3
    x_prev_cmd = np.zeros(3)
    for i in range(n):
        ti = t[i]
        sink_s = _min_jerk((ti - rest) / sink)
        draw_s = np.clip((ti - rest - sink) / draw, 0.0, 1.0)
        lift_s = _min_jerk((ti - rest - sink - draw) / plan.lift_s)
        depth_cmd = (target + sag) * sink_s * (1.0 - lift_s)
        x_cmd = np.array([plan.cut_length_m * draw_s, 0.0, -depth_cmd + plan.lift_m * lift_s])
        x_cmd[1] += 1e-4 * math.sin(7.0 * ti)  # slight lateral tremor
        v_cmd = (x_cmd - x_prev_cmd) / plan.dt_s if i else np.zeros(3)
        x_prev_cmd = x_cmd
        F_env = sheet.step(x, edge, v)
        F_imp = K * (x_cmd - x) + D * (v_cmd - v)
        v = v + plan.dt_s * (F_imp + F_env) / m
        x = x + plan.dt_s * v
        sag += alpha * (max(F_env[2], 0.0) / K * (1.0 - lift_s) - sag)
        out["x"][i], out["x_d"][i], out["v_d"][i] = x, x_cmd, v_cmd
        out["F"][i] = F_env + rng.normal(0.0, 0.2, 3)
    depth = sheet.groove_m[(sheet.cell_x() > 0.01) & (sheet.cell_x() < plan.cut_length_m - 0.01)]
    meta = {"task": "scalpel", "object": mat.name, "source": "sim.tasks.scalpel.demonstrator",
            "stiffness_N_m": round(float(K), 1), "speed_m_s": round(float(speed), 4),
            "cut_depth_m": round(float(np.median(depth)), 5), "target_depth_m": target}
    return {"t": t, **out, "meta": meta}


def write_demonstrations(out_dir: Path, per_material: int = 5, seed: int = 0) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths = []
    for name, mat in MATERIALS.items():
        for k in range(per_material):
            demo = demonstrate(mat, rng)
            path = out_dir / f"{name}_{k}.npz"
            every = 10  # stored at 100 Hz
            np.savez_compressed(path, **{key: demo[key][::every] for key in ("t", "x", "x_d", "v_d", "F")},
                                meta=json.dumps(demo["meta"]))
            paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="write the scalpel task's synthetic demonstrations")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--per-material", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for path in write_demonstrations(Path(args.out), args.per_material, args.seed):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
