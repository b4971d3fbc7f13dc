"""Rigid transforms and rotations: 4x4 homogeneous matrices, rotation vectors, quaternions (w x y z).

Naming: `T_a_b` maps points from frame b into frame a (p_a = T_a_b @ p_b), so
`T_robot_camera @ T_camera_marker = T_robot_marker`.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "apply",
    "invert",
    "make_T",
    "quat_wxyz_from_matrix",
    "matrix_from_quat_wxyz",
    "rotation_angle_deg",
    "T_from_rotvec",
    "rotvec_from_T",
]


def _rotation():
    """scipy's Rotation, imported on first use (scipy.spatial takes about a second to import)."""
    from scipy.spatial.transform import Rotation

    return Rotation


def make_T(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """4x4 transform from a 3x3 rotation and a translation (3)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(R, dtype=float)
    T[:3, 3] = np.asarray(t, dtype=float).reshape(3)
    return T


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform (R^T, -R^T t), without a general matrix inverse."""
    R = T[:3, :3]
    return make_T(R.T, -R.T @ T[:3, 3])


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Transform N x 3 (or 3) points by T."""
    p = np.asarray(points, dtype=float)
    return p @ T[:3, :3].T + T[:3, 3]


def T_from_rotvec(x6: np.ndarray) -> np.ndarray:
    """Transform from 6 numbers: rotation vector (rad) then translation (m)."""
    x6 = np.asarray(x6, dtype=float)
    return make_T(_rotation().from_rotvec(x6[:3]).as_matrix(), x6[3:])


def rotvec_from_T(T: np.ndarray) -> np.ndarray:
    """Inverse of `T_from_rotvec`."""
    return np.concatenate([_rotation().from_matrix(T[:3, :3]).as_rotvec(), T[:3, 3]])


def quat_wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w x y z, w >= 0) of a rotation matrix."""
    x, y, z, w = _rotation().from_matrix(np.asarray(R, dtype=float)).as_quat()
    q = np.array([w, x, y, z])
    return q if q[0] >= 0 else -q


def matrix_from_quat_wxyz(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a quaternion given as w x y z."""
    w, x, y, z = np.asarray(q, dtype=float)
    return _rotation().from_quat([x, y, z, w]).as_matrix()


def rotation_angle_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle of the rotation between two orientations, in degrees."""
    R = np.asarray(R_a).T @ np.asarray(R_b)
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    return float(np.degrees(np.arccos(c)))
