"""The `collaborate` skill: the collaboration mode of paper 001 (section 5.7) from the tree.

Holds the pose the tool has when it starts, with zero stiffness along the chosen base axes
(`free_axes`) and the impedance of the other axes unchanged, for `duration_s`: an on-site person
moves the tool freely along the free axes (resisted only by `free_damping_N_s_m`, so it does not
drift on after the push) while the robot keeps the others. Writes `out`: the displacement (m) along
each base axis at the end, and the largest deviation along the held axes. SUCCESS after duration_s.
"""

from __future__ import annotations

import numpy as np

from skills.base import Param, Skill, Status, register_skill
from skills.control.reference import ImpedanceReference
from skills.layup.impedance_params import impedance_params

_AXES = {"x": 0, "y": 1, "z": 2}


@register_skill
class Collaborate(Skill):
    name = "collaborate"
    doc = ("Hold the pose with zero stiffness along free_axes (base frame) for an on-site person, "
           "for duration_s.")
    params = (
        Param("free_axes", "strs", default=["x"], doc="base axes with zero stiffness: any of x, y, z"),
        Param("duration_s", "float", default=5.0, unit="s", min=0.0, doc="how long the mode lasts"),
        *impedance_params(
            "stiffness of the held axes (x, y, z; the free ones are set to 0)",
            "damping along x, y, z (paper 001 Table 1); free axes keep theirs",
            "rotational stiffness (the orientation stays autonomous)",
        ),
        Param("out", "key", default="collaboration", doc="blackboard key of the displacement record"),
    )
    writes = ("out",)
    record_fields = {"out": ("displacement_m", "held_deviation_max_m")}

    @classmethod
    def check(cls, values, params, scene=None):
        from skills.params import ParamProblem

        bad = [a for a in values.get("free_axes", []) if a not in _AXES]
        return [ParamProblem("free_axes", f"unknown axis {b!r} (use x, y or z)") for b in bad]

    def initialise(self) -> None:
        state = self.ctx.robot.state()
        self.home = np.asarray(state.tool_position_m, dtype=float).copy()
        self.q = np.asarray(state.tool_orientation_wxyz, dtype=float).copy()
        K = np.array(self.p["stiffness_N_m"], dtype=float)
        self.free = [_AXES[a] for a in self.p["free_axes"]]
        K[self.free] = 0.0
        self.K = np.diag(K)
        self.D = np.diag(np.array(self.p["damping_N_s_m"], dtype=float))
        self.t0 = self.ctx.clock.now_s()
        self.held_max = 0.0
        self._send()

    def _send(self) -> None:
        self.ctx.controller.set_reference(
            ImpedanceReference(
                position_m=self.home,
                orientation_wxyz=self.q,
                stiffness_translational_N_m=self.K,
                stiffness_rotational_Nm_rad=np.eye(3) * self.p["stiffness_rot_Nm_rad"],
                damping_translational_N_s_m=self.D,
            )
        )

    def update(self) -> Status:
        x = np.asarray(self.ctx.robot.state().tool_position_m, dtype=float)
        d = x - self.home
        held = [i for i in range(3) if i not in self.free]
        if held:
            self.held_max = max(self.held_max, float(np.abs(d[held]).max()))
        self.ctx.blackboard.set(
            self.p["out"], {"displacement_m": d.tolist(), "held_deviation_max_m": self.held_max}
        )
        if self.ctx.clock.now_s() - self.t0 >= self.p["duration_s"]:
            return Status.SUCCESS
        return Status.RUNNING
