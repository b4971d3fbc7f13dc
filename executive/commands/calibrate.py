"""`hybridtree calibrate [--scene NAME] [--out FILE]`: eye-to-hand calibration in simulation.

The robot moves the ArUco marker on its tool through a set of poses in front of the fixed camera,
using the shared impedance controller (Cartesian mode): at each pose it settles, the camera takes an
RGB-D frame, OpenCV's ArUco module finds the marker corners, the depth gives their 3D positions, and
the tool pose comes from the robot's joint state. A least-squares fit gives the camera pose in the
robot frame (T_robot_camera) with its residual (paper 000 section 3.1), written as a calibration file
that runs then read. The simulator's camera pose is used only to print the error of the result.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from executive.commands import options
from skills.tasks import camera_scene


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "calibrate",
        help="eye-to-hand camera calibration with the ArUco marker on the tool (in simulation)",
        description="Move the robot through marker poses with the controller, detect the ArUco marker, "
        "solve T_robot_camera by least squares and write the calibration file (default: the file "
        "shipped for the scene, perception/calibration/SCENE.yaml).",
    )
    p.add_argument("--scene", default=camera_scene(),
                   help=f"scene preset (default {camera_scene()}, the first task's camera scene)")
    p.add_argument(
        "--out", metavar="FILE", help="calibration file to write (default: the scene's shipped file)"
    )
    p.add_argument("--seed", type=options.seed, default=0, help="simulation seed (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def calibration_poses() -> list[tuple[np.ndarray, np.ndarray]]:
    """Tool poses (TCP position, rotation) that show the marker to the camera: a 3 x 3 x 2 grid over
    the board, the marker face tilted up towards the camera by 15-40 deg, turned by up to +-25 deg
    about the vertical and rolled by up to +-20 deg, so the tool rotates about all three axes."""
    from scipy.spatial.transform import Rotation

    R_ready = np.diag([1.0, -1.0, -1.0])  # tool z down, tool x along the base x (towards the camera)
    poses = []
    k = 0
    for x in (0.40, 0.50, 0.60):
        for y in (-0.12, 0.0, 0.12):
            for z in (0.20, 0.30):
                pitch = math.radians(15 + 25 * ((k * 7) % 5) / 4)
                yaw = math.radians(-25 + 50 * ((k * 3) % 7) / 6)
                roll = math.radians(-20 + 40 * ((k * 5) % 4) / 3)
                # pitch about the tool y axis lifts the marker normal (tool x) upwards
                R = (
                    Rotation.from_euler("z", yaw).as_matrix()
                    @ R_ready
                    @ Rotation.from_euler("yx", [pitch, roll]).as_matrix()
                )
                poses.append((np.array([x, y, z]), R))
                k += 1
    return poses


def collect_views(robot, camera, marker, poses, settle_s: float = 1.5, log=None):
    """Drive the tool through `poses`; return the marker observations (poses where it was seen)."""
    from perception.calibration.marker import detect_marker, marker_corners_3d_from_depth
    from perception.calibration.solver import MarkerObservation
    from perception.transforms import make_T, matrix_from_quat_wxyz, quat_wxyz_from_matrix
    from skills.control.reference import ImpedanceReference

    views = []
    for i, (p, R) in enumerate(poses):
        robot.controller.set_reference(
            ImpedanceReference(
                position_m=p,
                orientation_wxyz=quat_wxyz_from_matrix(R),
                stiffness_translational_N_m=np.diag([1500.0] * 3),
                stiffness_rotational_Nm_rad=np.diag([80.0] * 3),
            )
        )
        robot.advance(settle_s)
        st = robot.state()
        rgb, depth = camera.rgb(), camera.depth_m()
        corners = detect_marker(rgb, marker)
        P = None if corners is None else marker_corners_3d_from_depth(camera.intrinsics, depth, corners)
        if log:
            log(
                f"  pose {i + 1:2d}/{len(poses)}: tcp {np.round(st.tool_position_m, 3)} "
                + ("marker seen" if P is not None else "marker not seen, skipped")
            )
        if P is None:
            continue
        T_rt = make_T(matrix_from_quat_wxyz(st.tool_orientation_wxyz), st.tool_position_m)
        views.append(MarkerObservation(T_rt, corners, P))
    robot.controller.hold()
    return views


def calibrate_session(session, log=None):
    """Calibrate the session's camera; returns (CameraCalibration, CalibrationResult)."""
    from perception.calibration.file import CameraCalibration
    from perception.calibration.solver import solve_eye_to_hand

    info = session.scene.info
    if "tool_marker.spec" not in info:
        raise ValueError(
            "the scene has no calibration marker on the tool; add `- {type: tool_marker}` to its objects"
        )
    if session.camera is None:
        raise ValueError(
            "the scene has no camera to calibrate; choose a scene with a `camera:` block "
            f"(e.g. --scene {camera_scene()}) or add one to the scene file"
        )
    marker = info["tool_marker.spec"]
    views = collect_views(session.robot, session.camera, marker, calibration_poses(), log=log)
    if len(views) < 6:
        raise ValueError(
            f"the marker was seen in only {len(views)} poses; at least 6 are needed: check that the camera "
            "looks at the workspace over the board and that nothing hides the tool marker"
        )
    res = solve_eye_to_hand(
        views, marker.corners_marker(), info["tool_marker.T_tcp_marker"], session.camera.intrinsics
    )
    cal = CameraCalibration(
        T_robot_camera=res.T_robot_camera,
        intrinsics=session.camera.intrinsics,
        scene=session.scene.preset.name,
        residual_rms_mm=res.residual_rms_mm,
        residual_max_mm=res.residual_max_mm,
        reprojection_rms_px=res.reprojection_rms_px,
        n_views=res.n_views,
        T_tool_marker=res.T_tool_marker,
        extra={"marker": {"dictionary": marker.dictionary, "id": marker.marker_id, "side_m": marker.side_m}},
    )
    return cal, res


def pose_error(T_est: np.ndarray, T_true: np.ndarray) -> tuple[float, float]:
    """(position error mm, rotation error deg) between two poses."""
    from perception.transforms import rotation_angle_deg

    return (
        float(1000 * np.linalg.norm(T_est[:3, 3] - T_true[:3, 3])),
        rotation_angle_deg(T_est[:3, :3], T_true[:3, :3]),
    )


def run(args: argparse.Namespace) -> int:
    from perception.calibration.file import default_calibration_path
    from sim.session import open_session

    def log(msg: str) -> None:
        if not args.quiet:
            print(msg, file=sys.stderr, flush=True)

    from executive.output import OutputFolderError, check_output_file

    try:
        check_output_file(str(args.out) if args.out else str(default_calibration_path(args.scene)))
    except OutputFolderError as exc:
        print(f"error: {exc}; nothing was run", file=sys.stderr)
        return 2
    except ValueError as exc:  # an unknown scene has no default file
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        session = open_session(args.scene, seed=args.seed, controller={"mode": "cartesian"})
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        log(f"calibrating the camera of scene {args.scene}")
        cal, res = calibrate_session(session, log=log)
        truth = session.camera.extrinsics() if hasattr(session.camera, "extrinsics") else None
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        session.close()
    out = Path(args.out) if args.out else default_calibration_path(args.scene)
    if truth is not None:
        dp, dr = pose_error(cal.T_robot_camera, truth)
        cal.extra["check_against_simulator"] = {"position_error_mm": dp, "rotation_error_deg": dr}
    try:
        cal.save(out)
    except OSError as exc:
        print(f"error: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    print(
        f"views {res.n_views}, residual rms {res.residual_rms_mm:.3f} mm (max {res.residual_max_mm:.3f} mm), "
        f"reprojection rms {res.reprojection_rms_px:.3f} px"
    )
    if truth is not None:
        print(f"camera pose vs simulator: {dp:.3f} mm, {dr:.4f} deg")
    print(f"wrote {out}")
    return 0
