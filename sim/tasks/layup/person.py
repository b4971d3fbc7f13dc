"""The on-site person of the collaboration mode: a scripted hand pushing the tool.

Scene entry: `{type: onsite_person, start_s: 2.0, duration_s: 1.5, force_N: [10, 0, 0], ramp_s: 0.1}`.
From `start_s` the person pushes the tool at its TCP with `force_N` (base frame), ramped up and down
over `ramp_s` (a hand does not apply a force step), for `duration_s`. The force is part of the
recorded contact force (ground truth); the wrist sensor measures it like any contact.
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

    def level(self, t_s: float) -> float:
        """0..1: the push's profile at time t_s."""
        p = self.p
        s = t_s - p.start_s
        if s <= 0.0 or s >= p.duration_s:
            return 0.0
        if p.ramp_s <= 0.0:
            return 1.0
        return min(1.0, s / p.ramp_s, (p.duration_s - s) / p.ramp_s)

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        k = self.level(float(data.time))
        self.force_world_N = k * self.force
        if k == 0.0:
            data.xfrc_applied[self.tool_body] = 0.0
            return
        r = data.site_xpos[self.tcp_site] - data.xipos[self.tool_body]
        data.xfrc_applied[self.tool_body, :3] = self.force_world_N
        data.xfrc_applied[self.tool_body, 3:] = np.cross(r, self.force_world_N)


@register_object("onsite_person", PersonParams)
def build_person(ctx: BuildContext, p: PersonParams) -> None:
    ctx.step_hook_factories.append(lambda model, data: PersonPush(model, data, p))
