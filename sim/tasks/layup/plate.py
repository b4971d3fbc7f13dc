"""The plate object: a rigid mould given by the run's four vertices, with the ply on it.

Scene entry: `{type: plate, name: plate, key: plate}`; the vertices come from the run's object file
(`blackboard: {plate: {vertices_m: [[x, y, z] x 4]}}`), so any plate an object file describes is
built (a session opened without a run's blackboard gets `default_vertices_m`, the small plate).
The mould is a box whose top face is the vertices' best-fit plane, covering their bounding
rectangle plus `margin_m`, on a pedestal standing on the table. MuJoCo resolves the roller-mould
contact (normal force, friction, the wheel spinning); a step hook turns the normal force into the
ply's contact patch and pressure (`sim.tasks.layup.ply`) and consolidates or damages the cells under
it. Ground truth (`metrics.task`; the cell grid and the contact log go to the run folder's
task_arrays.npz): coverage, damaged_fraction, contact_force_mean_N, and while the roller touches
the ply tracking_max_m / orientation_max_rad (tool pose against the controller's desired pose),
rolling_fraction (share of the rolling without slip, sampled every 10th step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim.objects import BuildContext, add_box, register_object
from sim.tasks.layup.geometry import PlateGeometry
from sim.tasks.layup.ply import PlyGrid, PlyParams, contact_patch
from skills.control.robot import get_tool

CONTACT_MIN_N = 1.0
"""Normal force above which the roller counts as pressing the ply (stroke in progress)."""


@dataclass(frozen=True)
class PlateParams:
    name: str = "plate"
    key: str = "plate"
    """Blackboard key of the run's object file holding `vertices_m`."""
    thickness_m: float = 0.02
    margin_m: float = 0.03
    pedestal_m: float = 0.08
    friction: float = 0.6
    ply_thickness_m: float = PlyParams.thickness_m
    compaction_modulus_Pa: float = PlyParams.compaction_modulus_Pa
    pressure_min_Pa: float = PlyParams.pressure_min_Pa
    pressure_max_Pa: float = PlyParams.pressure_max_Pa
    cell_m: float = PlyParams.cell_m
    default_vertices_m: tuple[tuple[float, float, float], ...] = (
        (0.38, -0.12, 0.30), (0.38, 0.06, 0.30), (0.54, 0.06, 0.30), (0.54, -0.12, 0.30))
    """The plate of a session opened without a run (no blackboard: scene tests, a bare viewer)."""


def plate_vertices(ctx: BuildContext, p: PlateParams) -> np.ndarray:
    """The run's plate (object file), or `default_vertices_m` for a session opened without one."""
    if ctx.object_values is None:
        return np.asarray(p.default_vertices_m, dtype=float)
    entry = ctx.object_values.get(p.key)
    if not isinstance(entry, dict) or "vertices_m" not in entry:
        raise ValueError(
            f"object {p.name!r} needs the plate's four vertices: run with --object NAME whose "
            f"object file sets blackboard: {{{p.key}: {{vertices_m: [[x, y, z], ...]}}}} "
            f"(e.g. --object big_plate)"
        )
    return np.asarray(entry["vertices_m"], dtype=float)


@register_object("plate", PlateParams)
def build_plate(ctx: BuildContext, p: PlateParams) -> None:
    geo = PlateGeometry.from_vertices(plate_vertices(ctx, p), where=f"object {p.name!r}")
    lo, hi = geo.outline_uv_m.min(axis=0) - p.margin_m, geo.outline_uv_m.max(axis=0) + p.margin_m
    centre_uv = 0.5 * (lo + hi)
    centre = geo.origin_m + geo.rotation @ np.array([centre_uv[0], centre_uv[1], -0.5 * p.thickness_m])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, geo.rotation.flatten())
    body = ctx.world.add_body(name=p.name, pos=centre.tolist(), quat=quat.tolist())
    add_box(
        body,
        p.name,
        [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * p.thickness_m],
        (0, 0, 0),
        (0.75, 0.75, 0.78, 1.0),
        friction=(p.friction, 0.005, 0.0001),
    )
    bottom = float(centre[2]) - 0.5 * p.thickness_m - 0.01
    if bottom > 0.0:
        ctx.world.add_geom(
            name=f"{p.name}_pedestal",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[float(centre[0]), float(centre[1]), 0.5 * bottom],
            size=[0.5 * p.pedestal_m, 0.5 * p.pedestal_m, 0.5 * bottom],
            rgba=[0.4, 0.4, 0.45, 1.0],
            contype=0,
            conaffinity=0,
        )
    ply = PlyParams(
        p.ply_thickness_m, p.compaction_modulus_Pa, p.pressure_min_Pa, p.pressure_max_Pa, p.cell_m
    )
    # the ply itself, drawn on the mould (visual only)
    body.add_geom(
        name=f"{p.name}_ply",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=[0, 0, 0.5 * p.thickness_m],
        size=[
            0.5 * (hi[0] - lo[0]) - p.margin_m + 1e-3,
            0.5 * (hi[1] - lo[1]) - p.margin_m + 1e-3,
            0.5 * p.ply_thickness_m,
        ],
        rgba=[0.1, 0.1, 0.12, 1.0],
        contype=0,
        conaffinity=0,
    )
    ctx.info[f"{p.name}.geometry"] = geo
    state: dict[str, Any] = {}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData) -> PlyContact:
        state["hook"] = PlyContact(model, data, p.name, geo, PlyGrid(geo.outline_uv_m, ply))
        return state["hook"]

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(lambda model, data: lambda model, data: state["hook"].report())


class PlyContact:
    """Step hook: the ply's response to the roller, and the stroke tracking record (module doc)."""

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, plate: str, geo: PlateGeometry, grid: PlyGrid
    ) -> None:
        wheel = get_tool("roller").wheel
        self.model, self.data, self.geo, self.grid = model, data, geo, grid
        self.plate_geom = model.geom(plate).id
        self.wheel_geom = model.geom(wheel.name).id if wheel.name in _geom_names(model) else -1
        self.wheel_body = model.body(wheel.name).id if self.wheel_geom >= 0 else -1
        self.axle_dof = (
            int(model.jnt_dofadr[model.joint(f"{wheel.name}_axle").id]) if self.wheel_geom >= 0 else -1
        )
        self.radius_m, self.width_m = wheel.radius_m, wheel.width_m
        self.tool_body = model.body("tool").id
        self.tcp_site = model.site("tcp").id
        self._f6 = np.zeros(6)
        self.controller: Any = None
        self.force_sum_N = 0.0
        self.contact_steps = 0
        self.rolling_steps = 0
        self.moving_steps = 0
        self.tracking_max_m = 0.0
        self.orientation_max_rad = 0.0
        self.pressure_max_Pa = 0.0
        self.log: list[tuple[float, ...]] = []
        """Per step in contact: t, tcp xyz, desired xyz, orientation error (3), normal force, pressure."""
        self._last_press: tuple[np.ndarray, int] | None = None
        self._roll_phase = 0
        self._vel = np.zeros(6)
        self._quat = np.zeros(4)

    def bind_robot(self, robot: Any) -> None:
        """The backend hosting the controller (its desired pose is what tracking is measured against)."""
        self.controller = robot.controller

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.wheel_geom < 0 or data.ncon == 0:
            return
        con = data.contact
        pg, wg = self.plate_geom, self.wheel_geom
        normal, wx, wy, wz = 0.0, 0.0, 0.0, 0.0
        f6 = self._f6
        for i, (a, b) in enumerate(zip(con.geom1.tolist(), con.geom2.tolist(), strict=True)):
            if (a == pg and b == wg) or (a == wg and b == pg):
                mujoco.mj_contactForce(model, data, i, f6)
                f = float(f6[0])
                px, py, pz = con.pos[i].tolist()
                normal += f
                wx, wy, wz = wx + f * px, wy + f * py, wz + f * pz
        if normal < CONTACT_MIN_N:
            return
        self.force_sum_N += normal
        self.contact_steps += 1
        a, pressure = contact_patch(normal, self.radius_m, self.width_m, self.grid.params)
        self.pressure_max_Pa = max(self.pressure_max_Pa, pressure)
        centre = self.geo.to_plate(np.array([wx, wy, wz]) / normal)[:2]
        band = self.grid.band(pressure)
        last = self._last_press
        # the patch moves about 0.1 mm per step: press again once it has moved a quarter cell, or
        # at once when the pressure leaves its band (so a damaging step is never skipped)
        if last is None or band != last[1] or abs(centre - last[0]).max() > 0.25 * self.grid.params.cell_m:
            R_tool = data.xmat[self.tool_body].reshape(3, 3)
            roll = (R_tool[:, 0] @ self.geo.rotation)[:2]
            axle = (R_tool[:, 1] @ self.geo.rotation)[:2]
            # the patch swept the gap since the last press in the same band: cover it too
            same = last is not None and band == last[1]
            mid = 0.5 * (centre + last[0]) if same else centre
            half = a + (0.5 * float(np.linalg.norm(centre - last[0])) if same else 0.0)
            self.grid.press(
                mid, roll / np.linalg.norm(roll), axle / np.linalg.norm(axle), half, self.width_m, pressure
            )
            self._last_press = (centre, band)
        self._rolling(data)
        if self.controller is not None:
            self._tracking(data, normal, pressure)

    def _rolling(self, data: mujoco.MjData) -> None:
        """Rolling without slip (checked every 10th step): the rim speed matches the TCP's speed."""
        self._roll_phase = (self._roll_phase + 1) % 10
        if self._roll_phase or self.axle_dof < 0:
            return
        vel = self._vel
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_SITE, self.tcp_site, vel, 0)
        v = float(np.linalg.norm(vel[3:]))
        if v < 0.01:
            return
        self.moving_steps += 1
        if abs(abs(float(data.qvel[self.axle_dof])) * self.radius_m - v) < 0.1 * v:
            self.rolling_steps += 1

    def _tracking(self, data: mujoco.MjData, normal: float, pressure: float) -> None:
        """The tool's pose against the controller's desired pose (Python floats: a few us per step)."""
        (dx, dy, dz), qd = self.controller.smoother.pose_floats
        x, y, z = data.site_xpos[self.tcp_site].tolist()
        q = self._quat
        mujoco.mju_mat2Quat(q, data.site_xmat[self.tcp_site])
        w1, x1, y1, z1 = qd
        w2, x2, y2, z2 = q.tolist()
        # E = q_d * conj(q): the error rotation log(R_d R^T), base frame
        ew = w1 * w2 + x1 * x2 + y1 * y2 + z1 * z2
        ex = -w1 * x2 + x1 * w2 - y1 * z2 + z1 * y2
        ey = -w1 * y2 + x1 * z2 + y1 * w2 - z1 * x2
        ez = -w1 * z2 - x1 * y2 + y1 * x2 + z1 * w2
        if ew < 0.0:
            ew, ex, ey, ez = -ew, -ex, -ey, -ez
        s = math.sqrt(ex * ex + ey * ey + ez * ez)
        angle = 2.0 * math.atan2(s, ew)
        k = angle / s if s > 1e-12 else 2.0
        e_p = math.sqrt((dx - x) ** 2 + (dy - y) ** 2 + (dz - z) ** 2)
        if e_p > self.tracking_max_m:
            self.tracking_max_m = e_p
        if angle > self.orientation_max_rad:
            self.orientation_max_rad = angle
        self.log.append((float(data.time), x, y, z, dx, dy, dz, k * ex, k * ey, k * ez, normal, pressure))

    def report(self) -> dict[str, Any]:
        g = self.grid
        state = np.where(~g.inside, -1, np.where(g.damaged, 2, np.where(g.consolidated, 1, 0)))
        arrays = {
            "ply_state": state.astype(np.int8),  # -1 outside the outline, 0 missed, 1 consolidated, 2 damaged
            "ply_origin_uv_m": g.origin_uv,
            "ply_cell_m": np.array(g.params.cell_m),
            "plate_outline_uv_m": self.geo.outline_uv_m,
            "plate_rotation": self.geo.rotation,
            "plate_origin_m": self.geo.origin_m,
            "contact_log": np.array(self.log).reshape(-1, 12),
        }
        return {
            "arrays": arrays,
            "coverage": g.coverage,
            "damaged_fraction": g.damaged_fraction,
            "cells": int(g.inside.sum()),
            "tracking_max_m": self.tracking_max_m,
            "orientation_max_rad": self.orientation_max_rad,
            "contact_force_mean_N": self.force_sum_N / self.contact_steps if self.contact_steps else 0.0,
            "ply_pressure_max_Pa": self.pressure_max_Pa,
            "rolling_fraction": self.rolling_steps / self.moving_steps if self.moving_steps else 0.0,
            "stroke_time_s": self.contact_steps * float(self.model.opt.timestep),
        }


def _geom_names(model: mujoco.MjModel) -> set[str]:
    return {model.geom(i).name for i in range(model.ngeom)}
