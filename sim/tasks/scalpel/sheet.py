"""The sheet on the table: a box the scalpel does not collide with, a step hook applying the sheet
cutting model (`sim.tasks.scalpel.sheet_model`) to the tool, and the task's ground truth.

Scene entry: `{type: scalpel_sheet, name: sheet, cut_start_xy_m: [0.41, 0.0], cut_length_m: 0.08}`;
the material is the run object (`--object cork|pvc|penoplex`, default cork).

Ground truth (`metrics.task`, for reports only): material, target_depth_m, cut_depth_m (median
groove depth over the intended cut, 5 mm in from either end), cut_depth_max_m, cut_length_m (extent
of the groove deeper than 0.1 mm), depth_reached (cut_depth_m >= 90 % of the target), force_rmse_N
(RMS of |F_contact - F_d| over the samples that had a desired force, i.e. while the cut skill ran),
and, under the qp law, tank_energy_min_J, tank_drawn_J (energy the stiffness increases drew),
tank_overdrawn_J (the most the tank fell below epsilon: energy injected beyond the tank, 0 while its
floor holds) and tank_held_s (time in which the tank held the stiffness back).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim.objects import BuildContext, add_box, register_object
from sim.tasks.scalpel.materials import MATERIALS, sheet_material
from sim.tasks.scalpel.sheet_model import SheetCut

DEPTH_REACHED_FRACTION = 0.9


@dataclass(frozen=True)
class SheetParams:
    name: str = "sheet"
    cut_start_xy_m: tuple[float, float] = (0.41, 0.0)
    cut_length_m: float = 0.08
    margin_m: tuple[float, float] = (0.03, 0.05)
    width_m: float = 0.12
    table_top_z_m: float = 0.0
    material: str | None = None
    """None: the run object."""


def _run_objects(p: SheetParams) -> tuple[str, ...] | None:
    return tuple(MATERIALS) if p.material is None else (p.material,)


class SheetHook:
    """Per physics step: edge pose and velocity from the tcp site, the sheet model's force on the tool."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, cut: SheetCut) -> None:
        self.cut = cut
        self._body = model.body("tool").id
        self._site = model.site("tcp").id
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        angle = cut.edge.edge_angle_rad
        self._edge_tool = np.array([math.cos(angle), 0.0, -math.sin(angle)])  # tool z points down
        self._applied = np.zeros(6)
        self.force_max_N = 0.0

    @property
    def force_world_N(self) -> np.ndarray:
        return self._applied[:3].copy()

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        p = d.site_xpos[self._site]
        wrench = np.zeros(6)
        if p[2] < self.cut.surface_z_m + 0.03:
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            p = d.site_xpos[self._site].copy()
            R = d.site_xmat[self._site].reshape(3, 3)
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self._site)
            v = self._jacp @ d.qvel
            force = self.cut.step(p, R @ self._edge_tool, v)
            if force.any():
                r = p - d.xipos[self._body]
                wrench[:3], wrench[3:] = force, np.cross(r, force)
                self.force_max_N = max(self.force_max_N, float(np.linalg.norm(force)))
        d.xfrc_applied[self._body] += wrench - self._applied
        self._applied = wrench


class SheetTruth:
    """The task's ground truth (module doc); reads the run's timeseries for the force RMSE."""

    needs_timeseries = True

    def __init__(self, hook: SheetHook, cut_start_x_m: float, cut_length_m: float) -> None:
        self.hook = hook
        self.x0, self.length = cut_start_x_m, cut_length_m

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 ts: dict[str, np.ndarray]) -> dict[str, Any]:
        cut = self.hook.cut
        x, g = cut.cut_profile()
        inner = (x >= self.x0 + 0.005) & (x <= self.x0 + self.length - 0.005)
        depth = float(np.median(g[inner])) if inner.any() else 0.0
        grooved = x[g > 1e-4]
        target = cut.material.target_depth_m
        truth: dict[str, Any] = {
            "material": cut.material.name,
            "target_depth_m": target,
            "cut_depth_m": depth,
            "cut_depth_max_m": float(g.max()),
            "cut_length_m": float(grooved.max() - grooved.min()) if grooved.size else 0.0,
            "depth_reached": bool(depth >= DEPTH_REACHED_FRACTION * target),
            "sheet_force_max_N": self.hook.force_max_N,
            "force_rmse_N": None,
        }
        F_d = ts.get("F_d")
        if F_d is not None and len(F_d):
            given = np.isfinite(F_d).all(axis=1)
            if given.any():
                err = ts["F_contact"][given] - F_d[given]
                truth["force_rmse_N"] = float(np.sqrt(np.mean(np.sum(err * err, axis=1))))
        if "tank_energy_J" in ts and len(ts["tank_energy_J"]):
            truth["tank_energy_min_J"] = float(np.min(ts["tank_energy_J"]))
            truth["tank_drawn_J"] = float(ts["tank_drawn_J"][-1])
            truth["tank_overdrawn_J"] = float(ts["tank_overdrawn_J"][-1])
            truth["tank_held_s"] = float(ts["tank_held_s"][-1])
        return truth


@register_object("scalpel_sheet", SheetParams, _run_objects)
def build_sheet(ctx: BuildContext, p: SheetParams) -> None:
    mat = sheet_material(p.material or ctx.object_name or "cork")
    x_min = p.cut_start_xy_m[0] - p.margin_m[0]
    x_max = p.cut_start_xy_m[0] + p.cut_length_m + p.margin_m[1]
    half = np.array([(x_max - x_min) / 2.0, p.width_m / 2.0, mat.thickness_m / 2.0])
    centre = (0.5 * (x_min + x_max), p.cut_start_xy_m[1], p.table_top_z_m + mat.thickness_m / 2.0)
    geom = add_box(ctx.world, p.name, half, centre, mat.colour_rgba)
    geom.contype = 2  # collides with the table, not with the tool (the cutting model supplies those forces)
    geom.conaffinity = 2
    surface = p.table_top_z_m + mat.thickness_m
    holder: dict[str, SheetHook] = {}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData) -> SheetHook:
        holder["hook"] = hook = SheetHook(model, data, SheetCut(mat, x_min, x_max, surface))
        ctx.info["scalpel.hook"] = hook
        return hook

    def truth_factory(model: mujoco.MjModel, data: mujoco.MjData) -> SheetTruth:
        return SheetTruth(holder["hook"], p.cut_start_xy_m[0], p.cut_length_m)

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(truth_factory)
    ctx.info["scalpel.surface_z_m"] = surface
