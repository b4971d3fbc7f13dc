"""Cutting points and pose (paper 000 Eq. 11, 12, 14) against hand-computed answers."""

import math

import numpy as np
import pytest

from perception.boxes import OrientedBox, angle_difference_deg
from perception.cutting import (
    CuttingSpec,
    box_vertices,
    cutting_direction,
    cutting_orientation,
    cutting_points_2d,
)


def test_vertices_axis_aligned():
    P = box_vertices(OrientedBox(10.0, 20.0, 4.0, 2.0, 0.0))
    assert np.allclose(P, [[8, 19], [8, 21], [12, 19], [12, 21]])


def test_vertices_rotated_90_degrees():
    P = box_vertices(OrientedBox(0.0, 0.0, 4.0, 2.0, math.pi / 2))
    # R(90) maps (x, y) -> (-y, x)
    assert np.allclose(P, [[1, -2], [-1, -2], [1, 2], [-1, 2]])


def test_cutting_points_run_between_midpoints_of_the_short_sides():
    box = OrientedBox(1.0, 2.0, 6.0, 2.0, math.radians(30))
    Q = cutting_points_2d(box, CuttingSpec(n=4))
    axis = np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    expected = np.array([1.0, 2.0]) + np.outer(np.array([-3, -1, 1, 3]), axis)
    assert np.allclose(Q, expected)


def test_cutting_points_span_and_short_axis():
    box = OrientedBox(0.0, 0.0, 10.0, 4.0, 0.0)
    Q = cutting_points_2d(box, CuttingSpec(n=3, span=(0.2, 0.8)))
    assert np.allclose(Q, [[-3, 0], [0, 0], [3, 0]])
    Q = cutting_points_2d(box, CuttingSpec(n=2, along="short"))
    assert np.allclose(np.sort(Q[:, 1]), [-2, 2]) and np.allclose(Q[:, 0], 0)
    assert np.allclose(cutting_points_2d(box, CuttingSpec(n=1)), [[0, 0]])


def test_cutting_points_do_not_depend_on_box_representation():
    a = OrientedBox(0.0, 0.0, 10.0, 4.0, 0.3)
    b = OrientedBox(0.0, 0.0, 4.0, 10.0, 0.3 + math.pi / 2)  # the same box, sides swapped
    qa = cutting_points_2d(a, CuttingSpec(n=5))
    qb = cutting_points_2d(b, CuttingSpec(n=5))
    assert np.allclose(np.sort(qa, axis=0), np.sort(qb, axis=0))


def test_direction_eq14_is_perpendicular_and_horizontal():
    X = np.array([[0.5, 0.0, 0.1], [0.5, 0.1, 0.12], [0.5, 0.2, 0.1]])
    V = cutting_direction(X)
    assert np.allclose(V, [1.0, 0.0, 0.0])  # (-L_y, L_x, 0)/|L| = (-0.2, 0, 0)/0.2, sign flipped to +x
    V = cutting_direction(X, reference_direction=(-1.0, 0.0))
    assert np.allclose(V, [-1.0, 0.0, 0.0])
    X = np.array([[0, 0, 0], [3.0, 4.0, 1.0]])
    assert np.allclose(cutting_direction(X, reference_direction=(0, 1)), [-0.8, 0.6, 0.0])


def test_direction_needs_two_distinct_points():
    with pytest.raises(ValueError, match="at least two"):
        cutting_direction(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="coincide"):
        cutting_direction(np.array([[0, 0, 0], [0, 0, 1.0]]))


def test_cutting_orientation_is_a_rotation_with_blade_along_v_and_z_down():
    V = np.array([math.cos(0.4), math.sin(0.4), 0.0])
    R, q = cutting_orientation(V)
    assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R[:, 0], V) and np.allclose(R[:, 2], [0, 0, -1])
    # a yaw of 0.4 rad composed with a half turn about x: q = (cos, sin) form check
    w, x, y, z = q
    assert np.isclose(w, 0.0, atol=1e-12) and np.isclose(x, math.cos(0.2)) and np.isclose(y, math.sin(0.2))


def test_spec_validation():
    with pytest.raises(ValueError, match="n must be"):
        CuttingSpec(n=0)
    with pytest.raises(ValueError, match="along"):
        CuttingSpec(along="diagonal")
    with pytest.raises(ValueError, match="unknown key"):
        CuttingSpec.from_mapping({"count": 3})
    assert CuttingSpec.from_mapping({"n": 3, "span": [0.1, 0.9]}).span == (0.1, 0.9)


def test_canonical_box_and_angle_difference():
    b = OrientedBox(0, 0, 2.0, 5.0, 0.0).canonical()
    assert b.w == 5.0 and b.h == 2.0 and np.isclose(b.theta_rad, -math.pi / 2)
    assert np.isclose(angle_difference_deg(math.radians(89), math.radians(-89)), 2.0)
    assert np.isclose(angle_difference_deg(0.1, 0.1 + math.pi), 0.0, atol=1e-9)
