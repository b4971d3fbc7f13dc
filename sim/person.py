"""An on-site person: a scripted hand pushing the tool (the layup collaboration mode's person, the
scalpel task's bumped arm).

Scene entry: `{type: onsite_person, start_s: 2.0, duration_s: 1.5, force_N: [10, 0, 0], ramp_s: 0.1}`.
From `start_s` the person pushes the tool at its TCP with `force_N` (base frame), ramped up and down
over `ramp_s` (a hand does not apply a force step), for `duration_s`. With `start_x_m` the push
starts instead when the TCP first reaches x >= start_x_m (base frame), e.g. at a point of a cut.
The wrist sensor measures the push like any force on the tool; the recorded F_contact does not
include it (the backend adds the forces of hooks whose class defines `force_world_N`, the contact
models; this hook's is an instance attribute).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim.objects import BuildContext, register_object


@dataclass(frozen=True)
class PersonParams:
    name: str = "onsite_person"
    start_s: float = 2.0
    duration_s: float = 1.5
    force_N: tuple[float, float, float] = (10.0, 0.0, 0.0)
    ramp_s: float = 0.1
    start_x_m: float | None = None

    def __post_init__(self) -> None:
        if self.duration_s <= 0.0 or self.ramp_s < 0.0 or 2.0 * self.ramp_s > self.duration_s:
            raise ValueError("onsite_person: need duration_s > 0 and 0 <= ramp_s <= duration_s / 2")


class PersonPush:
    """Step hook applying the person's push at the TCP (`force_world_N`: the force this step)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, p: PersonParams) -> None:
        self.p = p
        self.tool_body = model.body("tool").id
        self.tcp_site = model.site("tcp").id
        self.force = np.asarray(p.force_N, dtype=float)
        self.force_world_N = np.zeros(3)
        self.start_s = p.start_s if p.start_x_m is None else None
        """When the push starts (s; None until the TCP reaches `start_x_m`)."""
        self._wrench = np.zeros(6)
        self._applied = np.zeros(6)
        """The wrench this hook added to the tool body's `xfrc_applied` last step."""

    def level(self, t_s: float) -> float:
        """0..1: the push's profile at time t_s."""
        p = self.p
        if self.start_s is None:
            return 0.0
        s = t_s - self.start_s
        if s <= 0.0 or s >= p.duration_s:
            return 0.0
        if p.ramp_s <= 0.0:
            return 1.0
        return min(1.0, s / p.ramp_s, (p.duration_s - s) / p.ramp_s)

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self.start_s is None and data.site_xpos[self.tcp_site][0] >= self.p.start_x_m:
            self.start_s = float(data.time)
        k = self.level(float(data.time))
        self.force_world_N = k * self.force
        wrench = self._wrench
        wrench[:] = 0.0
        if k != 0.0:
            r = data.site_xpos[self.tcp_site] - data.xipos[self.tool_body]
            wrench[:3] = self.force_world_N
            wrench[3:] = np.cross(r, self.force_world_N)
        # replace this hook's share of the tool's applied wrench, keep the other hooks' (a contact model's)
        applied = data.xfrc_applied[self.tool_body]
        applied[:] = (applied - self._applied) + wrench
        self._applied[:] = wrench


@register_object("onsite_person", PersonParams)
def build_person(ctx: BuildContext, p: PersonParams) -> None:
    ctx.step_hook_factories.append(lambda model, data: PersonPush(model, data, p))
