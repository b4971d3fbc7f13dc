"""The calibration file: the camera pose in the robot frame and its intrinsics, as YAML.

Runs read this file (by default the one shipped for the scene, `perception/calibration/<scene>.yaml`);
they never use the simulator's ground-truth camera pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from perception.camera import CameraIntrinsics
from perception.transforms import make_T, matrix_from_quat_wxyz, quat_wxyz_from_matrix

__all__ = ["CameraCalibration", "default_calibration_path", "load_calibration"]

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


def load_calibration(path: str | Path) -> CameraCalibration:
    """Read a calibration file; a missing or malformed file raises ValueError saying what to fix."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(
            f"calibration file {path} not found; create it with `hybridtree calibrate --out {path}`"
        )
    try:
        d = yaml.safe_load(path.read_text())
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
