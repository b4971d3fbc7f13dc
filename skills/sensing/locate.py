"""The `locate` skill: an object's frame from its ArUco marker in the camera image.

On its first tick it takes one RGB-D frame from `ctx.camera`, finds the marker of the object named by
`marker` (`perception.object_markers`: which marker each object carries and where), computes its pose
with the calibration file (`calibration`, default: the one shipped for the tree's scene; never the
simulator's camera pose) and writes to the blackboard key `out` the object's frame as a mapping
{rotation: 3x3 list (columns = the frame's axes in the base frame), translation: 3 list}.
SUCCESS when written; FAILURE with a reason when there is no camera or the marker is not seen.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from skills.base import Param, ParamProblem, Skill, Status, register_skill
from skills.sensing import calibration


@register_skill
class Locate(Skill):
    name = "locate"
    doc = "Locate an object's frame from its ArUco marker in the camera image; write it to `out`."
    params = (
        Param("marker", "str", doc="the object whose marker to find (e.g. grater, bowl)"),
        Param("out", "key", doc="blackboard key the frame {rotation, translation} is written to"),
        calibration.CALIBRATION_PARAM,
    )
    writes = ("out",)
    record_fields = {"out": ("rotation", "translation")}

    @classmethod
    def check(cls, values: Mapping[str, Any], params: Mapping[str, Any],
              scene: str | None = None) -> list[ParamProblem]:
        """The marker is a known object marker and the calibration file reads, before the run."""
        from perception.object_markers import OBJECT_MARKERS

        problems = calibration.check_calibration(values, params, scene)
        marker = values.get("marker")
        if isinstance(marker, str) and marker not in OBJECT_MARKERS:
            problems.append(ParamProblem("marker", f"no object marker called '{marker}'",
                                         "known markers: " + ", ".join(OBJECT_MARKERS)))
        return problems

    def initialise(self) -> None:
        self._done: Status | None = None

    def _locate(self) -> Status:
        from perception.object_markers import locate_object, object_marker

        cam = self.ctx.camera
        if cam is None:
            self.reason = "no camera in this run (the scene has none)"
            return Status.FAILURE
        try:
            cal = calibration.load(self.p.get("calibration", ""), self.ctx.params, self.ctx.scene)
            marker = object_marker(self.p["marker"])
        except ValueError as exc:
            self.reason = str(exc)
            return Status.FAILURE
        T = locate_object(cam.rgb(), cam.depth_m(), cal.intrinsics, cal.T_robot_camera, marker)
        if T is None:
            self.reason = f"the {marker.name}'s marker (ArUco id {marker.spec.marker_id}) is not in view"
            return Status.FAILURE
        self.ctx.blackboard.set(self.p["out"], {"rotation": T[:3, :3].tolist(),
                                                "translation": T[:3, 3].tolist()})
        return Status.SUCCESS

    def update(self) -> Status:
        if self._done is None:
            self._done = self._locate()
        return self._done
