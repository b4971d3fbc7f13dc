"""The Franka Panda from the `example-robot-data` package, as a pinocchio and a MuJoCo model.

Both models come from the same URDF text: the package's `panda.urdf` with the hand and fingers
removed (a tool is mounted at the flange `panda_link8` instead), visual meshes dropped (MuJoCo cannot
read the `.dae` files) and `package://` paths resolved to the installed package. The tool's inertia
is added to both models, so dynamics agree to numerical precision (see tests/test_sim_robot_model.py).
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from sim.tools import Tool
from skills.control.dynamics import ArmModel

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FLANGE_LINK = "panda_link8"
TCP_FRAME = "tcp"
TORQUE_LIMITS_NM = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""Panda joint torque limits (N m), used for the MuJoCo motors and the controller's saturation."""

_PACKAGE_PREFIX = "package://example-robot-data/robots/"
_DROPPED_LINKS = ("panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger")

ROBOT_CONTYPE = 1
ROBOT_CONAFFINITY = 0
"""Collision bits: robot geoms collide with the scene (conaffinity 1) but not with each other."""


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
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", strippath="false", discardvisual="true", fusestatic="false")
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
    )


def robot_spec(tool: Tool, timestep_s: float = 0.001) -> mujoco.MjSpec:
    """A MuJoCo spec with the arm, the tool, the flange F/T sensor and the torque motors.

    Scenes add their objects to this spec. The robot base sits at the world origin (base frame =
    world frame). Names: bodies `panda_link0..8` and `tool`, the tool's geom names, sites `tcp` and
    `ft_sensor`, sensors `ft_force`, `ft_torque`, motors `motor1..7`.
    """
    spec = mujoco.MjSpec.from_string(arm_urdf())
    spec.option.timestep = timestep_s
    for geom in spec.geoms:
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
    flange = spec.body(FLANGE_LINK)
    half = tool.mount_yaw_rad / 2.0
    body = flange.add_body(name="tool", quat=[np.cos(half), 0.0, 0.0, np.sin(half)])
    body.explicitinertial = True
    body.mass = tool.mass_kg
    body.ipos = list(tool.com_m)
    body.inertia = list(tool.inertia_diag_kg_m2)
    for g in tool.geoms:
        geom = body.add_geom(name=g.name, pos=list(g.pos), rgba=list(g.rgba))
        geom.type = {
            "box": mujoco.mjtGeom.mjGEOM_BOX,
            "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
            "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
        }[g.type]
        geom.size = list(g.size) + [0.0] * (3 - len(g.size))
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
        geom.mass = 0.0
        geom.density = 0.0
    body.add_site(name="ft_sensor", pos=[0.0, 0.0, 0.0])
    body.add_site(name=TCP_FRAME, pos=list(tool.tcp_pos_m), size=[0.005, 0.005, 0.005])
    spec.add_sensor(name="ft_force", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname="ft_sensor")
    spec.add_sensor(name="ft_torque", type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname="ft_sensor")
    for i, (joint, limit) in enumerate(zip(ARM_JOINTS, TORQUE_LIMITS_NM, strict=True), start=1):
        spec.add_actuator(
            name=f"motor{i}",
            target=joint,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrllimited=True,
            ctrlrange=[-limit, limit],
            gainprm=[1.0] + [0.0] * 9,
        )
    return spec
