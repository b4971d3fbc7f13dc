"""Test-double skills for the executive's tests: scripted stand-ins registered under fake_* names.

They exercise the real skill-leaf machinery (parameter resolution, lifecycle, controller hold on
halt) without any physics.
"""

from __future__ import annotations

from skills.base import Param, Skill, Status, register_skill


@register_skill
class FakeDetect(Skill):
    """Writes a detection (class, width, cut point) to the blackboard key named by `out`."""

    name = "fake_detect"
    doc = "Test double: writes a fixed detection to the blackboard."
    params = (
        Param("out", "key", "target", "blackboard key written"),
        Param(
            "label", "str", "carrot", "class written", choices=("carrot", "potato", "cucumber", "eggplant")
        ),
        Param("width_m", "float", 0.03, "object width", unit="m", min=0.0, max=0.5),
    )
    writes = ("out",)

    def update(self) -> Status:
        self.ctx.blackboard.set(
            self.p["out"],
            {"class": self.p["label"], "width_m": self.p["width_m"], "cut_point": [0.5, 0.0, 0.1]},
        )
        return Status.SUCCESS


@register_skill
class FakeMove(Skill):
    """Sends one reference per tick for `duration_s` of run time, then SUCCESS."""

    name = "fake_move"
    doc = "Test double: moves towards `to` for a fixed run time."
    params = (
        Param("to", "vec3", (0.5, 0.0, 0.3), "target position", unit="m", ref=True),
        Param("offset", "vec3", (0.0, 0.0, 0.0), "offset added to the target", unit="m"),
        Param("duration_s", "float", 0.05, "how long the move takes", unit="s", min=0.0, max=100.0),
        Param("stiffness_N_m", "float", 800.0, "translational stiffness", unit="N/m", min=0.0, max=5000.0),
    )

    def initialise(self) -> None:
        self.start_s = self.ctx.clock.now_s()

    def update(self) -> Status:
        if self.ctx.controller is not None:
            self.ctx.controller.set_reference(("move", tuple(self.p["to"])))
        done = self.ctx.clock.now_s() - self.start_s >= self.p["duration_s"] - 1e-9
        return Status.SUCCESS if done else Status.RUNNING


@register_skill
class FakeCut(Skill):
    """Runs `ticks` ticks then returns `result`; records its lifecycle for assertions."""

    name = "fake_cut"
    doc = "Test double: a cutting skill with a scripted outcome."
    params = (
        Param("model", "str", "cutting/slice", "model name (not loaded)"),
        Param("ticks", "int", 3, "ticks before finishing", min=1),
        Param("result", "str", "success", "outcome", choices=("success", "failure")),
    )
    log: list[str] = []

    def initialise(self) -> None:
        self.count = 0
        FakeCut.log.append("initialise")

    def update(self) -> Status:
        self.count += 1
        if self.count < self.p["ticks"]:
            return Status.RUNNING
        if self.p["result"] == "failure":
            self.reason = "scripted cut failure"
            return Status.FAILURE
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        FakeCut.log.append(f"terminate:{new_status.name}")
        super().terminate(new_status)


@register_skill
class FakePress(Skill):
    """Presses down to a required depth (declares a required parameter for validation tests)."""

    name = "fake_press"
    doc = "Test double: a skill with a required parameter."
    params = (Param("depth_m", "float", doc="press depth", unit="m", min=0.0, max=0.1),)

    def update(self) -> Status:
        return Status.SUCCESS
