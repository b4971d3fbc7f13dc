"""Camera model: projection and back-projection with depth (paper 000 Eq. 13)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from perception.camera import CameraIntrinsics
from perception.projection import (
    back_project,
    pixel_to_robot,
    project_points,
    project_robot_points,
    sample_depth_m,
)
from perception.transforms import T_from_rotvec, apply, invert, matrix_from_quat_wxyz, quat_wxyz_from_matrix

INTR = CameraIntrinsics(640, 480, 615.0, 612.0, 321.5, 238.25)


def test_principal_point_projects_to_optical_axis():
    assert np.allclose(project_points(INTR, [[0.0, 0.0, 2.0]]), [[321.5, 238.25]])
    assert np.allclose(back_project(INTR, [[321.5, 238.25]], [0.7]), [[0.0, 0.0, 0.7]])


def test_known_pixel():
    # a point 0.1 m right and 0.05 m down at 1 m depth: u = cx + fx * 0.1, v = cy + fy * 0.05
    uv = project_points(INTR, [[0.1, 0.05, 1.0]])
    assert np.allclose(uv, [[321.5 + 61.5, 238.25 + 30.6]])


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
    st.floats(0.2, 3.0),
    st.lists(st.floats(-3, 3), min_size=6, max_size=6),
)
def test_round_trip_through_robot_frame(xy, z, pose):
    T_robot_camera = T_from_rotvec(np.array(pose) * np.array([1, 1, 1, 0.3, 0.3, 0.3]))
    p_camera = np.array([[xy[0] * z, xy[1] * z, z]])
    p_robot = apply(T_robot_camera, p_camera)
    uv = project_robot_points(INTR, T_robot_camera, p_robot)
    back = pixel_to_robot(INTR, T_robot_camera, uv, p_camera[:, 2])
    assert np.allclose(back, p_robot, atol=1e-9)


def test_behind_camera_is_an_error():
    with pytest.raises(ValueError, match="behind the camera"):
        project_points(INTR, [[0.0, 0.0, -1.0]])


def test_mismatched_depth_count_is_an_error():
    with pytest.raises(ValueError, match="2 pixels but 1 depths"):
        back_project(INTR, [[0, 0], [1, 1]], [1.0])


def test_bilinear_depth_sampling_of_a_ramp_and_invalid_neighbours():
    v, u = np.mgrid[0:10, 0:12]
    depth = 1.0 + 0.01 * u + 0.02 * v
    assert np.allclose(sample_depth_m(depth, [[3.25, 4.5]]), [1.0 + 0.0325 + 0.09])
    depth[5, 5] = np.inf
    out = sample_depth_m(depth, [[4.5, 4.5], [100.0, 1.0]])
    assert np.isnan(out).all()


def test_quaternion_round_trip():
    R = T_from_rotvec([0.3, -1.2, 2.0, 0, 0, 0])[:3, :3]
    q = quat_wxyz_from_matrix(R)
    assert q[0] >= 0 and np.isclose(np.linalg.norm(q), 1.0)
    assert np.allclose(matrix_from_quat_wxyz(q), R)
    T = T_from_rotvec([0.3, -1.2, 2.0, 1, 2, 3])
    assert np.allclose(invert(T) @ T, np.eye(4))
