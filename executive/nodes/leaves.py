"""Leaf behaviours: skill leaves, conditions, blackboard writes and run-clock waits."""

from __future__ import annotations

from typing import Any

from py_trees.behaviour import Behaviour
from py_trees.common import Status

from executive.blackboard import Ref
from executive.conditions import Condition
from executive.events import Events
from skills.base import Skill, SkillContext


class SkillLeaf(Behaviour):
    """Runs a registered skill: parameters resolved from the blackboard at start, then its lifecycle.

    RUNNING/SUCCESS/FAILURE come from `Skill.update`. FAILURE also if a referenced blackboard value is
    missing at start. On halt (INVALID) the skill's terminate leaves the controller in a safe hold.
    """

    def __init__(
        self,
        name: str,
        skill: type[Skill],
        values: dict[str, Any],
        ctx: SkillContext,
        events: Events,
        path: str,
    ) -> None:
        super().__init__(name)
        self.skill_type, self.values, self.ctx, self.events, self.path = skill, values, ctx, events, path
        self.skill: Skill | None = None
        self.start_problem = ""

    def initialise(self) -> None:
        params, missing = {}, []
        for key, value in self.values.items():
            if isinstance(value, Ref):
                value = self.ctx.blackboard.get(value.key)
                if value is None:
                    missing.append(f"{key} <- {self.values[key].key}")
            params[key] = value
        self.start_problem = f"blackboard value missing: {', '.join(missing)}" if missing else ""
        self.skill = None if missing else self.skill_type(self.ctx, params)
        if self.skill is not None:
            self.skill.initialise()

    def update(self) -> Status:
        if self.skill is None:
            self.events.emit("skill_failed", self.path, reason=self.start_problem)
            return Status.FAILURE
        status = self.skill.update()
        if status == Status.FAILURE:
            self.events.emit(
                "skill_failed", self.path, reason=self.skill.reason or f"{self.skill_type.name} failed"
            )
        return status

    def terminate(self, new_status: Status) -> None:
        skill, self.skill = self.skill, None
        if skill is not None:
            skill.terminate(new_status)
            if new_status == Status.INVALID:
                # `cause`, not `reason`: the failure reasons of strategies and runs stay their own
                self.events.emit("halted", self.path, cause=self.events.cause_of_halt())


class ConditionLeaf(Behaviour):
    """SUCCESS when the condition holds, FAILURE otherwise."""

    def __init__(self, name: str, condition: Condition, ctx: SkillContext, events: Events, path: str) -> None:
        super().__init__(name)
        self.condition, self.ctx, self.events, self.path = condition, ctx, events, path

    def initialise(self) -> None:
        self.condition.reset()

    def update(self) -> Status:
        return Status.SUCCESS if self.condition.holds(self.ctx) else Status.FAILURE


class SetValue(Behaviour):
    """Writes `value` to blackboard `key`; SUCCESS."""

    def __init__(self, name: str, key: str, value: Any, ctx: SkillContext) -> None:
        super().__init__(name)
        self.key, self.value, self.ctx = key, value, ctx

    def update(self) -> Status:
        self.ctx.blackboard.set(self.key, self.value)
        return Status.SUCCESS


class Wait(Behaviour):
    """RUNNING until `seconds` of run-clock time have passed since start, then SUCCESS."""

    def __init__(self, name: str, seconds: float, ctx: SkillContext) -> None:
        super().__init__(name)
        self.seconds, self.ctx = seconds, ctx
        self.start_s = 0.0

    def initialise(self) -> None:
        self.start_s = self.ctx.clock.now_s()

    def update(self) -> Status:
        elapsed = self.ctx.clock.now_s() - self.start_s
        return Status.SUCCESS if elapsed >= self.seconds - 1e-9 else Status.RUNNING
