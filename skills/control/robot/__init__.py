"""The robot model a backend needs to host the controller: the Panda's URDF and pinocchio model,
its joint names, torque and torque-rate limits, and the tools mounted at its flange.

Nothing here imports a simulator: a real-robot backend builds the controller from this package,
and `sim/` builds its MuJoCo model from the same URDF text and tool data.
"""

from skills.control.robot.panda import (
    ARM_JOINTS,
    FLANGE_LINK,
    TCP_FRAME,
    TORQUE_LIMITS_NM,
    TORQUE_RATE_LIMIT_NM_S,
    arm_urdf,
    build_pinocchio,
    robots_dir,
)
from skills.control.robot.tools import Tool, ToolGeom, get_tool, register_tool, tool_names

__all__ = [
    "ARM_JOINTS",
    "FLANGE_LINK",
    "TCP_FRAME",
    "TORQUE_LIMITS_NM",
    "TORQUE_RATE_LIMIT_NM_S",
    "Tool",
    "ToolGeom",
    "arm_urdf",
    "build_pinocchio",
    "get_tool",
    "register_tool",
    "robots_dir",
    "tool_names",
]
