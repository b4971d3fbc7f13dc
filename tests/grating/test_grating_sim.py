"""The grating scene in the simulator: markers located from the camera, a pass under the hybrid law
(force along the grater's normal, position along it), a break, a stall, the release over the bowl."""

import numpy as np
import pytest

from perception.calibration import default_calibration_path, load_calibration
from perception.object_markers import locate_object, object_marker
from sim.session import open_session
from skills.control.reference import ImpedanceReference
from skills.control.rotations import wxyz_from_rotation

pytestmark = pytest.mark.slow

TICK = 0.01


def _session(vegetable="carrot", seed=0, mode="amp"):
    return open_session("grating_table", seed=seed, object_name=vegetable, controller={"mode": mode})


def _located(session, name):
    cal = load_calibration(default_calibration_path("grating_table"))
    T = locate_object(session.camera.rgb(), session.camera.depth_m(), cal.intrinsics, cal.T_robot_camera,
                      object_marker(name))
    assert T is not None
    return T


def _drive(session, points, R, K, seconds, **fields):
    """Follow `points(s)` (s in [0, 1]) over `seconds` with references at 100 Hz."""
    robot = session.robot
    n = int(round(seconds / TICK))
    for k in range(n):
        p = points(min(1.0, (k + 1) / n))
        robot.controller.set_reference(ImpedanceReference(
            position_m=p, orientation_wxyz=wxyz_from_rotation(R), stiffness_translational_N_m=K,
            stiffness_rotational_Nm_rad=np.diag([60.0] * 3), **fields))
        robot.advance(TICK)


def _hybrid_pass(session, force_N, stiffness_pass_N_m=2500.0, seconds=2.0):
    """Reach the top of the blade rows with the located frame, then one pass: force along its normal
    (lambda 0), position along and across it."""
    T = _located(session, "grater")
    R_g, o = T[:3, :3], T[:3, 3]
    R_tool = R_g @ np.diag([1.0, -1.0, -1.0])
    start = session.robot.state().tool_position_m.copy()
    above = o + R_g @ np.array([0.0, 0.0, 0.08])
    K_free = np.diag([1200.0] * 3)
    _drive(session, lambda s: start + s * (above - start), R_tool, K_free, 3.0)
    K = R_g @ np.diag([stiffness_pass_N_m, 2500.0, 1000.0]) @ R_g.T
    hybrid = {"selection_lambda": np.array([1.0, 1.0, 0.0]), "selection_frame_R": R_g,
              "desired_force_N": R_g @ np.array([0.0, 0.0, force_N])}
    top = o + R_g @ np.array([-0.003, 0.0, 0.05])
    _drive(session, lambda s: above + s * (top - above), R_tool, K, 1.0, **hybrid)
    bottom = o + R_g @ np.array([0.14, 0.0, 0.05])
    _drive(session, lambda s: top + s * (bottom - top), R_tool, K, seconds, **hybrid)
    lifted = bottom + R_g @ np.array([0.0, 0.0, 0.04])
    _drive(session, lambda s: bottom + s * (lifted - bottom), R_tool, K, 0.5)
    return T


def test_markers_locate_the_grater_and_bowl_frames_within_a_few_millimetres():
    for seed in (0, 5):
        session = _session(seed=seed)
        info = session.scene.info
        T = _located(session, "grater")
        B = _located(session, "bowl")
        assert np.linalg.norm(T[:3, 3] - info["grating.layout"].grater_origin_m) < 0.004
        cos = (np.trace(T[:3, :3].T @ info["grating.grater_rotation"]) - 1) / 2
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))) < 3.0
        assert np.linalg.norm(B[:3, 3] - info["grating.layout"].bowl_center_m) < 0.006
        session.close()


def test_a_hybrid_pass_inside_the_band_grates_about_two_mm():
    session = _session("carrot")
    hook = session.scene.info["grating.hook"]
    _hybrid_pass(session, force_N=12.0)
    truth = session.ground_truth()
    assert truth["passes"] == 1 and truth["successful_passes"] == 1 and not truth["broken"]
    assert 0.0012 < hook.contact.removed_m < 0.0035
    session.close()


def test_pressing_above_the_break_force_breaks_the_soft_vegetable():
    session = _session("cucumber")
    _hybrid_pass(session, force_N=35.0)
    truth = session.ground_truth()
    assert truth["broken"] and truth["successful_passes"] == 0
    session.close()


def test_a_compliant_arm_along_the_grater_stalls_the_pass():
    session = _session("carrot")
    _hybrid_pass(session, force_N=14.0, stiffness_pass_N_m=80.0)
    truth = session.ground_truth()
    assert truth["successful_passes"] == 0 and truth["stalled_passes"] >= 1
    session.close()


@pytest.mark.parametrize("over_bowl", [True, False])
def test_released_remains_land_in_the_bowl_only_when_released_over_it(over_bowl):
    session = _session("zucchini", seed=3)
    layout = session.scene.info["grating.layout"]
    start = session.robot.state().tool_position_m.copy()
    target = layout.bowl_center_m + np.array([0.0, 0.0, 0.12]) if over_bowl else np.array([0.35, 0.0, 0.25])
    R_down = np.diag([1.0, -1.0, -1.0])
    _drive(session, lambda s: start + s * (target - start), R_down, np.diag([1500.0] * 3), 3.0)
    _drive(session, lambda s: target, R_down, np.diag([1500.0] * 3), 0.5)
    session.robot.open_gripper()
    truth = session.ground_truth()
    assert truth["released"] and truth["in_bowl"] is over_bowl
    session.close()
