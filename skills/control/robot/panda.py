"""The Franka Panda from the `example-robot-data` package, as a pinocchio model.

The URDF text is the package's `panda.urdf` with the hand and fingers removed (a tool is mounted at
the flange `panda_link8` instead), visual meshes dropped (they are `.dae` files no physics engine
here reads) and `package://` paths resolved to the installed package. `build_pinocchio` adds the
tool's inertia and a `tcp` frame; the simulator builds its physics model from the same text and
tool (`sim.robot_model`), so both agree to numerical precision (tests/sim/test_sim_robot_model.py).
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from skills.control.dynamics import ArmModel
from skills.control.limits import PANDA_LIMITS
from skills.control.robot.tools import Tool

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FLANGE_LINK = "panda_link8"
TCP_FRAME = "tcp"
TORQUE_LIMITS_NM = np.array(PANDA_LIMITS.torque_limits_Nm)
"""Panda joint torque limits (N m): the controller's saturation and the simulator's motor range."""
TORQUE_RATE_LIMIT_NM_S = PANDA_LIMITS.torque_rate_limit_Nm_s
"""Panda joint torque-rate limit (N m/s): the controller never changes a torque faster."""

_PACKAGE_PREFIX = "package://example-robot-data/robots/"
_DROPPED_LINKS = ("panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger")


@lru_cache(maxsize=1)
def robots_dir() -> Path:
    """The installed `example-robot-data` robots folder (found from the package's file list)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise RuntimeError("example-robot-data is not installed; `pip install example-robot-data`") from exc
    for f in dist.files or ():
        if str(f).endswith("panda_description/urdf/panda.urdf"):
            return Path(str(dist.locate_file(f))).parents[2]
    raise RuntimeError("example-robot-data is installed but has no panda_description/urdf/panda.urdf")


@lru_cache(maxsize=1)
def arm_urdf() -> str:
    """The Panda arm URDF (links 0-8, no hand, no visuals) with absolute mesh paths."""
    root = ET.parse(robots_dir() / "panda_description" / "urdf" / "panda.urdf").getroot()
    for link in list(root.findall("link")):
        if link.get("name") in _DROPPED_LINKS:
            root.remove(link)
            continue
        for visual in link.findall("visual"):
            link.remove(visual)
    for joint in list(root.findall("joint")):
        if joint.find("child").get("link") in _DROPPED_LINKS:
            root.remove(joint)
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        if filename.startswith(_PACKAGE_PREFIX):
            mesh.set("filename", str(robots_dir() / filename[len(_PACKAGE_PREFIX) :]))
    return ET.tostring(root, encoding="unicode")


def build_pinocchio(tool: Tool) -> ArmModel:
    """Pinocchio model of the arm with `tool` welded to the flange and a `tcp` frame."""
    model = pin.buildModelFromXML(arm_urdf())
    flange_id = model.getFrameId(FLANGE_LINK)
    flange = model.frames[flange_id]
    joint_id = flange.parentJoint
    inertia = pin.Inertia(tool.mass_kg, np.array(tool.com_m), tool.inertia_matrix)
    mount = flange.placement * pin.SE3(tool.mount_rotation, np.zeros(3))
    model.appendBodyToJoint(joint_id, inertia, mount)
    tcp_placement = mount * pin.SE3(np.eye(3), np.array(tool.tcp_pos_m))
    tcp_id = model.addFrame(pin.Frame(TCP_FRAME, joint_id, flange_id, tcp_placement, pin.FrameType.OP_FRAME))
    return ArmModel(
        model=model,
        tcp_frame_id=tcp_id,
        torque_limits_Nm=TORQUE_LIMITS_NM.copy(),
        q_min=model.lowerPositionLimit.copy(),
        q_max=model.upperPositionLimit.copy(),
        torque_rate_limit_Nm_s=TORQUE_RATE_LIMIT_NM_S,
        joint_names=ARM_JOINTS,
    )
