"""What a task says about the fsm tree `hybridtree segment` writes from its demonstrations.

Segmentation (`skills.learning.segmentation`) finds states with a frame and variables of interest;
the state models say whether a state reaches an attractor ("reach") or works in contact
("contact"). Which skill plays each kind, what runs before the fsm (locating the objects whose
frames the states use), what runs after the learned states (e.g. releasing the object), the tree
parameters a person edits and the transitions of a contact state are the task's: its package
declares an `FsmRecipe` as `RECIPE` in the module named by `Task.segmentation`.

Placeholders in node and transition values: "$frame" (an object frame's name), "$next" (the state
after this one), "$self" (this state).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class TreeParam:
    """A tree parameter (`params.NAME`): its value and the comment written next to it."""

    value: Any
    comment: str


@dataclass(frozen=True)
class FsmRecipe:
    """tree_name, scene, mode: the tree's name, scene and default controller mode.
    skills: state kind ("reach", "contact") -> the skill playing it; stiffness_N_m: kind -> the
    translational stiffness written into the state (a person edits it).
    prelude: nodes before the fsm, one per object frame ("$frame" replaced by its name).
    record: (key, value) of a blackboard record set just before the fsm (a contact skill's counters).
    contact_fields: fields added to every contact state's skill (e.g. a force band from params).
    contact_transitions: a contact state's transitions before its generic ones (success -> $next,
        failure -> the failure state), e.g. a loop until a count is reached.
    finale: (state name, node) of a state after the learned ones, or None.
    abort_if: conditions of a monitor around the fsm (none: no monitor).
    params: the tree parameters."""

    tree_name: str
    scene: str
    mode: str
    skills: Mapping[str, str]
    stiffness_N_m: Mapping[str, float] = field(default_factory=dict)
    prelude: tuple[Mapping[str, Any], ...] = ()
    record: tuple[str, Any] | None = None
    contact_fields: Mapping[str, Any] = field(default_factory=dict)
    contact_transitions: tuple[Mapping[str, Any], ...] = ()
    finale: tuple[str, Mapping[str, Any]] | None = None
    abort_if: tuple[Any, ...] = ()
    params: Mapping[str, TreeParam] = field(default_factory=dict)
    header: str = ""
    """Comment lines at the top of the written tree (what the task is, how to run it)."""
