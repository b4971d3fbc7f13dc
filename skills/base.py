"""Skill leaves: the base class, declared parameters, the registry and the context a skill receives.

A skill is the unit of behaviour a tree leaf runs (detect, approach, slice, ...). It never writes
torques: it writes an `ImpedanceReference` to the shared controller hosted by the robot backend.
The executive discovers skills here by name, validates YAML parameters against `Skill.params`
(declared once, also used for docs and `hybridtree show`) and wraps each skill into a py_trees
behaviour that ticks it.

Lifecycle (the same as a py_trees behaviour):
    initialise()  once when the leaf starts running (first tick after not RUNNING)
    update()      every tick while running; returns Status.RUNNING / SUCCESS / FAILURE
    terminate(s)  once when the leaf stops: finished (s = SUCCESS/FAILURE) or halted (s = INVALID).
                  A halted skill must leave the controller safe (`ctx.controller.hold()`).
A skill that fails sets `self.reason` to a short sentence saying why; the trace records it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from py_trees.common import Status

from skills.params import REQUIRED, Param, ParamProblem

__all__ = [
    "REQUIRED",
    "Clock",
    "Param",
    "ParamProblem",
    "Skill",
    "SkillContext",
    "Status",
    "get_skill",
    "register_skill",
    "registered_skills",
]


@runtime_checkable
class Clock(Protocol):
    """The run's clock: simulated time on the simulator, the robot's clock on hardware."""

    def now_s(self) -> float: ...


@dataclass
class SkillContext:
    """What a skill may use while it runs. Anything absent is None (e.g. no camera in a reach run).

    blackboard: a mapping-like store with get(key, default) / set(key, value); values are plain
        Python / numpy objects, keys are dotted names ("target", "target.cut_point" reads a field).
    robot: a `skills.control.backend.RobotBackend` (joint states, estimated wrench, its controller).
    camera: a `perception.camera.Camera`.
    models: a callable that loads a trained model by name ("cutting/slice").
    params: the run's merged per-object parameters (from trees/objects/<name>.yaml).
    scene: the tree's scene name (e.g. for the camera calibration shipped with it), or None.
    """

    clock: Clock
    blackboard: Any
    robot: Any = None
    camera: Any = None
    models: Callable[[str], Any] | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    scene: str | None = None

    @property
    def controller(self) -> Any:
        """The shared impedance controller hosted by the robot backend (None without a robot)."""
        return None if self.robot is None else self.robot.controller


class Skill:
    """Base class of skill leaves. Subclasses set `name`, `doc`, `params` and override the lifecycle.

    `self.p` holds the parameter values for this leaf, defaults filled in and blackboard references
    resolved when the leaf starts (the executive does this before `initialise`).
    """

    name: str = ""
    doc: str = ""
    params: tuple[Param, ...] = ()
    writes: tuple[str, ...] = ()
    """Names of `key`-typed parameters whose value is a blackboard key this skill writes."""
    reference_fields: tuple[str, ...] = ()
    """Optional `ImpedanceReference` fields this skill fills (e.g. "desired_force_N"); a controller
    law that requires a field (`ControlLaw.requires`) refuses a tree in which no skill fills it."""
    record_fields: Mapping[str, tuple[str, ...]] = {}
    """Per name in `writes` whose key receives a mapping, the mapping's first-level fields; validation
    then checks reads such as `target.cut_point` against them. Keys not listed are not checked."""

    def __init__(self, ctx: SkillContext, p: Mapping[str, Any]) -> None:
        self.ctx = ctx
        self.p = dict(p)
        self.reason = ""

    @classmethod
    def check(cls, values: Mapping[str, Any], params: Mapping[str, Any],
              scene: str | None = None) -> list[ParamProblem]:
        """Checks made when the tree is loaded that the declared types cannot express (files,
        known classes, ...), so that a run never starts with values the skill would refuse.

        values: this leaf's parameters known before the run (defaults filled in, blackboard
        references left out); params: the run's tree parameters (as `ctx.params`); scene: the
        tree's scene name (as `ctx.scene`). Default: no problems.
        """
        return []

    def initialise(self) -> None:
        """Called once when the leaf starts running."""

    def update(self) -> Status:
        """Called every tick while running."""
        raise NotImplementedError

    def terminate(self, new_status: Status) -> None:
        """Called once when the leaf stops (finished or halted). Default: hold the controller safe."""
        if new_status == Status.INVALID and self.ctx.controller is not None:
            self.ctx.controller.hold()


_REGISTRY: dict[str, type[Skill]] = {}


def register_skill(cls: type[Skill]) -> type[Skill]:
    """Class decorator: make a skill available to trees under `cls.name`."""
    if not cls.name:
        raise ValueError(f"{cls.__qualname__} has no name")
    if cls.name in _REGISTRY and _REGISTRY[cls.name] is not cls:
        raise ValueError(f"skill name {cls.name!r} is registered twice ({_REGISTRY[cls.name].__module__})")
    names = [p.name for p in cls.params]
    if len(names) != len(set(names)):
        raise ValueError(f"skill {cls.name!r} declares a parameter twice: {names}")
    _REGISTRY[cls.name] = cls
    return cls


def registered_skills() -> dict[str, type[Skill]]:
    """All registered skills by name (imports the shared skill modules and every task's first)."""
    from skills.tasks import import_registered

    import_registered()
    return dict(_REGISTRY)


def get_skill(name: str) -> type[Skill]:
    skills_by_name = registered_skills()
    if name not in skills_by_name:
        raise KeyError(name)
    return skills_by_name[name]
