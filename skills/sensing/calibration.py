"""The camera calibration file the detect and cutting skills read, and its check at validation.

The file is the skill's `calibration` parameter, else the run's `params.calibration`, else the one
shipped for the tree's scene (`perception/calibration/SCENE.yaml`). A relative path is relative to
the working directory, when the tree is validated as when the skill opens it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from skills.base import Param, ParamProblem

CALIBRATION_PARAM = Param("calibration", "str", default="",
                          doc="camera calibration file (default: the one shipped for the tree's scene)")


def calibration_path(value: str, params: Mapping[str, Any], scene: str | None) -> Path:
    """The calibration file a skill reads (see the module doc); ValueError if there is none to read."""
    from perception.calibration.file import default_calibration_path

    path = value or params.get("calibration")
    if not path:
        if scene is None:
            raise ValueError("no camera calibration: the tree names no scene to take the shipped one from "
                             "(give `calibration: FILE` or the tree's `scene:`)")
        path = default_calibration_path(scene)
    if not isinstance(path, str | Path):
        raise ValueError(f"params.calibration must be a file name, got {path!r}")
    return Path(path)


def load(value: str, params: Mapping[str, Any], scene: str | None):
    """The `perception.calibration.file.CameraCalibration` a skill uses; ValueError saying what to fix."""
    from perception.calibration.file import load_calibration

    return load_calibration(calibration_path(value, params, scene))


def check_calibration(values: Mapping[str, Any], params: Mapping[str, Any],
                      scene: str | None) -> list[ParamProblem]:
    """For `Skill.check`: the leaf's calibration file exists and reads as a calibration."""
    value = values.get("calibration", "")
    source = " (from the tree's params.calibration)" if not value and params.get("calibration") else ""
    try:
        from perception.calibration.file import calibration_problems, read_calibration_file

        path = calibration_path(value, params, scene)
        wrong = calibration_problems(read_calibration_file(path))
        if wrong:
            return [ParamProblem("calibration", f"implausible camera calibration: {message}{source}",
                                 "regenerate it with `hybridtree calibrate`", file=str(path), key_path=keys)
                    for keys, message in wrong]
        load(value, params, scene)
    except (TypeError, ValueError) as exc:  # TypeError: a YAML file whose values have the wrong types
        hint = ("a relative path is relative to the folder hybridtree runs in; without `calibration` "
                "the file shipped for the tree's scene is used") if scene else ""
        return [ParamProblem("calibration", f"{exc}{source}", hint)]
    return []
