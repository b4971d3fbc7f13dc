"""The calibration file: the camera pose in the robot frame and its intrinsics, as YAML.

Runs read this file (by default the one shipped for the scene, `perception/calibration/<scene>.yaml`);
they never use the simulator's ground-truth camera pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from perception.camera import CameraIntrinsics
from perception.transforms import make_T, matrix_from_quat_wxyz, quat_wxyz_from_matrix

__all__ = [
    "CameraCalibration",
    "calibration_problems",
    "default_calibration_path",
    "load_calibration",
    "read_calibration_file",
]

_HERE = Path(__file__).resolve().parent


def default_calibration_path(scene: str) -> Path:
    """Where the shipped calibration file of a scene lives."""
    return _HERE / f"{scene}.yaml"


@dataclass(frozen=True)
class CameraCalibration:
    """Result of `hybridtree calibrate`: T_robot_camera (camera frame: x right, y down, z forward)."""

    T_robot_camera: np.ndarray
    intrinsics: CameraIntrinsics
    scene: str = ""
    residual_rms_mm: float = float("nan")
    residual_max_mm: float = float("nan")
    reprojection_rms_px: float = float("nan")
    n_views: int = 0
    T_tool_marker: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        q = quat_wxyz_from_matrix(self.T_robot_camera[:3, :3])
        d = {
            "scene": self.scene,
            "T_robot_camera": {
                "translation_m": [float(x) for x in self.T_robot_camera[:3, 3]],
                "rotation_wxyz": [float(x) for x in q],
            },
            "intrinsics": {
                "width_px": self.intrinsics.width_px,
                "height_px": self.intrinsics.height_px,
                "fx_px": self.intrinsics.fx_px,
                "fy_px": self.intrinsics.fy_px,
                "cx_px": self.intrinsics.cx_px,
                "cy_px": self.intrinsics.cy_px,
            },
            "residual_rms_mm": self.residual_rms_mm,
            "residual_max_mm": self.residual_max_mm,
            "reprojection_rms_px": self.reprojection_rms_px,
            "n_views": self.n_views,
        }
        if self.T_tool_marker is not None:
            d["T_tool_marker"] = {
                "translation_m": [float(x) for x in self.T_tool_marker[:3, 3]],
                "rotation_wxyz": [float(x) for x in quat_wxyz_from_matrix(self.T_tool_marker[:3, :3])],
            }
        if self.extra:
            d["extra"] = self.extra
        return d

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))
        tmp.replace(path)
        return path


def _transform(d: dict, where: str) -> np.ndarray:
    try:
        t = np.asarray(d["translation_m"], dtype=float).reshape(3)
        q = np.asarray(d["rotation_wxyz"], dtype=float).reshape(4)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(
            f"{where}: expected translation_m (3 numbers) and rotation_wxyz (4 numbers): {e}"
        ) from e
    if abs(np.linalg.norm(q) - 1.0) > 1e-3:
        raise ValueError(f"{where}: rotation_wxyz is not a unit quaternion (norm {np.linalg.norm(q):.4f})")
    return make_T(matrix_from_quat_wxyz(q / np.linalg.norm(q)), t)


def _finite(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _transform_problems(d: Any, key: str) -> list[tuple[tuple[str, ...], str]]:
    if not isinstance(d, dict):
        return [((key,), f"{key} must be a mapping with translation_m and rotation_wxyz")]
    found = []
    t, q = d.get("translation_m"), d.get("rotation_wxyz")
    if not isinstance(t, list) or len(t) != 3 or not all(_finite(v) for v in t):
        found.append(((key, "translation_m"), f"{key}.translation_m must be 3 finite numbers in m"))
    if not isinstance(q, list) or len(q) != 4 or not all(_finite(v) for v in q):
        found.append(((key, "rotation_wxyz"), f"{key}.rotation_wxyz must be 4 finite numbers (w x y z)"))
    elif abs(math.sqrt(sum(float(v) ** 2 for v in q)) - 1.0) > 1e-3:
        norm = math.sqrt(sum(float(v) ** 2 for v in q))
        found.append(((key, "rotation_wxyz"), f"{key}.rotation_wxyz is not a rotation: a unit quaternion "
                      f"has norm 1, this one {norm:.4f}"))
    return found


def calibration_problems(d: Any) -> list[tuple[tuple[str, ...], str]]:
    """What makes the parsed calibration file `d` implausible, as (key path, message) pairs: image size
    positive integers, focal lengths positive, principal point inside the image, extrinsics a finite
    translation and a rotation (unit quaternion). Empty for a plausible file."""
    if not isinstance(d, dict):
        return [((), "a calibration file is a mapping with T_robot_camera and intrinsics")]
    found: list[tuple[tuple[str, ...], str]] = []
    intr = d.get("intrinsics")
    if not isinstance(intr, dict):
        found.append((("intrinsics",), "intrinsics must be a mapping (width_px, height_px, fx_px, fy_px, "
                      "cx_px, cy_px)"))
    else:
        for name in ("width_px", "height_px"):
            v = intr.get(name)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 < v <= 100_000:
                found.append((("intrinsics", name), f"intrinsics.{name} must be a positive whole number of "
                              f"pixels, got {v!r:.40}"))
        for name in ("fx_px", "fy_px"):
            v = intr.get(name)
            if not _finite(v) or not v > 0:
                found.append((("intrinsics", name), f"intrinsics.{name} (focal length) must be a positive "
                              f"number of pixels, got {v!r:.40}"))
        for name, size in (("cx_px", "width_px"), ("cy_px", "height_px")):
            v, limit = intr.get(name), intr.get(size)
            if not _finite(v):
                found.append((("intrinsics", name), f"intrinsics.{name} must be a number, got {v!r:.40}"))
            elif _finite(limit) and not 0 <= v <= limit:
                found.append((("intrinsics", name), f"intrinsics.{name} = {v} lies outside the image "
                              f"[0, {limit}]"))
    found += _transform_problems(d.get("T_robot_camera"), "T_robot_camera")
    if "T_tool_marker" in d:
        found += _transform_problems(d["T_tool_marker"], "T_tool_marker")
    return found


def read_calibration_file(path: str | Path) -> Any:
    """The parsed YAML of a calibration file; ValueError when it is missing, not a regular file, too
    big (1 MiB) or not YAML."""
    path = Path(path)
    if not path.exists():
        raise ValueError(
            f"calibration file {path} not found; create it with `hybridtree calibrate --out {path}`"
        )
    if not path.is_file():
        raise ValueError(f"calibration file {path} is not a regular file (a folder or a device); give the "
                         "path of a file written by `hybridtree calibrate`")
    if path.stat().st_size > 1 << 20:
        raise ValueError(f"calibration file {path} is larger than 1 MiB; it is not a calibration file")
    try:
        # libyaml's parser where PyYAML has it (the same safe constructor; 8x faster on this file)
        loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
        return yaml.load(path.read_text(encoding="utf-8"), Loader=loader)
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as e:
        raise ValueError(f"{path}: not a calibration file ({e}); regenerate it with `hybridtree calibrate`") \
            from None


def load_calibration(path: str | Path) -> CameraCalibration:
    """Read a calibration file; a missing, malformed or implausible file raises ValueError saying what
    to fix."""
    path = Path(path)
    d = read_calibration_file(path)
    wrong = calibration_problems(d)
    if wrong:
        raise ValueError(f"{path}: not a calibration file a run can use: "
                         + "; ".join(message for _, message in wrong)
                         + "; regenerate it with `hybridtree calibrate`")
    try:
        intr = CameraIntrinsics(
            **{k: d["intrinsics"][k] for k in ("width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px")}
        )
        T_rc = _transform(d["T_robot_camera"], f"{path}: T_robot_camera")
    except (KeyError, TypeError, yaml.YAMLError) as e:
        raise ValueError(
            f"{path}: not a calibration file ({e}); regenerate it with `hybridtree calibrate`"
        ) from e
    T_tm = _transform(d["T_tool_marker"], f"{path}: T_tool_marker") if "T_tool_marker" in d else None
    return CameraCalibration(
        T_robot_camera=T_rc,
        intrinsics=intr,
        scene=str(d.get("scene", "")),
        residual_rms_mm=float(d.get("residual_rms_mm", float("nan"))),
        residual_max_mm=float(d.get("residual_max_mm", float("nan"))),
        reprojection_rms_px=float(d.get("reprojection_rms_px", float("nan"))),
        n_views=int(d.get("n_views", 0)),
        T_tool_marker=T_tm,
        extra=dict(d.get("extra", {}) or {}),
    )
