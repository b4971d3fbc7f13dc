"""Hardware-bound limits of the robot: what no tree, object file or skill may raise.

The torque limits and the torque-rate limit are the robot's own (the Panda's datasheet values);
the other bounds keep every control law stable at the 1 kHz control rate and keep contact forces
within what the robot and its tool are built for:

- stiffness: translational <= 10 000 N/m and rotational <= 500 N m/rad (Cartesian), joint
  <= 3 000 N m/rad; with the Panda's smallest task-space inertia this keeps w_n * dt well below 1,
  where the discrete-time impedance loop stays stable;
- damping ratio in [0.1, 5]: below 0.1 the arm rings against contact, above 5 the damping gain
  2 zeta w_n dt approaches the explicit-integration limit of 2;
- feed-forward wrench: |force| <= 150 N and |torque| <= 20 N m (saturated, direction kept);
- monitor thresholds (`force_above`, `torque_above`): positive and at most the same 150 N / 20 N m,
  so a monitor can never be switched off by a threshold that contact cannot reach.

A tree may lower the torque-rate limit (`controller.torque_rate_limit_Nm_s`), never raise it; the
controller takes the smaller of the robot's limit and the setting whatever it is handed.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_FREQUENCY_RAD_S = 250.0
"""Upper bound of every filter and posture frequency: w * dt <= 0.25 at the 1 kHz control rate."""
MAX_GAIN_1_S = 1000.0
"""Upper bound of a closed-loop IK gain: gain * dt <= 1 at the 1 kHz control rate."""
MAX_ACCELERATION_M_S2 = 100.0
"""Upper bound of a reference acceleration bound (about 10 g)."""


@dataclass(frozen=True)
class RobotLimits:
    """Bounds that belong to the robot model, not to a tree (see the module doc)."""

    name: str
    torque_limits_Nm: tuple[float, ...]
    torque_rate_limit_Nm_s: float
    stiffness_max_N_m: float
    stiffness_rot_max_Nm_rad: float
    joint_stiffness_max_Nm_rad: float
    damping_ratio_min: float
    damping_ratio_max: float
    feedforward_force_max_N: float
    feedforward_torque_max_Nm: float
    force_limit_max_N: float
    """Ceiling of a monitor's force threshold."""
    torque_limit_max_Nm: float
    """Ceiling of a monitor's torque threshold."""
    control_rate_hz: float = 1000.0


PANDA_LIMITS = RobotLimits(
    name="panda",
    torque_limits_Nm=(87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0),
    torque_rate_limit_Nm_s=1000.0,
    stiffness_max_N_m=10_000.0,
    stiffness_rot_max_Nm_rad=500.0,
    joint_stiffness_max_Nm_rad=3_000.0,
    damping_ratio_min=0.1,
    damping_ratio_max=5.0,
    feedforward_force_max_N=150.0,
    feedforward_torque_max_Nm=20.0,
    force_limit_max_N=150.0,
    torque_limit_max_Nm=20.0,
)
"""The Franka Emika Panda's limits (the only robot model of the project)."""

ROBOT_LIMITS = PANDA_LIMITS
"""The limits the settings and conditions are checked against."""
