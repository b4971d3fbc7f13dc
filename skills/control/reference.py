"""`ImpedanceReference`: the contract between skills and the shared controller.

A skill writes one of these (at the tree rate); the controller turns the latest one into torques at
the control rate. Frames: everything in the robot base frame unless a name says otherwise. Every
field is read by the controller or its laws; a law that needs more (e.g. the hybrid law's per-axis
force/position weighting) adds its field with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _zeros(n: int) -> np.ndarray:
    return np.zeros(n)


@dataclass
class ImpedanceReference:
    """Desired tool pose/twist and the impedance to hold it with.

    position_m, orientation_wxyz: desired tool-centre-point pose in the base frame.
    linear_velocity_m_s, angular_velocity_rad_s: desired twist (feeds the damping term).
    stiffness_translational_N_m: 3x3 SPD; stiffness_rotational_Nm_rad: 3x3 SPD.
    damping_ratio: damping designed critical (1.0) for the actual task-space inertia.
    feedforward_wrench: 6 (force N, torque N m) added to the impedance wrench.
    nullspace_posture_q: optional 7 joint angles the null space is pulled towards.
    stiffness_peak_N_m: optional largest translational stiffness (N/m) the skill's profile reaches;
        joint_vs normalises Eq. 22 to it (see `skills.control.stiffness_mapping`).
    damping_translational_N_s_m: optional explicit 3x3 symmetric positive semi-definite
        translational damping (N s/m, base frame), e.g. paper 001's D = diag(100, 100, 150); it
        replaces the translational block of the damping the `cartesian` law designs from
        `damping_ratio` (the rotational block keeps the design). None (default): designed damping.
    desired_force_N: optional 3 (base frame): the external force the environment should exert on
        the tool (as the wrist sensor reports it); the `qp` law chooses its stiffness to produce it
        (paper 002). force_min_N / force_max_N: optional per-axis bounds on that force. The
        `hybrid` law (paper 003 Eq. 7) applies its opposite as the pushing force F.
    selection_lambda: optional 3 in [0, 1]: the hybrid law's per-axis weight of the stiffness along
        the axes of `selection_frame_R` (1: impedance, 0: pure force control on that axis).
    selection_frame_R: optional 3x3 rotation, columns = the selection frame's axes in the base frame
        (None with a lambda: the base frame). Both None: lambda = 1 on every axis.
    """

    position_m: np.ndarray
    orientation_wxyz: np.ndarray
    linear_velocity_m_s: np.ndarray = field(default_factory=lambda: _zeros(3))
    angular_velocity_rad_s: np.ndarray = field(default_factory=lambda: _zeros(3))
    stiffness_translational_N_m: np.ndarray = field(default_factory=lambda: np.diag([1000.0] * 3))
    stiffness_rotational_Nm_rad: np.ndarray = field(default_factory=lambda: np.diag([50.0] * 3))
    damping_ratio: float = 1.0
    feedforward_wrench: np.ndarray = field(default_factory=lambda: _zeros(6))
    nullspace_posture_q: np.ndarray | None = None
    stiffness_peak_N_m: float | None = None
    damping_translational_N_s_m: np.ndarray | None = None
    desired_force_N: np.ndarray | None = None
    force_min_N: np.ndarray | None = None
    force_max_N: np.ndarray | None = None
    selection_lambda: np.ndarray | None = None
    selection_frame_R: np.ndarray | None = None
