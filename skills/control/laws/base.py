"""The control-law interface: what a law gets from the controller host and what it returns.

The host (`skills.control.controller.ImpedanceController`) takes references, smooths them, picks the
stiffness (a stiffness source) and enforces the torque and torque-rate limits; a law only turns the
smoothed reference into joint torques, once per control period:

    class MyLaw(ControlLaw):
        name = "mine"                       # `controller: {law: mine}` / a mode's law; settings key

        @dataclass(frozen=True)
        class Config(Settings):             # `controller: {mine: {gain_1_s: 10.0}}`
            gain_1_s: float = number(10.0, gt=0.0)

        def reset(self, q): ...             # the backend (re)starts the loop at joints q
        def compute(self, q, dq): ...       # -> tau (N m), before the safety limits

    register_law(MyLaw)

A law reads `self.context`: the arm model, the dynamics terms (`dynamics.update(q, dq)` is the law's
to call, so it can skip what it does not need), the smoothed reference (`reference`: pose, twist,
stiffness K, feed-forward wrench and acceleration) and the per-reference `targets` (damping ratio,
null-space posture, stiffness peak ratio).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from skills.control.dynamics import ArmDynamics, ArmModel
from skills.control.safety import ReferenceSmoother
from skills.control.settings import NoSettings, Settings


@dataclass
class ReferenceTargets:
    """What the host takes from the latest reference besides the smoothed pose and stiffness."""

    posture_q: np.ndarray
    """Null-space posture (rad), within the joint limits; mid-range when the reference has none."""
    posture_list: list[float] = field(default_factory=list)
    """`posture_q` as Python floats (per-step arithmetic on 7 joints is cheaper that way)."""
    damping_ratio: float = 1.0
    stiffness_peak_ratio: float | None = None
    """Current / peak translational stiffness level of the skill's profile (None: unknown)."""
    damping_translational: np.ndarray | None = None
    """Explicit 3x3 translational damping (N s/m) from the reference, or None (designed damping)."""
    desired_force_N: np.ndarray | None = None
    """External force the reference asks for (3, base frame; None: the reference gives none)."""
    force_min_N: np.ndarray | None = None
    force_max_N: np.ndarray | None = None
    """Per-axis bounds on that force (None: unbounded)."""
    selection_lambda: np.ndarray | None = None
    """Per-axis stiffness weight lambda in [0, 1] along `selection_frame_R` (None: 1 on every axis)."""
    selection_frame_R: np.ndarray | None = None
    """Selection frame (3x3 rotation, columns = axes in the base frame; None: the base frame)."""

    def __post_init__(self) -> None:
        self.set_posture(self.posture_q)

    def set_posture(self, posture_q: np.ndarray) -> None:
        self.posture_q = posture_q
        self.posture_list = posture_q.tolist()


@dataclass
class LawContext:
    """Everything the host shares with its law."""

    arm: ArmModel
    dynamics: ArmDynamics
    reference: ReferenceSmoother
    targets: ReferenceTargets
    dt_s: float


class ControlLaw(ABC):
    """One control law; see the module doc for the contract."""

    name: ClassVar[str]
    Config: ClassVar[type[Settings]] = NoSettings
    applies_stiffness: ClassVar[bool] = True
    """Whether the law applies the mode's stiffness (only such laws may be `controller.law`)."""
    requires: ClassVar[tuple[str, ...]] = ()
    """`ImpedanceReference` fields some skill of a tree must fill for the law to do its job (tree
    validation refuses the mode otherwise; skills declare what they fill in `Skill.reference_fields`)."""
    channels: ClassVar[dict[str, tuple[int, ...]]] = {}
    """Extra timeseries channels the law records (name -> shape of one row), filled by `record`."""

    def __init__(self, context: LawContext, config: Settings) -> None:
        self.context = context
        self.config = config

    @abstractmethod
    def reset(self, q: np.ndarray) -> None:
        """Forget the law's state: the loop (re)starts at joints `q` (the host has updated the dynamics)."""

    @abstractmethod
    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Joint torques (N m) for this control period, before saturation and rate limiting: a new
        array each call, which the host limits in place and keeps as the command."""

    def record(self, rows: dict[str, np.ndarray], i: int) -> None:
        """Write row `i` of each of `channels` (called after `compute` when the backend records)."""
        return None

    def applied_stiffness_N_m(self) -> np.ndarray:
        """The translational stiffness the tool sees (3x3, base frame) at the last step: a static
        force F at the tool deflects it by the inverse of this times F. Default: the mode's stiffness
        (a law that applies it as it is); laws that shape it (e.g. a joint-range bound) say otherwise.
        NaN where the law has no stiffness (position control)."""
        return self.context.reference.K[:3, :3]
