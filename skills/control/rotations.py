"""Rotation helpers shared by the controller and skills (quaternions are w, x, y, z)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def rotation_from_wxyz(q) -> np.ndarray:
    """3x3 rotation of a (not necessarily unit) quaternion w, x, y, z; ValueError if zero."""
    w, x, y, z = (float(v) for v in np.asarray(q, dtype=float).reshape(4))
    n = np.sqrt(w * w + x * x + y * y + z * z)
    if not n > 1e-9:
        raise ValueError(f"orientation quaternion {[w, x, y, z]} has zero norm")
    return pin.Quaternion(w / n, x / n, y / n, z / n).toRotationMatrix()


def wxyz_from_rotation(R: np.ndarray) -> np.ndarray:
    """Unit quaternion w, x, y, z (w >= 0) of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    q = np.array([w, x, y, z])
    return -q if w < 0 else q


def log_rotation(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) of R."""
    return pin.log3(np.asarray(R, dtype=float))


def exp_rotation(r: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector r."""
    return pin.exp3(np.asarray(r, dtype=float))


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle (rad) of the rotation from R_a to R_b."""
    return float(np.linalg.norm(pin.log3(R_b @ R_a.T)))
