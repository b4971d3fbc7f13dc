"""Where one segmented object lies on the board: its oriented box in the board plane, its top-surface
ridge, and its cutting points and pose (paper 000 Eq. 11-14).

The camera sees the objects obliquely, so the lower parts of their far sides are hidden and the
visible footprint is biased towards the camera. The top surface is visible, though, and the objects
are symmetric about the vertical plane through their long axis; so the axis is the *ridge*: the
highest points of thin slices across the object. The box is built around it:
  - yaw and the across-axis position from a line fitted through the ridge points;
  - along the axis, the extent of the visible points; for an object whose ridge height peaks inside
    (a rounded body such as a potato) the centre is the vertex of a parabola fitted to the top band
    of the ridge profile (visible on both sides of the peak) and the length is twice the longer,
    camera-side half (which is fully visible);
  - the width is twice the larger half-width about the ridge line.
Cutting points (Eq. 12) are then taken along the box and lifted to the ridge height: the point on
the top surface where the blade first touches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from perception.boxes import OrientedBox
from perception.cutting import CuttingSpec, cutting_direction, cutting_orientation, cutting_points_2d

__all__ = ["Placement", "localise"]


@dataclass
class Placement:
    box_board_m: OrientedBox
    """Canonical (w = length >= h = width), robot frame x-y, theta = yaw."""
    surface_z_m: float
    height_m: float
    ridge_s_m: np.ndarray
    """Ridge profile: along-axis coordinate (relative to the box centre) ..."""
    ridge_z_m: np.ndarray
    """... and the ridge height above the support surface."""
    peaked: bool

    def ridge_height_at(self, s_m: np.ndarray) -> np.ndarray:
        return np.interp(s_m, self.ridge_s_m, self.ridge_z_m)

    @property
    def centre_robot_m(self) -> np.ndarray:
        return np.array([self.box_board_m.x_m, self.box_board_m.y_m, self.surface_z_m])

    def cutting(self, spec: CuttingSpec) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Cutting points (n x 3, robot frame, on the top surface), V_unit and the quaternion."""
        Q = cutting_points_2d(self.box_board_m, spec)
        u = self.box_board_m.axis_w
        s = (Q - self.box_board_m.centre) @ u
        z = self.surface_z_m + self.ridge_height_at(s)
        X = np.column_stack([Q, z])
        if len(X) < 2:
            # one point: the direction still follows the box axis (Eq. 14 with L along the box)
            ends = cutting_points_2d(self.box_board_m, CuttingSpec(n=2, along=spec.along))
            V = cutting_direction(np.column_stack([ends, [0.0, 0.0]]), spec.reference_direction)
        else:
            V = cutting_direction(X, spec.reference_direction)
        _, q = cutting_orientation(V)
        return X, V, q


def _ridge(s: np.ndarray, r: np.ndarray, z: np.ndarray, bin_m: float):
    """Per slice of width bin_m along s: the top of the slice's cross-section, (s, r, z, n points).

    The top is the vertex of a parabola z(r) fitted to the points within 4 mm of the slice's
    highest point: the camera sees the side facing it with more pixels than the far side, so a
    plain mean of the top points would lean towards the camera; the vertex of a fit does not.
    Falls back to the mean when the fit is not a cap (too few points, not concave, vertex outside).
    """
    edges = np.arange(s.min(), s.max() + bin_m, bin_m)
    idx = np.clip(np.digitize(s, edges) - 1, 0, len(edges) - 1)
    out = []
    for k in np.unique(idx):
        sel = idx == k
        if sel.sum() < 3:
            continue
        zk, rk, sk = z[sel], r[sel], s[sel]
        top = zk >= zk.max() - 0.004
        r_top, z_top = rk[top], zk[top]
        r_peak, z_peak = r_top.mean(), z_top.mean()
        if top.sum() >= 6 and np.ptp(r_top) > 1e-3:
            c2, c1, c0 = np.polyfit(r_top - r_peak, z_top, 2)
            if c2 < 0:
                v = -c1 / (2 * c2)
                if (r_top - r_peak).min() <= v <= (r_top - r_peak).max():
                    r_peak, z_peak = r_peak + v, c0 - c1 * c1 / (4 * c2)
        out.append((sk[top].mean(), r_peak, z_peak, top.sum()))
    return np.array(out) if out else np.zeros((0, 4))


def localise(
    points_robot_m: np.ndarray, height_m: np.ndarray, surface_z_m: float, bin_m: float = 0.004
) -> Placement:
    """Board-plane box and ridge of one object from its visible points (N x 3) and heights (N)."""
    xy = points_robot_m[:, :2]
    rect = cv2.minAreaRect((xy * 1000.0).astype(np.float32))
    box0 = OrientedBox.from_cv(rect).canonical()
    c0 = np.array([box0.x_m, box0.y_m]) / 1000.0
    yaw = box0.theta_rad
    a_off = 0.0
    ridge = np.zeros((0, 4))
    for _ in range(12):  # a round body converges slowly (the error shrinks by b^2/a^2 per pass)
        u = np.array([math.cos(yaw), math.sin(yaw)])
        n = np.array([-u[1], u[0]])
        s = (xy - c0) @ u
        r = (xy - c0) @ n
        ridge = _ridge(s, r, height_m, bin_m)
        if len(ridge) < 3:
            break
        # line r = a + b s through the ridge, weighted by point counts; then re-align the axis
        w = ridge[:, 3]
        A = np.column_stack([np.ones(len(ridge)), ridge[:, 0]]) * np.sqrt(w)[:, None]
        a_off, b = np.linalg.lstsq(A, ridge[:, 1] * np.sqrt(w), rcond=None)[0]
        c0 = c0 + a_off * n
        yaw = yaw + math.atan(b)
        if abs(a_off) < 1e-5 and abs(b) < 1e-4:
            break
    u = np.array([math.cos(yaw), math.sin(yaw)])
    n = np.array([-u[1], u[0]])
    s = (xy - c0) @ u
    r = (xy - c0) @ n
    s_lo, s_hi = np.percentile(s, [0.2, 99.8])
    r_lo, r_hi = np.percentile(r, [0.5, 99.5])
    H = float(np.percentile(height_m, 99.5))
    centre_s = 0.5 * (s_lo + s_hi)
    length = s_hi - s_lo
    peaked = False
    if len(ridge) >= 5:
        rs, rz = ridge[:, 0], ridge[:, 2]
        span = s_hi - s_lo
        # the band near the top of the ridge is visible on both sides of the peak: an even profile
        # there gives an unbiased vertex even when the far end of the object is hidden
        top = rz >= 0.85 * H
        if top.sum() >= 5:
            g, b1, _ = np.polyfit(rs[top], rz[top], 2)
            if g < 0:
                s_star = -b1 / (2 * g)
                drop = -g * (0.5 * span) ** 2
                if s_lo + 0.2 * span < s_star < s_hi - 0.2 * span and drop >= 0.2 * H:
                    peaked = True
                    centre_s = s_star
                    length = 2.0 * max(s_hi - s_star, s_star - s_lo)
    width = 2.0 * max(r_hi, -r_lo)
    centre = c0 + centre_s * u
    box = OrientedBox(float(centre[0]), float(centre[1]), float(length), float(width), float(yaw)).canonical()
    ridge_s = ridge[:, 0] - centre_s if len(ridge) else np.array([0.0])
    ridge_z = ridge[:, 2] if len(ridge) else np.array([H])
    if math.cos(box.theta_rad - yaw) < 0:  # canonical() turned the box by pi: flip the profile too
        ridge_s, ridge_z = -ridge_s[::-1], ridge_z[::-1]
    return Placement(box, surface_z_m, H, ridge_s, ridge_z, peaked)
