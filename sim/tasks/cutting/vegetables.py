"""Vegetables on the cutting board: potato, cucumber, carrot and eggplant (object type `vegetable`).

Shapes and sizes are those of the cutting model (`materials.yaml`, `sim.tasks.cutting.shapes`):
the visual mesh is built from the same elliptic cross-sections, so what the camera sees is what the
knife cuts. Object frame: origin on the board surface under the object's centre, x along the long
axis, z up. Each vegetable gets a colour drawn around its typical colour (skin variation), the
eggplant a green calyx at its stem end.

Preset entry (all keys optional):

    - {type: vegetable, name: vegetable, kind: null, offset_xy_m: null, yaw_rad: null,
       max_offset_m: 0.05, yaw_range_deg: [-90, 90], cuttable: true}

kind null: the run's object (`--object`), else drawn from the seed. offset_xy_m / yaw_rad null:
drawn from the seed, uniformly within +-max_offset_m of the board centre and within yaw_range_deg.
The ground truth (kind, pose, footprint, top-surface profile) is published for metrics only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim.objects import BuildContext, register_object
from sim.tasks.cutting.materials import material, variant_base, variant_names
from sim.tasks.cutting.shapes import Ellipsoid, Shape

__all__ = ["KINDS", "VegetableParams", "VegetableTruth", "vegetable_mesh"]

KINDS: tuple[str, ...] = ("potato", "cucumber", "carrot", "eggplant")

_COLOURS: dict[str, tuple[float, float, float]] = {
    "potato": (0.72, 0.56, 0.36),  # light brown skin
    "cucumber": (0.16, 0.36, 0.12),  # dark green
    "carrot": (0.93, 0.45, 0.09),  # orange
    "eggplant": (0.24, 0.08, 0.26),  # deep purple
}
_CALYX_RGB = (0.25, 0.45, 0.15)
_CALYX_LENGTH_M = 0.025


@dataclass(frozen=True)
class VegetableParams:
    name: str = "vegetable"
    kind: str | None = None
    board: str = "board"
    offset_xy_m: tuple[float, float] | None = None
    yaw_rad: float | None = None
    max_offset_m: float = 0.05
    yaw_range_deg: tuple[float, float] = (-90.0, 90.0)
    colour_variation: float = 0.08
    cuttable: bool = True

    def __post_init__(self) -> None:
        if self.kind is not None and self.kind not in KINDS:
            raise ValueError(f"unknown vegetable kind {self.kind!r}; use one of {', '.join(KINDS)}")
        if self.max_offset_m < 0:
            raise ValueError(f"max_offset_m must be >= 0, got {self.max_offset_m}")


@dataclass(frozen=True)
class VegetableTruth:
    """Simulator truth of a placed vegetable (metrics and evaluation only)."""

    name: str
    kind: str
    position_m: np.ndarray
    """Object-frame origin in the world (= robot base) frame: on the board under the centre."""
    yaw_rad: float
    length_m: float
    width_m: float
    height_m: float
    shape: Shape

    def axis_point_m(self, t: float) -> np.ndarray:
        """Point on the top surface above the long axis at parameter t in [0, 1] (x = (t - 1/2) L)."""
        x = (t - 0.5) * self.length_m
        sec = self.shape.section(x)
        z = 0.0 if sec is None else sec.z_top_m
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return self.position_m + np.array([c * x, s * x, z])

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "position_m": self.position_m.tolist(),
            "yaw_rad": self.yaw_rad,
            "length_m": self.length_m,
            "width_m": self.width_m,
            "height_m": self.height_m,
        }


def _x_samples(shape: Shape, n: int) -> np.ndarray:
    L = shape.length_m
    u = np.linspace(0.0, math.pi, n)
    if isinstance(shape, Ellipsoid):
        return -0.5 * L * np.cos(u) * (1 - 1e-6)  # dense near the tips, where the section shrinks fast
    return np.linspace(-0.5 * L, 0.5 * L, n)


def vegetable_mesh(shape: Shape, x_from: float, x_to: float, n_x: int = 40, n_phi: int = 32):
    """Closed triangle mesh (vertices N x 3, faces M x 3) of the shape between x_from and x_to."""
    xs = _x_samples(shape, n_x)
    xs = np.unique(np.clip(np.concatenate([xs, [x_from, x_to]]), x_from, x_to))
    phi = np.linspace(0.0, 2.0 * math.pi, n_phi, endpoint=False)
    rings = []
    for x in xs:
        sec = shape.section(float(x))
        hw, hh, zc = (
            (1e-4, 1e-4, shape.height_m / 2)
            if sec is None
            else (max(sec.half_width_m, 1e-4), max(sec.half_height_m, 1e-4), sec.z_center_m)
        )
        rings.append(np.column_stack([np.full(n_phi, x), hw * np.cos(phi), zc + hh * np.sin(phi)]))
    verts = np.concatenate(rings)
    faces = []
    for i in range(len(xs) - 1):
        a, b = i * n_phi, (i + 1) * n_phi
        for j in range(n_phi):
            k = (j + 1) % n_phi
            faces += [[a + j, b + k, b + j], [a + j, a + k, b + k]]  # outward normals
    c0 = len(verts)
    c1 = c0 + 1
    verts = np.concatenate([verts, [rings[0].mean(axis=0), rings[-1].mean(axis=0)]])
    last = (len(xs) - 1) * n_phi
    for j in range(n_phi):
        k = (j + 1) % n_phi
        faces += [[c0, k, j], [c1, last + j, last + k]]
    return verts, np.array(faces)


def _add_mesh_geom(ctx: BuildContext, body: mujoco.MjsBody, name: str, verts, faces, rgb) -> None:
    mesh = ctx.spec.add_mesh(name=f"{name}_mesh")
    mesh.uservert = verts.ravel().tolist()
    mesh.userface = faces.ravel().astype(int).tolist()
    geom = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name, rgba=[*rgb, 1.0])
    # collides with the board and table but never with the robot or the knife (the cutting model
    # supplies the blade forces)
    geom.contype = 2
    geom.conaffinity = 2
    geom.group = 2


def _truths(ctx: BuildContext) -> list[VegetableTruth]:
    key = "vegetables"
    if key not in ctx.info:
        ctx.info[key] = []
        store = ctx.info[key]

        def factory(model, data):
            return lambda m, d: {"vegetables": [v.as_dict() for v in store]}

        ctx.ground_truth_factories.append(factory)
    return ctx.info[key]


def run_objects(p: VegetableParams) -> tuple[str, ...] | None:
    """The run objects a vegetable can be: a kind or a material variant, unless the preset fixes `kind`."""
    if p.kind is not None:
        return None
    return (*KINDS, *(v for v in variant_names() if variant_base(v) in KINDS))


@register_object("vegetable", VegetableParams, run_objects)
def build_vegetable(ctx: BuildContext, p: VegetableParams) -> None:
    # always drawn, so that the pose of a seed does not depend on the kind
    drawn = KINDS[int(ctx.rng.integers(len(KINDS)))]
    kind = p.kind or ctx.object_name or drawn
    material_name = kind
    base = variant_base(kind)
    if base is not None:  # a material variant looks like its base vegetable and cuts differently
        kind = base
    if kind not in KINDS:
        raise ValueError(
            f"vegetable {p.name!r}: unknown kind {kind!r} (from the run's object); "
            f"use one of {', '.join(KINDS)}"
        )
    top_key = f"{p.board}.top_center_m"
    if top_key not in ctx.info:
        raise ValueError(f"vegetable {p.name!r}: no board named {p.board!r} before it in the scene's objects")
    top = np.asarray(ctx.info[top_key], dtype=float)
    offset = (
        np.asarray(p.offset_xy_m, dtype=float)
        if p.offset_xy_m is not None
        else ctx.rng.uniform(-p.max_offset_m, p.max_offset_m, size=2)
    )
    yaw = (
        float(p.yaw_rad) if p.yaw_rad is not None else math.radians(float(ctx.rng.uniform(*p.yaw_range_deg)))
    )
    base_rgb = np.array(_COLOURS[kind])
    rgb = np.clip(base_rgb * (1.0 + ctx.rng.uniform(-p.colour_variation, p.colour_variation, 3)), 0, 1)
    shape = material(kind).shape
    position = top + np.array([offset[0], offset[1], 0.0])
    body = ctx.world.add_body(
        name=p.name, pos=position.tolist(), quat=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    )
    L = shape.length_m
    split = 0.5 * L - _CALYX_LENGTH_M if kind == "eggplant" else 0.5 * L
    verts, faces = vegetable_mesh(shape, -0.5 * L, split)
    _add_mesh_geom(ctx, body, p.name, verts, faces, rgb)
    if kind == "eggplant":
        verts, faces = vegetable_mesh(shape, split, 0.5 * L, n_x=6)
        _add_mesh_geom(ctx, body, f"{p.name}_calyx", verts, faces, _CALYX_RGB)
    width = 2.0 * shape.max_half_width_m
    truth = VegetableTruth(p.name, kind, position, yaw, L, width, shape.height_m, shape)
    _truths(ctx).append(truth)
    ctx.info[f"{p.name}.truth"] = truth
    if p.cuttable:
        from sim.tasks.cutting.mujoco_adapter import add_cutting

        add_cutting(ctx, material_name, position_m=position, yaw_rad=yaw, object_body=p.name)
