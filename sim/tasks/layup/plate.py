"""The plate object: a rigid mould given by the run's four vertices, with the ply on it.

Scene entry: `{type: plate, name: plate, key: plate}`; the vertices come from the run's object file
(`blackboard: {plate: {vertices_m: [[x, y, z] x 4]}}`), so any plate an object file describes is
built. The mould is a box whose top face is the vertices' best-fit plane, covering their bounding
rectangle plus `margin_m`, on a pedestal standing on the table. MuJoCo resolves the roller-mould
contact (normal force, friction, the wheel spinning); a step hook turns the normal force into the
ply's contact patch and pressure (`sim.tasks.layup.ply`) and consolidates or damages the cells under
it. Ground truth (`metrics.task`): coverage, damaged_fraction, contact_force_mean_N, and while the
roller touches the ply tracking_max_m / orientation_max_rad (tool pose against the controller's
desired pose), rolling_fraction (how much of the rolling was without slip).
"""

from __future__ import annotations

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


def plate_vertices(ctx: BuildContext, p: PlateParams) -> np.ndarray:
    entry = (ctx.object_values or {}).get(p.key)
    if not isinstance(entry, dict) or "vertices_m" not in entry:
        raise ValueError(f"object {p.name!r} needs the plate's four vertices: run with --object NAME whose "
                         f"object file sets blackboard: {{{p.key}: {{vertices_m: [[x, y, z], ...]}}}} "
                         f"(e.g. --object big_plate)")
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
    add_box(body, p.name, [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * p.thickness_m], (0, 0, 0),
            (0.75, 0.75, 0.78, 1.0), friction=(p.friction, 0.005, 0.0001))
    bottom = float(centre[2]) - 0.5 * p.thickness_m - 0.01
    if bottom > 0.0:
        ctx.world.add_geom(name=f"{p.name}_pedestal", type=mujoco.mjtGeom.mjGEOM_BOX,
                           pos=[float(centre[0]), float(centre[1]), 0.5 * bottom],
                           size=[0.5 * p.pedestal_m, 0.5 * p.pedestal_m, 0.5 * bottom],
                           rgba=[0.4, 0.4, 0.45, 1.0], contype=0, conaffinity=0)
    ply = PlyParams(p.ply_thickness_m, p.compaction_modulus_Pa, p.pressure_min_Pa, p.pressure_max_Pa, p.cell_m)
    # the ply itself, drawn on the mould (visual only)
    body.add_geom(name=f"{p.name}_ply", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, 0.5 * p.thickness_m],
                  size=[0.5 * (hi[0] - lo[0]) - p.margin_m + 1e-3, 0.5 * (hi[1] - lo[1]) - p.margin_m + 1e-3,
                        0.5 * p.ply_thickness_m],
                  rgba=[0.1, 0.1, 0.12, 1.0], contype=0, conaffinity=0)
    ctx.info[f"{p.name}.geometry"] = geo
    state: dict[str, Any] = {}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData) -> PlyContact:
        state["hook"] = PlyContact(model, data, p.name, geo, PlyGrid(geo.outline_uv_m, ply))
        return state["hook"]

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(lambda model, data: lambda model, data: state["hook"].report())


class PlyContact:
    """Step hook: the ply's response to the roller, and the stroke tracking record (module doc)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, plate: str, geo: PlateGeometry,
                 grid: PlyGrid) -> None:
        wheel = get_tool("roller").wheel
        self.model, self.data, self.geo, self.grid = model, data, geo, grid
        self.plate_geom = model.geom(plate).id
        self.wheel_geom = model.geom(wheel.name).id if wheel.name in _geom_names(model) else -1
        self.wheel_body = model.body(wheel.name).id if self.wheel_geom >= 0 else -1
        self.axle_dof = int(model.jnt_dofadr[model.joint(f"{wheel.name}_axle").id]) if self.wheel_geom >= 0 else -1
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
        self.keep_log = False

    def bind_robot(self, robot: Any) -> None:
        """The backend hosting the controller (its desired pose is what tracking is measured against)."""
        self.controller = robot.controller

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.wheel_geom < 0 or data.ncon == 0:
            return
        normal, weighted = 0.0, np.zeros(3)
        pg, wg = self.plate_geom, self.wheel_geom
        for i in range(data.ncon):
            con = data.contact[i]
            if {con.geom1, con.geom2} == {pg, wg}:
                mujoco.mj_contactForce(model, data, i, self._f6)
                normal += self._f6[0]
                weighted += self._f6[0] * con.pos
        if normal < CONTACT_MIN_N:
            return
        centre = self.geo.to_plate(weighted / normal)
        R_tool = data.xmat[self.tool_body].reshape(3, 3)
        roll = (R_tool[:, 0] @ self.geo.rotation)[:2]
        axle = (R_tool[:, 1] @ self.geo.rotation)[:2]
        roll /= np.linalg.norm(roll)
        axle /= np.linalg.norm(axle)
        a, pressure = contact_patch(normal, self.radius_m, self.width_m, self.grid.params)
        self.grid.press(centre[:2], roll, axle, a, self.width_m, pressure)
        self.force_sum_N += normal
        self.contact_steps += 1
        self.pressure_max_Pa = max(self.pressure_max_Pa, pressure)
        self._rolling(data, R_tool)
        if self.controller is not None:
            self._tracking(data, normal, pressure)

    def _rolling(self, data: mujoco.MjData, R_tool: np.ndarray) -> None:
        """Rolling without slip: the wheel's rim speed matches the tool's speed along its rolling axis."""
        v = float(R_tool[:, 0] @ self.controller_velocity(data))
        if abs(v) < 0.01:
            return
        self.moving_steps += 1
        spin = float(data.qvel[self.axle_dof]) if self.axle_dof >= 0 else 0.0
        if abs(abs(spin) * self.radius_m - abs(v)) < 0.1 * abs(v):
            self.rolling_steps += 1

    def controller_velocity(self, data: mujoco.MjData) -> np.ndarray:
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_SITE, self.tcp_site, vel, 0)
        return vel[3:]

    def _tracking(self, data: mujoco.MjData, normal: float, pressure: float) -> None:
        c = self.controller
        x = data.site_xpos[self.tcp_site]
        x_d = c.desired_position_m
        R = data.site_xmat[self.tcp_site].reshape(3, 3)
        E = c.desired_rotation @ R.T
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, E.flatten())
        err = np.zeros(3)
        mujoco.mju_quat2Vel(err, quat, 1.0)
        e_p = float(np.linalg.norm(x_d - x))
        e_o = float(np.linalg.norm(err))
        self.tracking_max_m = max(self.tracking_max_m, e_p)
        self.orientation_max_rad = max(self.orientation_max_rad, e_o)
        if self.keep_log:
            self.log.append((float(data.time), *x.tolist(), *x_d.tolist(), *err.tolist(), normal, pressure))

    def report(self) -> dict[str, Any]:
        g = self.grid
        return {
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
