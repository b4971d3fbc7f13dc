"""Object frames from ArUco markers printed on objects: which marker each object carries, where it
sits on the object, and the object's frame located from one RGB-D image.

An object marker is a `MarkerSpec` plus `T_object_marker`, the marker frame (OpenCV marker axes: x
right, y up on the printed face, z out of it) in the object's frame, as the object was built (a
drawing of the object gives it; the simulator places the marker with the same transform). Locating:
the marker's corners in the image, their 3D positions from the depth (a plane fitted inside the
marker), a rigid fit of the printed corners to them (camera frame), then the calibration's
T_robot_camera and T_marker_object: the object frame in the robot base frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from perception.calibration.marker import MarkerSpec, detect_marker, marker_corners_3d_from_depth
from perception.calibration.solver import rigid_fit
from perception.camera import CameraIntrinsics

__all__ = ["OBJECT_MARKERS", "ObjectMarker", "locate_object", "object_marker"]


def _pose(rotation: np.ndarray, translation: tuple[float, float, float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


@dataclass(frozen=True)
class ObjectMarker:
    """The marker an object carries and its pose in the object's frame."""

    name: str
    spec: MarkerSpec
    T_object_marker: np.ndarray


OBJECT_MARKERS: dict[str, ObjectMarker] = {
    # grater frame: origin on the blade surface at the top of the blade rows, z = outward normal,
    # x = pass direction (top -> bottom); the marker lies on the handle end of the surface, 5 cm
    # above the blade rows, its axes along the grater's
    "grater": ObjectMarker("grater", MarkerSpec("DICT_4X4_50", 11, 0.04),
                           _pose(np.eye(3), (-0.05, 0.0, 0.0005))),
    # bowl frame: origin at the rim's centre, z up; the marker lies on a flat tab on the rim, 11 cm
    # from the centre along the bowl's x axis
    "bowl": ObjectMarker("bowl", MarkerSpec("DICT_4X4_50", 12, 0.04),
                         _pose(np.eye(3), (0.115, 0.0, 0.0005))),
}
"""The object markers known by name (`locate: {marker: NAME}`)."""


def object_marker(name: str) -> ObjectMarker:
    """The object marker called `name`; ValueError listing the known ones otherwise."""
    if name not in OBJECT_MARKERS:
        raise ValueError(f"unknown object marker {name!r}; known: {', '.join(OBJECT_MARKERS)}")
    return OBJECT_MARKERS[name]


def locate_object(rgb: np.ndarray, depth_m: np.ndarray, intrinsics: CameraIntrinsics,
                  T_robot_camera: np.ndarray, marker: ObjectMarker) -> np.ndarray | None:
    """4x4 pose of the object frame in the robot base frame (rotation columns = the frame's axes), or
    None when the marker is not seen (or covers too few depth pixels)."""
    corners_px = detect_marker(rgb, marker.spec)
    if corners_px is None:
        return None
    corners_cam = marker_corners_3d_from_depth(intrinsics, depth_m, corners_px)
    if corners_cam is None:
        return None
    T_camera_marker = rigid_fit(marker.spec.corners_marker(), corners_cam)
    T_marker_object = np.linalg.inv(marker.T_object_marker)
    return np.asarray(T_robot_camera, dtype=float) @ T_camera_marker @ T_marker_object
