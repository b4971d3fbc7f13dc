"""The `Condition` base class and the registry of condition kinds.

A condition is written in YAML as a one-key mapping `{KIND: BODY}` (e.g. `{force_above: 60}`), or as a
bare word for kinds whose parameters all have defaults (`cut_through`). Like a skill, a condition kind
declares its parameters (`skills.params.Param`); the executive parses the body against them with the
same code as every other field of a tree (types, units, bounds, blackboard references) and calls the
class with the values as keyword arguments. Nothing is ever `eval`-ed.

Lifecycle: `reset()` when the node that checks it starts; `holds(ctx)` at every check; `reason(ctx)`
when it holds (for the trace). `ctx` is the run's `skills.base.SkillContext`.

A kind whose check is one quantity of the instant against a fixed limit (`{force_above: 60}`) says so
with `threshold()`, so that a node checking a list of conditions reads that quantity once per check
for a run of such conditions instead of once per condition.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from typing import Any

from skills.params import Param, ParamProblem, Ref, is_number, resolve

__all__ = [
    "Condition",
    "ConditionError",
    "Threshold",
    "condition_types",
    "register_condition",
    "robot_state",
    "robot_wrench",
]


class ConditionError(RuntimeError):
    """A condition could not be evaluated at run time (e.g. no robot to read a force from)."""


@dataclass(frozen=True)
class Threshold:
    """A condition's check as a fixed limit on one quantity of the instant: it holds when
    `read(ctx) > limit` (`above`) or `read(ctx) < limit` (not `above`), exactly as its `holds`.

    quantity: names what `read` returns; conditions with equal quantities read the same value at an
    instant (e.g. ("force", "norm")), so a list of them needs one read per check.
    """

    quantity: Hashable
    read: Callable[[Any], float]
    above: bool
    limit: float


class Condition:
    """A named check of the run's state. Subclasses set `kind`, `doc`, `syntax`, `params` and `holds`.

    shorthand: the parameter a non-mapping body fills (`{force_above: 60}` fills `threshold_N`).
    bare: the kind may be written as a bare word (every parameter has a default).
    """

    kind: str = ""
    doc: str = ""
    syntax: str = ""
    params: tuple[Param, ...] = ()
    shorthand: str | None = None
    bare: bool = False

    loc: Any = None
    """Where the condition is written (set by the parser)."""
    read_keys: list[tuple[str, Any]] = []
    """Blackboard keys it reads, with their locations (set by the parser)."""
    number_keys: list[tuple[str, Any, Any]] = []
    """The subset of `read_keys` that must hold numbers, with the parameter whose bounds they keep."""
    checked_keys: list[tuple[str, Any, Any]] = []
    """The subset of `read_keys` whose value a parameter's `check` constrains."""

    @classmethod
    def check(cls, values: Mapping[str, Any]) -> list[ParamProblem]:
        """Checks across parameters that the declarations cannot express (e.g. min below max)."""
        return []

    def holds(self, ctx: Any) -> bool:
        """True when the condition is met."""
        raise NotImplementedError

    def threshold(self) -> Threshold | None:
        """This condition as a fixed limit on one quantity of the instant, or None (the default: the
        check is something else, or its limit is read at run time)."""
        return None

    def reset(self) -> None:
        """Forget any state kept between checks (e.g. a dwell timer). Called when the node that checks
        the condition starts (monitor, guard, condition leaf, FSM state), so a run, or a second
        attempt within a run, never sees state from an earlier one. Stateless conditions: no-op."""

    @property
    def keeps_state(self) -> bool:
        """True if it can hold only after several checks (e.g. a dwell time), so a node that checks it
        once per start (a guard, a condition leaf, an `on:` + `if:` transition) would never see it."""
        return False

    def reason(self, ctx: Any) -> str:
        """Why it holds, with measured values, for the trace (called only when it holds)."""
        return self.describe()

    def describe(self) -> str:
        return self.kind

    def reads(self) -> list[tuple[str, Any]]:
        """Blackboard keys read (for the writer check), with their locations."""
        return list(self.read_keys)

    def number_reads(self) -> list[tuple[str, Any, Any]]:
        """The subset of `reads` that must hold numbers (checked against params and initial values):
        (key, location, the Param whose bounds the value keeps, or None)."""
        return list(self.number_keys)

    def checked_reads(self) -> list[tuple[str, Any, Any]]:
        """The subset of `reads` whose value a parameter's `check` constrains: (key, location, Param)."""
        return list(self.checked_keys)

    def number(self, name: str, value: float | Ref, ctx: Any) -> float:
        """A number parameter's value, read from the blackboard if it is a reference; a value read
        there is checked against the parameter's bounds, as the parser checks a number written inline
        (once per value: a monitor reads the same blackboard number at every tick)."""
        if not isinstance(value, Ref):
            return value
        found = resolve(value, ctx.blackboard)
        checked = self.__dict__.get("_checked_number")
        if checked is not None and checked[0] == name and checked[1] is found:
            return checked[2]
        if not _is_number(found):
            raise ConditionError(f"'{self.kind}' {name} {value.key!r} is {found!r}, not a number")
        param = next(p for p in self.params if p.name == name)
        if param.min is not None and found < param.min:
            raise ConditionError(
                f"'{self.kind}' {name} {value.key!r} is {found!r}; it must be >= {param.min:g}"
            )
        if param.max is not None and found > param.max:
            raise ConditionError(
                f"'{self.kind}' {name} {value.key!r} is {found!r}; it must be <= {param.max:g}"
            )
        if type(found) in (int, float):  # immutable: the same object is the same checked number
            self._checked_number = (name, found, float(found))
        return float(found)


def _is_number(value: Any) -> bool:
    return is_number(value)


def robot_state(ctx: Any, kind: str) -> Any:
    """The robot's state for condition `kind`; a ConditionError when the run has no robot."""
    if ctx.robot is None:
        raise ConditionError(
            f"condition '{kind}' reads the robot state but the run has no robot "
            "(in tick tests use executive.testing.Harness, which provides a ScriptedRobot)"
        )
    return ctx.robot.state()


def robot_wrench(ctx: Any, kind: str) -> Any:
    """The robot state's `wrench_external` for condition `kind`, read without the rest of the state
    where the backend can; a ConditionError when the run has no robot."""
    if ctx.robot is None:
        robot_state(ctx, kind)
    return ctx.robot.external_wrench()


_CONDITIONS: dict[str, type[Condition]] = {}


def register_condition(cls: type[Condition]) -> type[Condition]:
    """Class decorator: make a condition kind usable in trees as `{cls.kind: ...}`."""
    if not cls.kind:
        raise ValueError(f"{cls.__qualname__} has no kind")
    if cls.kind in _CONDITIONS and _CONDITIONS[cls.kind] is not cls:
        raise ValueError(
            f"condition kind {cls.kind!r} is registered twice ({_CONDITIONS[cls.kind].__module__})"
        )
    names = [p.name for p in cls.params]
    if len(names) != len(set(names)):
        raise ValueError(f"condition {cls.kind!r} declares a parameter twice: {names}")
    if cls.shorthand is not None and cls.shorthand not in names:
        raise ValueError(f"condition {cls.kind!r}: shorthand {cls.shorthand!r} is not one of its parameters")
    if cls.bare and any(p.required for p in cls.params):
        raise ValueError(f"condition {cls.kind!r} is bare but has required parameters")
    _CONDITIONS[cls.kind] = cls
    return cls


def unregister_condition(kind: str) -> None:
    """Remove a kind (tests that register their own)."""
    _CONDITIONS.pop(kind, None)


def condition_types() -> dict[str, type[Condition]]:
    """Every registered condition kind (imports the shared and the tasks' condition modules first)."""
    from skills.tasks import import_registered

    import_registered()
    return dict(_CONDITIONS)
