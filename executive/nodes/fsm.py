"""The finite-state machine node (paper 003, Sec. III-C): states run nodes, transitions advance them.

Each tick in state S: first the condition-only transitions of S (`if:` without `on:`) are checked in
order, and the first that holds halts S's node and moves to its target. Otherwise S's node ticks;
when it returns SUCCESS or FAILURE, the first transition with the matching `on:` (and its `if:`, if
given) is taken. Entering a final state ends the FSM with that state's status; a finished node with
no matching transition is a FAILURE. A new state's node starts on the next tick.
"""

from __future__ import annotations

from collections.abc import Iterator

from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.composites import Composite

from executive.events import Events
from executive.language import StateSpec
from skills.base import SkillContext


class FiniteStateMachine(Composite):
    def __init__(
        self,
        name: str,
        states: dict[str, StateSpec],
        nodes: dict[str, Behaviour],
        initial: str,
        ctx: SkillContext,
        events: Events,
        path: str,
    ) -> None:
        super().__init__(name, list(nodes.values()))
        self.states, self.nodes, self.initial = states, nodes, initial
        self.ctx, self.events, self.path = ctx, events, path
        self.state = initial
        self.visited: list[str] = []

    def _enter(self, state: str, reason: str, previous: str | None) -> Status:
        self.state = state
        self.visited.append(state)
        for transition in self.states[state].transitions:
            if transition.condition is not None:
                transition.condition.reset()
        self.events.emit(
            "fsm_transition", self.path, **({"from": previous} if previous else {}), to=state, why=reason
        )
        final = self.states[state].final
        if final is None:
            return Status.RUNNING
        return Status.SUCCESS if final == "success" else Status.FAILURE

    def _finish(self, status: Status) -> Iterator[Behaviour]:
        if status == Status.RUNNING:
            self.status = Status.RUNNING
        else:
            self.stop(status)
        yield self

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING:
            for child in self.children:
                if child.status != Status.INVALID:
                    child.stop(Status.INVALID)
            self.visited = []
            self.initialise()
            status = self._enter(self.initial, "initial state", None)
            if status != Status.RUNNING:
                yield from self._finish(status)
                return
        state = self.states[self.state]
        for transition in state.transitions:
            if transition.on is None and transition.condition.holds(self.ctx):
                node = self.nodes[self.state]
                if node.status == Status.RUNNING:
                    node.stop(Status.INVALID)
                reason = transition.condition.reason(self.ctx)
                yield from self._finish(self._enter(transition.to, reason, state.name))
                return
        node = self.nodes[self.state]
        self.current_child = node
        yield from node.tick()
        if node.status == Status.RUNNING:
            yield from self._finish(Status.RUNNING)
            return
        outcome = "success" if node.status == Status.SUCCESS else "failure"
        for transition in state.transitions:
            if transition.on == outcome and (
                transition.condition is None or transition.condition.holds(self.ctx)
            ):
                yield from self._finish(
                    self._enter(transition.to, f"{state.name} returned {outcome}", state.name)
                )
                return
        self.events.emit(
            "fsm_stuck",
            self.path,
            reason=f"state '{state.name}' returned {outcome} and no transition handles it",
        )
        yield from self._finish(Status.FAILURE)
