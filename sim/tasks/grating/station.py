"""The grating station: a box grater and a bowl on the table, each carrying its ArUco marker, and the
vegetable held by the gripper; the grating contact model as a step hook.

Scene entry `{type: grating_station, name: station}`. The object layout (grater and bowl poses) is
drawn from the run's seed (`grating_layout`); the demonstrations used layouts 0..2. The vegetable
(its material and length) comes from the run's object file (`blackboard: {grating_vegetable:
{material, length_m, diameter_m}}`), or from the object's name for a session opened without one.

The grater's blade plate is inclined by `incline_rad`, its handle end (with the marker) nearer the
robot and higher, the pass direction (grater x) pointing away from the robot and down the slope.
The vegetable is held along tool z, its end `protrusion_m` beyond the TCP (it shortens as it is
grated); only its end interacts with the grater, through the contact model (`contact.py`): the
drawn vegetable does not collide. Opening the gripper (`open_gripper`) releases the remains: they
fall ballistically from the release pose, and they are in the bowl when their centre of mass crosses
the rim's height inside the rim (less the vegetable's radius) with their lowest point above the
rim or already inside it. Ground truth (`metrics.task`): passes, successful_passes, sp_ratio (0-1),
grated_mass_g, h_ratio, broken, in_bowl, released, stalled_passes, vegetable_length_m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from perception.object_markers import object_marker
from sim.markers import add_marker_plate
from sim.objects import BuildContext, add_box, register_object
from sim.tasks.grating.contact import GraterGeometry, GratingContact
from sim.tasks.grating.materials import material, materials
from skills.control.robot import get_tool

GRAVITY_M_S2 = 9.81
VEGETABLE_RGBA = {"carrot": (0.93, 0.45, 0.1, 1.0), "cucumber": (0.2, 0.45, 0.15, 1.0),
                  "zucchini": (0.3, 0.55, 0.2, 1.0)}
DEFAULT_VEGETABLES = {"carrot": (0.18, 0.022), "cucumber": (0.30, 0.024), "zucchini": (0.22, 0.024)}
"""Length and diameter (m) of a vegetable when the session has no object file."""


@dataclass(frozen=True)
class StationParams:
    name: str = "station"
    key: str = "grating_vegetable"
    """Blackboard key of the run's object file describing the vegetable."""
    incline_rad: float = 0.44
    """Inclination of the blade plate (25 deg)."""
    blade_top_height_m: float = 0.11
    """Height of the grater frame's origin (top of the blade rows) above the table."""
    protrusion_m: float = 0.05
    """How far the vegetable's end sticks out beyond the TCP when grasped."""
    bowl_inner_radius_m: float = 0.10
    bowl_height_m: float = 0.07
    layout_seed_offset: int = 15


@dataclass(frozen=True)
class Layout:
    """Object poses: the grater frame (origin, pass direction yaw) and the bowl's rim centre and yaw."""

    grater_origin_m: np.ndarray
    grater_yaw_rad: float
    bowl_center_m: np.ndarray
    bowl_yaw_rad: float


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def grating_layout(seed: int, p: StationParams | None = None) -> Layout:
    """The object layout of `seed` (grater on the robot's right, bowl on its left, both varied)."""
    p = p or StationParams()
    rng = np.random.default_rng([int(seed), p.layout_seed_offset])
    grater = np.array([rng.uniform(0.40, 0.50), rng.uniform(-0.24, -0.10), p.blade_top_height_m])
    bowl = np.array([rng.uniform(0.42, 0.56), rng.uniform(0.14, 0.28), p.bowl_height_m])
    return Layout(grater, float(rng.uniform(-0.35, 0.35)), bowl, float(rng.uniform(-0.6, 0.6)))


def grater_rotation(layout: Layout, p: StationParams) -> np.ndarray:
    """Grater frame axes in the base frame: x down the slope along the yaw, z the surface normal."""
    return rot_z(layout.grater_yaw_rad) @ rot_y(p.incline_rad)


def vegetable_of(ctx: BuildContext, p: StationParams) -> tuple[str, float, float]:
    """(material, length_m, diameter_m) of the run's vegetable."""
    entry = (ctx.object_values or {}).get(p.key)
    if isinstance(entry, dict):
        try:
            return str(entry["material"]), float(entry["length_m"]), float(entry["diameter_m"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"object {p.name!r}: the object file's {p.key} needs material, length_m and "
                             f"diameter_m ({exc})") from exc
    name = ctx.object_name or "carrot"
    if name not in DEFAULT_VEGETABLES:
        raise ValueError(f"object {p.name!r}: unknown vegetable {name!r}; run with --object one of "
                         f"{', '.join(DEFAULT_VEGETABLES)}")
    return (name, *DEFAULT_VEGETABLES[name])


def _run_objects(p: StationParams) -> tuple[str, ...]:
    return tuple(materials())


@register_object("grating_station", StationParams, run_objects=_run_objects)
def build_station(ctx: BuildContext, p: StationParams) -> None:
    layout = grating_layout(ctx.seed, p)
    geometry = GraterGeometry()
    R_g = grater_rotation(layout, p)
    _build_grater(ctx, p, layout, R_g, geometry)
    _build_bowl(ctx, p, layout)
    name, length, diameter = vegetable_of(ctx, p)
    mat = material(name)
    geom_name = _build_vegetable(ctx, p, name, length, diameter)
    ctx.info["grating.layout"] = layout
    ctx.info["grating.grater_rotation"] = R_g
    ctx.info["grating.vegetable"] = {"material": name, "length_m": length, "diameter_m": diameter}
    holder: dict[str, GratingHook] = {}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData) -> GratingHook:
        contact = GratingContact(mat, 0.5 * diameter, length, geometry)
        hook = GratingHook(model, data, contact, R_g, layout, p, geom_name)
        holder["hook"] = hook
        ctx.info["grating.hook"] = hook
        return hook

    def truth_factory(model: mujoco.MjModel, data: mujoco.MjData):
        return lambda m, d: holder["hook"].ground_truth() if "hook" in holder else {}

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(truth_factory)


def _build_grater(ctx: BuildContext, p: StationParams, layout: Layout, R: np.ndarray,
                  g: GraterGeometry) -> None:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, R.flatten())
    body = ctx.world.add_body(name="grater", pos=layout.grater_origin_m.tolist(), quat=quat.tolist())
    half_len = 0.5 * (g.plate_end_m - g.plate_start_m)
    centre_x = 0.5 * (g.plate_end_m + g.plate_start_m)
    add_box(body, "grater_plate", (half_len, g.half_width_m + 0.005, 0.0015), (centre_x, 0.0, -0.0015),
            (0.75, 0.76, 0.78, 1.0), friction=(0.2, 0.005, 0.0001))
    for k in range(10):  # the blade rows, drawn
        x = (k + 0.5) * g.blade_length_m / 10
        body.add_geom(name=f"grater_blade_{k}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[x, 0.0, 0.0002],
                      size=[0.002, g.half_width_m, 0.0002], rgba=[0.3, 0.3, 0.33, 1.0], contype=0,
                      conaffinity=8)
    # the box grater's sides under the plate, down to the table (drawn, collide with the arm)
    for end in (g.plate_start_m, g.plate_end_m):
        top = layout.grater_origin_m + R @ np.array([end, 0.0, -0.003])
        height = float(top[2])
        if height > 0.005:
            wall = ctx.world.add_body(name=f"grater_side_{'top' if end < 0 else 'bottom'}",
                                      pos=[float(top[0]), float(top[1]), 0.5 * height],
                                      quat=np.r_[math.cos(layout.grater_yaw_rad / 2), 0.0, 0.0,
                                                 math.sin(layout.grater_yaw_rad / 2)].tolist())
            add_box(wall, wall.name, (0.004, g.half_width_m, 0.5 * height - 0.002), (0.0, 0.0, 0.0),
                    (0.6, 0.6, 0.63, 1.0))
    marker = object_marker("grater")
    add_marker_plate(ctx, body, "grater_marker", marker.spec, marker.T_object_marker)


def _build_bowl(ctx: BuildContext, p: StationParams, layout: Layout) -> None:
    c, s = math.cos(layout.bowl_yaw_rad / 2), math.sin(layout.bowl_yaw_rad / 2)
    body = ctx.world.add_body(name="bowl", pos=layout.bowl_center_m.tolist(), quat=[c, 0.0, 0.0, s])
    r, h, wall = p.bowl_inner_radius_m, p.bowl_height_m, 0.004
    n = 20
    for k in range(n):
        a = 2 * math.pi * k / n
        seg = body.add_body(name=f"bowl_wall_{k}", pos=[(r + wall) * math.cos(a), (r + wall) * math.sin(a),
                                                          -0.5 * h],
                            quat=[math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)])
        add_box(seg, f"bowl_wall_{k}", (wall, r * math.pi / n + 0.002, 0.5 * h), (0, 0, 0),
                (0.85, 0.85, 0.8, 1.0))
    bottom = body.add_geom(name="bowl_bottom", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                           pos=[0.0, 0.0, -h + 0.003], size=[r + wall, 0.003, 0.0],
                           rgba=[0.85, 0.85, 0.8, 1.0])
    bottom.contype, bottom.conaffinity = 2, 3
    marker = object_marker("bowl")
    tab_x = float(marker.T_object_marker[0, 3])
    add_box(body, "bowl_tab", (0.04, 0.04, 0.002), (tab_x, 0.0, -0.002), (0.95, 0.95, 0.95, 1.0))
    add_marker_plate(ctx, body, "bowl_marker", marker.spec, marker.T_object_marker)


def _build_vegetable(ctx: BuildContext, p: StationParams, name: str, length: float, diameter: float) -> str:
    tcp_z = get_tool("gripper").tcp_pos_m[2]
    tool = ctx.spec.body("tool")
    geom = tool.add_geom(name="vegetable", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                         pos=[0.0, 0.0, tcp_z + p.protrusion_m - 0.5 * length],
                         size=[0.5 * diameter, 0.5 * length, 0.0],
                         rgba=list(VEGETABLE_RGBA.get(name, (0.8, 0.5, 0.2, 1.0))))
    geom.contype = 0  # drawn only: the contact model gives the vegetable's forces on the grater
    geom.conaffinity = 8
    geom.mass = 0.0
    geom.density = 0.0
    return "vegetable"


class GratingHook:
    """Step hook: the contact model on the vegetable's end, the gripper's release, the task record."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, contact: GratingContact,
                 R_grater: np.ndarray, layout: Layout, p: StationParams, vegetable_geom: str) -> None:
        self.model, self.data, self.contact = model, data, contact
        self.R = np.asarray(R_grater, dtype=float)
        self.o = np.asarray(layout.grater_origin_m, dtype=float)
        self.layout, self.p = layout, p
        self._body = model.body("tool").id
        self._site = model.site("tcp").id
        self._geom = model.geom(vegetable_geom).id
        self._tcp_z = float(model.site_pos[self._site][2])
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._applied = np.zeros(6)
        self._wrench = np.zeros(6)
        self._o = self.o.tolist()
        self._axes = [self.R[:, k].tolist() for k in range(3)]
        self._drawn_length = contact.length_m
        self.released = False
        self.in_bowl = False
        self.release_time_s: float | None = None
        self.landing_m: np.ndarray | None = None

    @property
    def protrusion_m(self) -> float:
        """How far the vegetable's end is beyond the TCP now (it shortens as it is grated)."""
        return self.p.protrusion_m - self.contact.removed_m

    @property
    def force_world_N(self) -> np.ndarray:
        """The contact model's force on the tool in the last step (world frame)."""
        return self._applied[:3].copy()

    def _near(self, d: mujoco.MjData) -> bool:
        """Whether the vegetable's end may touch the plate, judged on the last step's poses (1 ms old):
        within 1 cm above the plate's plane and 3 cm of its outline."""
        sx, sy, sz = d.site_xpos[self._site].tolist()
        xm = d.site_xmat[self._site]
        prot = self.protrusion_m
        rx, ry, rz = (sx + prot * float(xm[2]) - self._o[0], sy + prot * float(xm[5]) - self._o[1],
                      sz + prot * float(xm[8]) - self._o[2])
        (ax, ay, az), (bx, by, bz), (nx, ny, nz) = self._axes
        if nx * rx + ny * ry + nz * rz > 0.01:
            return False
        g = self.contact.grater
        along, across = ax * rx + ay * ry + az * rz, bx * rx + by * ry + bz * rz
        inside = g.plate_start_m - 0.03 <= along <= g.plate_end_m + 0.03
        return inside and abs(across) <= g.half_width_m + 0.03

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if self.released or not self._near(d):
            if self._applied.any():
                d.xfrc_applied[self._body] -= self._applied
                self._applied[:] = 0.0
            if not self.released:
                self.contact.idle(float(d.time), float(m.opt.timestep))
            return
        mujoco.mj_kinematics(m, d)  # the current state's poses, as mj_step will use them
        mujoco.mj_comPos(m, d)
        site = d.site_xpos[self._site]
        tip = site + self.protrusion_m * d.site_xmat[self._site].reshape(3, 3)[:, 2]
        mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self._site)
        v = self._jacp @ d.qvel
        wx, wy, wz = (self._jacr @ d.qvel).tolist()
        rx, ry, rz = (tip - site).tolist()
        v_tip = v + (wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx)
        f_g = self.contact.step(float(d.time), self.R.T @ (tip - self.o), self.R.T @ v_tip,
                                float(m.opt.timestep))
        wrench = self._wrench
        if f_g.any():
            fx, fy, fz = (self.R @ f_g).tolist()
            cx, cy, cz = (tip - d.xipos[self._body]).tolist()
            wrench[:] = (fx, fy, fz, cy * fz - cz * fy, cz * fx - cx * fz, cx * fy - cy * fx)
        else:
            wrench[:] = 0.0
        d.xfrc_applied[self._body] += wrench - self._applied
        self._applied[:] = wrench
        if abs(self._drawn_length - self.contact.length_m) > 2e-4 or (self.contact.broken and
                                                                       self._drawn_length > 0.0):
            self._redraw()

    def _redraw(self) -> None:
        length = self.contact.length_m if not self.contact.broken else max(
            0.02, self.contact.length_m - self.protrusion_m)
        end = self._tcp_z + (self.protrusion_m if not self.contact.broken else 0.0)
        self.model.geom_size[self._geom][1] = 0.5 * length
        self.model.geom_pos[self._geom][2] = end - 0.5 * length
        self._drawn_length = self.contact.length_m if not self.contact.broken else 0.0

    def open_gripper(self) -> None:
        """Release the vegetable's remains: they fall from the release pose (module doc)."""
        if self.released:
            return
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        self.released = True
        self.release_time_s = float(d.time)
        if self._applied.any():
            d.xfrc_applied[self._body] -= self._applied
            self._applied[:] = 0.0
        self.contact.finish(float(d.time))
        R_tcp = d.site_xmat[self._site].reshape(3, 3)
        axis = R_tcp[:, 2]
        tcp = d.site_xpos[self._site].copy()
        # what is left in the gripper: the vegetable, or after a break the part behind the fingers
        end = self.protrusion_m if not self.contact.broken else 0.0
        length = self.contact.length_m if not self.contact.broken else max(
            0.02, self.contact.length_m - self.protrusion_m)
        centre = tcp + (end - 0.5 * length) * axis
        lowest = min(float((tcp + end * axis)[2]), float((tcp + (end - length) * axis)[2]))
        mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self._site)
        v = self._jacp @ d.qvel
        rim = self.layout.bowl_center_m
        dz = float(centre[2] - rim[2])
        if dz > 0.0:  # time to fall to the rim's height: z + vz t - g t^2 / 2 = z_rim
            t_fall = (v[2] + math.sqrt(v[2] ** 2 + 2.0 * GRAVITY_M_S2 * dz)) / GRAVITY_M_S2
        else:
            t_fall = 0.0
        landing = centre[:2] + v[:2] * t_fall
        self.landing_m = np.array([landing[0], landing[1], rim[2]])
        radius = self.contact.radius_m
        inside = float(np.hypot(*(landing - rim[:2]))) <= self.p.bowl_inner_radius_m - radius
        over_rim = lowest >= rim[2] or float(np.hypot(*(tcp[:2] - rim[:2]))) <= self.p.bowl_inner_radius_m
        self.in_bowl = bool(inside and over_rim)
        m.geom_rgba[self._geom][3] = 0.0  # the remains have left the gripper

    def ground_truth(self) -> dict[str, Any]:
        truth = self.contact.summary()
        truth.update({
            "in_bowl": self.in_bowl,
            "released": self.released,
            "release_time_s": self.release_time_s,
            "landing_distance_m": (float(np.hypot(*(self.landing_m[:2] - self.layout.bowl_center_m[:2])))
                                   if self.landing_m is not None else None),
            "vegetable": self.contact.mat.name,
            "layout_grater_m": [float(v) for v in self.layout.grater_origin_m],
            "layout_bowl_m": [float(v) for v in self.layout.bowl_center_m],
            "pass_log": [{"start_s": r.start_s, "end_s": r.end_s, "successful": r.successful,
                          "stalled": r.stalled, "removed_mm": 1000.0 * r.removed_m,
                          "slid_mm": 1000.0 * r.slid_m,
                          "force_max_N": r.force_max_N} for r in self.contact.passes],
        })
        return truth
