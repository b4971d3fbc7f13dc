"""The Panda + tool as a MuJoCo model, built from the same URDF text and tool data as the
controller's pinocchio model (`skills.control.robot`).

MuJoCo reads the URDF with a `<mujoco>` compiler element added (keep the mesh paths, drop visuals,
keep every body), the tool's inertia and geoms are attached at the flange, and torque motors get the
robot model's limits, so the dynamics of the two models agree to numerical precision
(see tests/sim/test_sim_robot_model.py).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from functools import lru_cache

import mujoco
import numpy as np

from skills.control.robot import ARM_JOINTS, FLANGE_LINK, TCP_FRAME, TORQUE_LIMITS_NM, Tool, arm_urdf
from skills.control.robot.tools import ToolWheel

ROBOT_CONTYPE = 1
ROBOT_CONAFFINITY = 0
"""Collision bits: robot geoms collide with the scene (conaffinity 1) but not with each other."""


@lru_cache(maxsize=1)
def mujoco_urdf() -> str:
    """The arm URDF with the compiler settings MuJoCo needs to read it as pinocchio does."""
    root = ET.fromstring(arm_urdf())
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", strippath="false", discardvisual="true", fusestatic="false")
    return ET.tostring(root, encoding="unicode")


def robot_spec(tool: Tool, timestep_s: float = 0.001) -> mujoco.MjSpec:
    """A MuJoCo spec with the arm, the tool, the flange F/T sensor and the torque motors.

    Scenes add their objects to this spec. The robot base sits at the world origin (base frame =
    world frame). Names: bodies `panda_link0..8` and `tool`, the tool's geom names, sites `tcp` and
    `ft_sensor`, sensors `ft_force`, `ft_torque`, motors `motor1..7`.
    """
    spec = mujoco.MjSpec.from_string(mujoco_urdf())
    spec.option.timestep = timestep_s
    for geom in spec.geoms:
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
    flange = spec.body(FLANGE_LINK)
    half = tool.mount_yaw_rad / 2.0
    body = flange.add_body(name="tool", quat=[np.cos(half), 0.0, 0.0, np.sin(half)])
    body.explicitinertial = True
    if tool.wheel is None:
        body.mass = tool.mass_kg
        body.ipos = list(tool.com_m)
        body.inertia = list(tool.inertia_diag_kg_m2)
    else:
        body.mass = tool.frame_mass_kg
        body.ipos = list(tool.frame_com_m)
        body.inertia = list(tool.frame_inertia_diag_kg_m2)
        _add_wheel(body, tool.wheel)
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


def _add_wheel(tool_body: mujoco.MjsBody, wheel: ToolWheel) -> None:
    """The wheel as a body on a frictionless hinge along tool y (its z axis), capsule-shaped."""
    c = np.cos(-np.pi / 4)
    body = tool_body.add_body(name=wheel.name, pos=list(wheel.pos_m), quat=[c, -c, 0.0, 0.0])  # z -> tool y
    body.explicitinertial = True
    body.mass = wheel.mass_kg
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = [wheel.transverse_inertia_kg_m2, wheel.transverse_inertia_kg_m2, wheel.axial_inertia_kg_m2]
    body.add_joint(name=f"{wheel.name}_axle", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, 0.0, 1.0])
    geom = body.add_geom(name=wheel.name, rgba=list(wheel.rgba))
    geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    geom.size = [wheel.radius_m, 0.5 * wheel.width_m, 0.0]
    geom.contype = ROBOT_CONTYPE
    geom.conaffinity = ROBOT_CONAFFINITY
    geom.mass = 0.0
    geom.density = 0.0
