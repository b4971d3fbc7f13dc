"""Scene objects: a registry of builders keyed by the `type` a scene preset gives each object.

A scene preset lists objects (`objects: [{type: board, name: board, pos: [...]}, ...]`). Each type
has a builder that adds bodies/geoms to the MuJoCo spec. A module adds a new type with

    @register_object("vegetable", VegetableParams)
    def build_vegetable(ctx: BuildContext, p: VegetableParams) -> None: ...

and one line in `OBJECT_MODULES` below (or, for a task's objects, in its simulation package's
`OBJECT_MODULES`, see `sim.tasks`). The parameters dataclass validates the YAML keys (unknown or
missing keys raise a ValueError naming the object). Builders may register per-step hooks (contact
models) and ground-truth reporters (metrics only, never exposed to skills) on the context.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import import_module
from typing import Any

import mujoco
import numpy as np

OBJECT_MODULES: tuple[str, ...] = ("sim.markers", "sim.person")
"""Modules that register more object types (imported when a scene is built); each task's simulation
package adds its own (`sim.tasks.object_modules`)."""

SCENE_CONTYPE = 2
SCENE_CONAFFINITY = 3
"""Collision bits of scene geoms: they collide with each other and with the robot."""

StepHook = Callable[[mujoco.MjModel, mujoco.MjData], None]
GroundTruth = Callable[[mujoco.MjModel, mujoco.MjData], dict[str, Any]]
HookFactory = Callable[[mujoco.MjModel, mujoco.MjData], StepHook]
GroundTruthFactory = Callable[[mujoco.MjModel, mujoco.MjData], GroundTruth]


@dataclass
class BuildContext:
    """What an object builder gets: the spec, the run's object name and seed, and hook registries.

    step_hook_factories: called with (model, data) after compiling; each returns a hook called
        before every physics step (e.g. a cutting-force model writing `xfrc_applied`).
    ground_truth_factories: called with (model, data) after compiling; each returns a function
        giving a dict of ground-truth values for reports, called with (model, data), or with
        (model, data, timeseries) if it has `needs_timeseries = True` (e.g. an error against the
        desired force the controller recorded).
    info: free-form facts builders publish for others (e.g. board top height).
    object_values: the run's initial blackboard (the tree's, merged with the object file's), for
        objects an object file describes by values rather than by name (e.g. a plate's vertices).
    """

    spec: mujoco.MjSpec
    object_name: str | None = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    step_hook_factories: list[HookFactory] = field(default_factory=list)
    ground_truth_factories: list[GroundTruthFactory] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)
    object_values: dict[str, Any] | None = None
    seed: int = 0
    """The run's seed (objects whose placement the seed draws, e.g. a task's object layout)."""

    @property
    def world(self) -> mujoco.MjsBody:
        return self.spec.worldbody


RunObjects = Callable[[Any], tuple[str, ...] | None]


@dataclass(frozen=True)
class _Builder:
    params_type: type
    build: Callable[[BuildContext, Any], None]
    run_objects: RunObjects | None = None


_BUILDERS: dict[str, _Builder] = {}


def register_object(type_name: str, params_type: type, run_objects: RunObjects | None = None) -> Callable:
    """Decorator registering `build(ctx, params)` for objects of `type_name`.

    run_objects(params): the run objects (`--object NAME`) such an object can be, or None when it
    does not depend on the run's object; a run checks its object against them before it starts.
    """
    if not dataclasses.is_dataclass(params_type):
        raise TypeError(f"object type {type_name!r}: params_type must be a dataclass")

    def decorate(build: Callable[[BuildContext, Any], None]) -> Callable[[BuildContext, Any], None]:
        if type_name in _BUILDERS and _BUILDERS[type_name].build is not build:
            raise ValueError(f"object type {type_name!r} is registered twice")
        _BUILDERS[type_name] = _Builder(params_type, build, run_objects)
        return build

    return decorate


def object_types() -> list[str]:
    from sim.tasks import object_modules

    for module in (*OBJECT_MODULES, *object_modules()):
        import_module(module)
    return sorted(_BUILDERS)


def _parse(entry: dict[str, Any], where: str) -> tuple[_Builder, Any]:
    """The builder and parameters of one preset entry; ValueError naming the entry."""
    known = object_types()
    if not isinstance(entry, dict) or "type" not in entry:
        raise ValueError(f"{where}: an object needs a `type` (one of {', '.join(known)})")
    kind = entry["type"]
    if kind not in _BUILDERS:
        raise ValueError(f"{where}: unknown object type {kind!r}; known types: {', '.join(known)}")
    builder = _BUILDERS[kind]
    fields = {f.name for f in dataclasses.fields(builder.params_type)}
    values = {k: v for k, v in entry.items() if k != "type"}
    unknown = sorted(set(values) - fields)
    if unknown:
        raise ValueError(
            f"{where}: unknown key(s) {unknown} for object type {kind!r}; allowed: {sorted(fields)}"
        )
    try:
        return builder, builder.params_type(**values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: bad parameters for object type {kind!r}: {exc}") from exc


def build_object(ctx: BuildContext, entry: dict[str, Any], where: str) -> None:
    """Build one object from its preset entry; `where` names it in error messages."""
    builder, params = _parse(entry, where)
    builder.build(ctx, params)


def run_objects(entries: list[dict[str, Any]], where: str) -> tuple[str, ...] | None:
    """The run objects (`--object NAME`) that every entry using the run's object accepts, or None
    if no entry uses it. `where` names the preset in error messages."""
    names: tuple[str, ...] | None = None
    for i, entry in enumerate(entries):
        builder, params = _parse(entry, f"{where}: objects[{i}]")
        accepted = builder.run_objects(params) if builder.run_objects is not None else None
        if accepted is not None:
            names = accepted if names is None else tuple(n for n in names if n in accepted)
    return names


def add_box(body: mujoco.MjsBody, name: str, half_size_m, pos_m, rgba, friction=(0.8, 0.005, 0.0001)):
    """A box geom colliding with the robot and other scene geoms."""
    geom = body.add_geom(name=name, pos=list(pos_m), size=list(half_size_m), rgba=list(rgba))
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.contype = SCENE_CONTYPE
    geom.conaffinity = SCENE_CONAFFINITY
    geom.friction = list(friction)
    return geom


@dataclass(frozen=True)
class TableParams:
    """A table whose top surface is at `top_z_m` (the robot base stands on it at the origin)."""

    name: str = "table"
    center_xy_m: tuple[float, float] = (0.35, 0.0)
    size_m: tuple[float, float, float] = (1.3, 1.4, 0.04)
    top_z_m: float = 0.0
    rgba: tuple[float, float, float, float] = (0.55, 0.42, 0.3, 1.0)


@register_object("table", TableParams)
def build_table(ctx: BuildContext, p: TableParams) -> None:
    half = np.array(p.size_m) / 2.0
    pos = (p.center_xy_m[0], p.center_xy_m[1], p.top_z_m - half[2])
    add_box(ctx.world, p.name, half, pos, p.rgba)
    ctx.info[f"{p.name}.top_z_m"] = p.top_z_m


@dataclass(frozen=True)
class BoardParams:
    """A cutting board lying on the table; `pos_m` is the centre of its bottom face."""

    name: str = "board"
    pos_m: tuple[float, float, float] = (0.5, 0.0, 0.0)
    size_m: tuple[float, float, float] = (0.4, 0.3, 0.02)
    yaw_rad: float = 0.0
    rgba: tuple[float, float, float, float] = (0.78, 0.62, 0.42, 1.0)


@register_object("board", BoardParams)
def build_board(ctx: BuildContext, p: BoardParams) -> None:
    half = np.array(p.size_m) / 2.0
    c, s = np.cos(p.yaw_rad / 2.0), np.sin(p.yaw_rad / 2.0)
    body = ctx.world.add_body(name=p.name, pos=list(p.pos_m), quat=[c, 0.0, 0.0, s])
    add_box(body, p.name, half, (0.0, 0.0, half[2]), p.rgba)
    top = np.array(p.pos_m) + np.array([0.0, 0.0, p.size_m[2]])
    ctx.info[f"{p.name}.top_center_m"] = top
    ctx.info[f"{p.name}.half_extent_xy_m"] = half[:2].copy()
    ctx.info[f"{p.name}.yaw_rad"] = p.yaw_rad


@dataclass(frozen=True)
class BoxParams:
    """A generic static box (e.g. an obstacle or a plate stand-in); `pos_m` is its centre."""

    name: str
    pos_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.55, 1.0)


@register_object("box", BoxParams)
def build_box(ctx: BuildContext, p: BoxParams) -> None:
    add_box(ctx.world, p.name, np.array(p.size_m) / 2.0, p.pos_m, p.rgba)
