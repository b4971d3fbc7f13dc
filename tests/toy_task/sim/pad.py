"""The toy pad: a static box whose contact force with the tool the simulator reports (ground truth)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim.objects import BuildContext, add_box, register_object


@dataclass(frozen=True)
class PadParams:
    name: str = "pad"
    pos_m: tuple[float, float, float] = (0.307, 0.0, 0.40)
    size_m: tuple[float, float, float] = (0.2, 0.2, 0.06)


@register_object("toy_pad", PadParams)
def build_pad(ctx: BuildContext, p: PadParams) -> None:
    add_box(ctx.world, p.name, np.array(p.size_m) / 2.0, p.pos_m, (0.3, 0.6, 0.3, 1.0))
    peak = {"N": 0.0}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData):
        pad = model.geom(p.name).id
        force = np.zeros(6)

        def track(model: mujoco.MjModel, data: mujoco.MjData) -> None:
            for i in range(data.ncon):
                if pad in (data.contact[i].geom1, data.contact[i].geom2):
                    mujoco.mj_contactForce(model, data, i, force)
                    peak["N"] = max(peak["N"], abs(float(force[0])))

        return track

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(lambda model, data: lambda model, data: {"pad_force_max_N": peak["N"]})
