"""Eye-to-hand calibration: an ArUco marker on the tool, seen by the fixed camera from several robot
poses, gives the camera's pose in the robot frame (`T_robot_camera`) by least squares (paper 000 3.1).

marker.py  the marker (dictionary, id, size), its texture and its detection in an RGB image
solver.py  the least-squares solver and its residual
file.py    the calibration file (YAML) that runs read; shipped files live next to this module
"""

from perception.calibration.file import CameraCalibration, default_calibration_path, load_calibration
from perception.calibration.marker import MarkerSpec, detect_marker, marker_corners_3d_from_depth
from perception.calibration.solver import CalibrationResult, MarkerObservation, rigid_fit, solve_eye_to_hand

__all__ = [
    "CalibrationResult",
    "CameraCalibration",
    "MarkerObservation",
    "MarkerSpec",
    "default_calibration_path",
    "detect_marker",
    "load_calibration",
    "marker_corners_3d_from_depth",
    "rigid_fit",
    "solve_eye_to_hand",
]
