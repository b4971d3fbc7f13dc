"""Eye-to-hand least squares on synthetic marker observations with a known camera pose."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from perception.calibration import (
    CameraCalibration,
    MarkerObservation,
    MarkerSpec,
    load_calibration,
    marker_corners_3d_from_depth,
    rigid_fit,
    solve_eye_to_hand,
)
from perception.camera import CameraIntrinsics
from perception.projection import project_points
from perception.transforms import apply, invert, make_T, rotation_angle_deg

INTR = CameraIntrinsics(640, 480, 615.0, 615.0, 320.0, 240.0)


def _look_at(eye, target):
    z = np.asarray(target, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return make_T(np.stack([x, y, z], axis=1), eye)


def _synthetic_views(rng, T_robot_camera, T_tool_marker, spec, n_views, px_noise, depth_noise_m):
    views = []
    T_camera_robot = invert(T_robot_camera)
    cam_pos = T_robot_camera[:3, 3]
    for _ in range(100 * n_views):
        if len(views) == n_views:
            break
        p = np.array([0.45, 0.0, 0.35]) + rng.uniform([-0.15, -0.2, -0.1], [0.15, 0.2, 0.15])
        # marker roughly facing the camera, tilted randomly by up to 35 degrees
        face = _look_at(p, cam_pos)  # z towards the camera
        R_marker = face[:3, :3] @ Rotation.from_rotvec(rng.normal(size=3) * 0.3).as_matrix()
        T_robot_marker = make_T(R_marker, p)
        T_robot_tool = T_robot_marker @ invert(T_tool_marker)
        corners_cam = apply(T_camera_robot @ T_robot_marker, spec.corners_marker())
        if corners_cam[:, 2].min() <= 0:
            continue
        normal_cam = (T_camera_robot @ T_robot_marker)[:3, 2]
        if normal_cam @ -corners_cam.mean(axis=0) <= 0:  # face must point at the camera
            continue
        px = project_points(INTR, corners_cam) + rng.normal(scale=px_noise, size=(4, 2))
        noisy = corners_cam * (1 + rng.normal(scale=depth_noise_m, size=(4, 1)) / corners_cam[:, 2:3])
        views.append(MarkerObservation(T_robot_tool, px, noisy))
    assert len(views) == n_views
    return views


@pytest.fixture
def truth():
    T_robot_camera = _look_at(np.array([1.3, 0.1, 0.9]), np.array([0.45, 0.0, 0.1]))
    T_tool_marker = make_T(Rotation.from_euler("xyz", [0.1, -0.2, 0.05]).as_matrix(), [0.01, -0.02, 0.09])
    return T_robot_camera, T_tool_marker


def test_recovers_known_camera_pose_without_noise(truth):
    T_rc, T_tm = truth
    spec = MarkerSpec()
    views = _synthetic_views(np.random.default_rng(0), T_rc, T_tm, spec, 12, 0.0, 0.0)
    guess = make_T(np.eye(3), [0.0, 0.0, 0.1])  # nominal mount, 3 cm and ~13 degrees off
    res = solve_eye_to_hand(views, spec.corners_marker(), guess, INTR)
    assert np.allclose(res.T_robot_camera, T_rc, atol=1e-8)
    assert np.allclose(res.T_tool_marker, T_tm, atol=1e-8)
    assert res.residual_rms_mm < 1e-6 and res.reprojection_rms_px < 1e-6


def test_recovers_camera_pose_from_noisy_views_within_tolerance(truth):
    T_rc, T_tm = truth
    spec = MarkerSpec()
    rng = np.random.default_rng(1)
    views = _synthetic_views(rng, T_rc, T_tm, spec, 25, px_noise=0.2, depth_noise_m=0.001)
    res = solve_eye_to_hand(views, spec.corners_marker(), make_T(np.eye(3), [0, 0, 0.1]), INTR)
    pos_err_mm = 1000 * np.linalg.norm(res.T_robot_camera[:3, 3] - T_rc[:3, 3])
    ang_err_deg = rotation_angle_deg(res.T_robot_camera[:3, :3], T_rc[:3, :3])
    assert pos_err_mm < 2.0 and ang_err_deg < 0.5
    # residual ~ the injected 1 mm depth noise, not zero and not large
    assert 0.3 < res.residual_rms_mm < 2.0


def test_rigid_fit_exact():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(10, 3))
    T = make_T(Rotation.from_rotvec([0.3, 0.2, -1]).as_matrix(), [1, 2, 3])
    assert np.allclose(rigid_fit(A, apply(T, A)), T)


def test_too_few_views_is_an_error():
    with pytest.raises(ValueError, match="at least 3 marker views"):
        solve_eye_to_hand([], MarkerSpec().corners_marker(), np.eye(4))


def test_corners_from_depth_plane_fit_removes_depth_noise():
    # a plane 0.8 m away tilted about x; the marker quad seen on it; noisy depth image
    rng = np.random.default_rng(3)
    n = np.array([0.0, np.sin(0.4), -np.cos(0.4)])
    c = -0.8 * np.cos(0.4)  # n . p = c  with p = (0, 0, 0.8) on the plane
    v, u = np.mgrid[0:480, 0:640].astype(float)
    rays = np.stack([(u - 320) / 615, (v - 240) / 615, np.ones_like(u)], axis=-1)
    depth = c / (rays @ n)
    depth_noisy = depth + rng.normal(scale=0.002, size=depth.shape)
    corners_px = np.array([[300.0, 220.0], [350.0, 221.0], [349.0, 262.0], [301.0, 261.0]])
    P = marker_corners_3d_from_depth(INTR, depth_noisy, corners_px)
    rays_c = np.column_stack([(corners_px[:, 0] - 320) / 615, (corners_px[:, 1] - 240) / 615, np.ones(4)])
    truth = rays_c * (c / (rays_c @ n))[:, None]
    assert np.abs(P - truth).max() < 0.001  # 2 mm per-pixel noise -> < 1 mm at the corners
    assert marker_corners_3d_from_depth(INTR, np.full_like(depth, np.inf), corners_px) is None


def test_marker_texture_is_detected_with_subpixel_corners():
    from perception.calibration import detect_marker

    spec = MarkerSpec()
    tex = spec.texture(pixels_per_cell=20)
    img = np.full((480, 640, 3), 128, np.uint8)
    img[100 : 100 + tex.shape[0], 200 : 200 + tex.shape[1]] = tex
    corners = detect_marker(img, spec)
    assert corners is not None
    q = 20  # quiet zone width in pixels; black square spans [q, q + 6 * 20]
    expected = (
        np.array(
            [
                [200 + q, 100 + q],
                [200 + q + 120, 100 + q],
                [200 + q + 120, 100 + q + 120],
                [200 + q, 100 + q + 120],
            ],
            float,
        )
        - 0.5
    )
    assert np.abs(corners - expected).max() < 0.6
    assert detect_marker(np.full((480, 640, 3), 200, np.uint8), spec) is None


def test_calibration_file_round_trip_and_errors(tmp_path, truth):
    T_rc, T_tm = truth
    cal = CameraCalibration(T_rc, INTR, scene="demo", residual_rms_mm=0.5, n_views=10, T_tool_marker=T_tm)
    path = cal.save(tmp_path / "cal.yaml")
    back = load_calibration(path)
    assert np.allclose(back.T_robot_camera, T_rc) and back.intrinsics == INTR and back.n_views == 10
    assert np.allclose(back.T_tool_marker, T_tm)
    with pytest.raises(ValueError, match="hybridtree calibrate"):
        load_calibration(tmp_path / "missing.yaml")
    (tmp_path / "bad.yaml").write_text("scene: x\n")
    with pytest.raises(ValueError, match="not a calibration file"):
        load_calibration(tmp_path / "bad.yaml")
