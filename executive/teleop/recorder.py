"""A teleoperation session written as a demonstration (DESIGN.md format) plus its device inputs.

`DIR/NAME.npz`: t, x (the commanded pose's position: the impedance equilibrium the operator
demonstrates; in contact the tool's measured position differs from it by K^-1 F), q (commanded
orientation), K (translational stiffness in force), F (the estimated external force on the tool),
meta (task, object, source "teleop:DEVICE", tree, scene, seed, the run's initial blackboard as
`object_values`, the measured positions' deviation from the commanded ones). `DIR/NAME.inputs.npz`:
the device's input per tick, which `--device script --script DIR/NAME.inputs.npz` replays.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from executive.teleop.loop import TeleopRecord
from executive.teleop.script import save_inputs
from skills.learning.demonstration import Demonstration, save_demonstration


def write_recording(record: TeleopRecord, folder: str | Path, name: str, meta: dict[str, Any]) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    x = np.array(record.x)
    measured = np.array(record.x_measured)
    demo = Demonstration(
        t=np.array(record.t),
        x=x,
        q=np.array(record.q),
        K=np.array(record.K),
        F=np.array(record.F),
        meta={
            **meta,
            "x_is": "commanded pose (impedance equilibrium)",
            "measured_deviation_max_m": float(np.linalg.norm(measured - x, axis=1).max()),
            "modes": sorted(set(record.mode)),
        },
    )
    path = save_demonstration(demo, folder / f"{name}.npz")
    save_inputs(folder / f"{name}.inputs.npz", record.inputs)
    return path
