"""The `detect` skill: look at the board, find the objects, write what the tree needs to the blackboard.

On its first tick it takes one RGB-D frame from `ctx.camera`, runs the detector chosen by `detector`
(YAML mapping, see `perception.detection.config`; classical by default) with the calibration file
(`calibration`, default: the file shipped for the default scene; never the simulator's camera pose),
and writes to the blackboard key `out` a mapping for the best detection of the requested class:

    class, confidence, centre_m, yaw_rad, size_m, box_px, box_board_m,
    cut_point (the middle cutting point, robot frame), cut_quat_wxyz (cutting pose orientation),
    cut_pose {position_m, orientation_wxyz}, cutting_points_m, cutting_poses, cutting_direction,
    truncated, n_detections

Returns SUCCESS when an object of class `target` ("any" accepts every known class) is found whole;
FAILURE with a reason when the camera is missing, nothing is on the board, only unknown objects or
other classes are seen, or the only match is partly out of view (unless `accept_truncated`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from skills.base import Param, ParamProblem, Skill, Status, register_skill
from skills.sensing import calibration

ANY = "any"

RECORD_FIELDS = (
    "class",
    "confidence",
    "centre_m",
    "yaw_rad",
    "size_m",
    "box_px",
    "box_board_m",
    "cut_point",
    "cut_quat_wxyz",
    "cut_pose",
    "cutting_points_m",
    "cutting_points_px",
    "cutting_poses",
    "cutting_direction",
    "truncated",
    "class_scores",
    "features",
    "n_detections",
)
"""The first-level fields of the mapping `detect` writes (`detection_record`)."""


@register_skill
class Detect(Skill):
    name = "detect"
    doc = "Detect and classify the object on the board; write its box, cutting points and pose to `out`."
    params = (
        Param("target", "str", ANY, doc='class to look for, or "any" (any known class)'),
        Param("out", "key", "target", doc="blackboard key the detection is written to"),
        Param("detector", "mapping", {}, doc="detector configuration (type: classical | yolo_obb, ...)"),
        calibration.CALIBRATION_PARAM,
        Param("accept_truncated", "bool", False, doc="accept an object partly out of view"),
    )
    writes = ("out",)
    record_fields = {"out": RECORD_FIELDS}

    @classmethod
    def check(cls, values: Mapping[str, Any], params: Mapping[str, Any],
              scene: str | None = None) -> list[ParamProblem]:
        """The calibration file, the detector configuration and the target class, before the run."""
        from perception.detection import DETECTOR_TYPES, detector_classes

        problems = calibration.check_calibration(values, params, scene)
        try:
            classes = detector_classes(dict(values.get("detector") or {}))
        except (TypeError, ValueError) as exc:
            hint = f"detector types: {', '.join(DETECTOR_TYPES)}"
            return [*problems, ParamProblem("detector", str(exc), hint)]
        target = values.get("target", ANY)
        if target != ANY and target not in classes:
            problems.append(ParamProblem(
                "target", f"the detector reports no class '{target}'",
                "known classes: " + ", ".join([ANY, *classes]),
            ))
        return problems

    def initialise(self) -> None:
        self._done: Status | None = None

    def _detect(self) -> Status:
        from perception.detection import UNKNOWN, make_detector

        cam = self.ctx.camera
        if cam is None:
            self.reason = "no camera in this run (the scene has none)"
            return Status.FAILURE
        try:
            cal = calibration.load(self.p.get("calibration", ""), self.ctx.params, self.ctx.scene)
            detector = make_detector(dict(self.p.get("detector") or {}), cal)
            detections = detector.detect(cam.rgb(), cam.depth_m())
        except ValueError as exc:
            self.reason = str(exc)
            return Status.FAILURE
        target = self.p.get("target", ANY)
        if not detections:
            self.reason = "nothing detected on the board"
            return Status.FAILURE
        known = [d for d in detections if d.class_name != UNKNOWN]
        matching = [d for d in known if target == ANY or d.class_name == target]
        if not matching:
            seen = ", ".join(sorted({d.class_name for d in detections}))
            self.reason = f"no {'known object' if target == ANY else target} on the board (seen: {seen})"
            return Status.FAILURE
        whole = [d for d in matching if not d.truncated]
        if not whole and not self.p.get("accept_truncated", False):
            self.reason = f"the {matching[0].class_name} is partly out of view; its box cannot be trusted"
            return Status.FAILURE
        best = max(whole or matching, key=lambda d: d.confidence)
        self.ctx.blackboard.set(self.p.get("out", "target"), detection_record(best, len(detections)))
        return Status.SUCCESS

    def update(self) -> Status:
        if self._done is None:
            self._done = self._detect()
        return self._done


def detection_record(d, n_detections: int) -> dict[str, Any]:
    """The blackboard mapping of one detection (plain Python values)."""
    rec = d.as_dict()
    rec["n_detections"] = n_detections
    q = rec["cut_quat_wxyz"]
    rec["cut_pose"] = {"position_m": rec["cut_point"], "orientation_wxyz": q}
    rec["cutting_poses"] = [{"position_m": p, "orientation_wxyz": q} for p in rec["cutting_points_m"] or []]
    return rec
