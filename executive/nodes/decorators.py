"""Decorators that end their child early: guard and condition monitor (checked before the child
ticks), run-clock timeout (checked after it, so a child that finishes at the limit is not failed).

When one ends the child early it halts the child first (terminate with INVALID: a skill leaves the
controller in a safe hold), then returns its verdict, so no other branch can start while the child
is still active.
"""

from __future__ import annotations

from collections.abc import Iterator

from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.decorators import Decorator

from executive.condition_list import ConditionList
from executive.conditions import Condition
from executive.events import Events
from skills.base import SkillContext


class RunDecorator(Decorator):
    """Base: a decorator with the run's context, events and its path in the tree."""

    def __init__(self, name: str, child: Behaviour, ctx: SkillContext, events: Events, path: str) -> None:
        super().__init__(name=name, child=child)
        self.ctx, self.events, self.path = ctx, events, path

    def update(self) -> Status:
        return self.decorated.status


class PreCheckDecorator(RunDecorator):
    """Base: `verdict()` runs before the child each tick; a non-None verdict halts the child and ends."""

    def verdict(self) -> Status | None:
        raise NotImplementedError

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING:
            self.initialise()
        verdict = self.verdict()
        if verdict is not None:
            if self.decorated.status == Status.RUNNING:
                self.decorated.stop(Status.INVALID)
            self.on_verdict(verdict)
            self.stop(verdict)
            yield self
            return
        yield from self.decorated.tick()
        new_status = self.decorated.status
        if new_status != Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def on_verdict(self, verdict: Status) -> None:
        """Called when a verdict ends this node (after halting the child if it was running)."""


class RunClockTimeout(RunDecorator):
    """The child's status, but FAILURE (child halted) if the child still runs once `seconds` of run-clock
    time have passed since the start: the child is ticked first, so one that finishes at the limit
    (or at once, with seconds 0) keeps its result."""

    def __init__(
        self, name: str, child: Behaviour, seconds: float, ctx: SkillContext, events: Events, path: str
    ) -> None:
        super().__init__(name, child, ctx, events, path)
        self.seconds = seconds
        self.start_s = 0.0

    def initialise(self) -> None:
        self.start_s = self.ctx.clock.now_s()

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING:
            self.initialise()
        yield from self.decorated.tick()
        status = self.decorated.status
        if status == Status.RUNNING and self.timed_out():
            self.decorated.stop(Status.INVALID)
            status = Status.FAILURE
        if status != Status.RUNNING:
            self.stop(status)
        self.status = status
        yield self

    def timed_out(self) -> bool:
        elapsed = self.ctx.clock.now_s() - self.start_s
        if elapsed < self.seconds - 1e-9:
            return False
        self.events.emit(
            "timeout", self.path, reason=f"timed out after {elapsed:.3f} s (limit {self.seconds:g} s)"
        )
        return True


class Guard(PreCheckDecorator):
    """Ticks the child while the condition holds; FAILURE (child halted) when it does not."""

    def __init__(
        self, name: str, child: Behaviour, condition: Condition, ctx: SkillContext, events: Events, path: str
    ) -> None:
        super().__init__(name, child, ctx, events, path)
        self.condition = condition

    def initialise(self) -> None:
        self.condition.reset()

    def verdict(self) -> Status | None:
        if self.condition.holds(self.ctx):
            return None
        self.events.emit("guard", self.path, reason=f"guard condition false: {self.condition.describe()}")
        return Status.FAILURE


class Monitor(PreCheckDecorator):
    """Condition monitor (paper 000, Sec. 3.2): abort_if -> FAILURE, succeed_if -> SUCCESS, else the child.

    Conditions are checked before every tick of the child, in order, abort_if first. The verdict and
    the condition's reason (with measured values) go to the trace. After an abort the controller is
    told to hold (in addition to the halted skills' own safe hold).
    """

    def __init__(
        self,
        name: str,
        child: Behaviour,
        abort_if: list[Condition],
        succeed_if: list[Condition],
        ctx: SkillContext,
        events: Events,
        path: str,
    ) -> None:
        super().__init__(name, child, ctx, events, path)
        self.abort_if, self.succeed_if = abort_if, succeed_if
        self._checks = (
            ("abort", ConditionList(abort_if), Status.FAILURE),
            ("succeed", ConditionList(succeed_if), Status.SUCCESS),
        )
        self.last_verdict = ""

    def initialise(self) -> None:
        for condition in (*self.abort_if, *self.succeed_if):
            condition.reset()

    def verdict(self) -> Status | None:
        for verdict, conditions, status in self._checks:
            condition = conditions.first_holding(self.ctx)
            if condition is not None:
                reason = condition.reason(self.ctx)
                self.last_verdict = f"{verdict}: {reason}"
                self.events.emit(
                    "monitor", self.path, verdict=verdict, condition=condition.describe(), reason=reason
                )
                return status
        return None

    def on_verdict(self, verdict: Status) -> None:
        """On abort the monitor itself commands a safe hold, whatever the halted subtree did (also when
        it aborts on its first tick, before the child ran)."""
        if verdict == Status.FAILURE and self.ctx.controller is not None:
            self.ctx.controller.hold()
