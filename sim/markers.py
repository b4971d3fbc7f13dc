"""The calibration marker on the tool: an ArUco marker printed on a thin plate fixed to the tool.

Object type `tool_marker` (a scene preset lists `{type: tool_marker}`): a visual-only plate (no
collision, no mass) on the tool body, textured with the marker of `perception.calibration.MarkerSpec`.
Its pose on the tool is published in `ctx.info["tool_marker.T_tcp_marker"]` (marker frame in the TCP
frame, OpenCV marker axes: x right, y up on the printed face, z out of it); calibration treats it as
an initial guess and solves for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from perception.calibration.marker import MarkerSpec
from sim.objects import BuildContext, register_object
from skills.control.robot import get_tool

__all__ = ["ToolMarkerParams", "add_marker_plate", "marker_pose_in_tool"]


@dataclass(frozen=True)
class ToolMarkerParams:
    """Marker (dictionary, id, side of the black square) and where it sits on the tool.

    center_tool_m: centre of the printed face in the tool frame; the face looks along tool +x with
    the marker's y axis along tool -z (up when the tool points down).
    """

    name: str = "tool_marker"
    dictionary: str = "DICT_4X4_50"
    marker_id: int = 7
    side_m: float = 0.06
    tool: str = "knife"
    center_tool_m: tuple[float, float, float] = (0.0215, 0.0, 0.04)
    plate_thickness_m: float = 0.001


_R_TOOL_MARKER = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
"""Marker axes in the tool frame: x = -y_tool, y = -z_tool, z = +x_tool."""


def marker_pose_in_tool(p: ToolMarkerParams) -> np.ndarray:
    """4x4 pose of the marker frame in the tool frame."""
    T = np.eye(4)
    T[:3, :3] = _R_TOOL_MARKER
    T[:3, 3] = p.center_tool_m
    return T


def _plate_mesh(side_m: float, thickness_m: float) -> tuple[list, list, list]:
    """A thin box in marker coordinates, front face at z = 0 with texture coordinates over it."""
    s = side_m / 2.0
    xy = [(-s, s), (s, s), (s, -s), (-s, -s)]  # top-left, top-right, bottom-right, bottom-left
    verts, uv = [], []
    for z in (0.0, -thickness_m):
        for x, y in xy:
            verts += [x, y, z]
            uv += [(x + s) / side_m, (s - y) / side_m]
    front = [0, 3, 2, 0, 2, 1]  # counter-clockwise seen from +z
    back = [4, 5, 6, 4, 6, 7]
    sides = []
    for i in range(4):
        j = (i + 1) % 4
        sides += [i, j, 4 + j, i, 4 + j, 4 + i]
    return verts, front + back + sides, uv


def add_marker_plate(ctx: BuildContext, body: mujoco.MjsBody, name: str, spec_marker: MarkerSpec,
                     T_body_marker: np.ndarray, thickness_m: float = 0.001) -> None:
    """A visual-only plate printed with `spec_marker` on `body`, its marker frame at `T_body_marker`
    (OpenCV marker axes: x right, y up on the printed face, z out of it)."""
    ctx.spec.compiler.discardvisual = False  # the URDF default would drop the marker's material
    image = spec_marker.texture(pixels_per_cell=32, quiet_cells=1)
    plate_side = spec_marker.texture_side_m(quiet_cells=1)
    tex = ctx.spec.add_texture(
        name=f"{name}_tex",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        width=image.shape[1],
        height=image.shape[0],
        nchannel=3,
    )
    tex.data = image.tobytes()
    mat = ctx.spec.add_material(name=f"{name}_mat")
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    mat.specular = 0.0
    mat.shininess = 0.0
    mat.reflectance = 0.0
    verts, faces, uv = _plate_mesh(plate_side, thickness_m)
    mesh = ctx.spec.add_mesh(name=f"{name}_mesh")
    mesh.uservert = verts
    mesh.userface = faces
    mesh.usertexcoord = uv
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(T_body_marker)[:3, :3].flatten())
    geom = body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=mesh.name,
        material=mat.name,
        pos=list(np.asarray(T_body_marker)[:3, 3]),
        quat=list(quat),
    )
    # no collisions: nothing has contype bit 8; not 0/0, which the URDF compiler discards as visual-only
    geom.contype = 0
    geom.conaffinity = 8
    geom.mass = 0.0
    geom.density = 0.0


@register_object("tool_marker", ToolMarkerParams)
def build_tool_marker(ctx: BuildContext, p: ToolMarkerParams) -> None:
    spec_marker = MarkerSpec(p.dictionary, p.marker_id, p.side_m)
    T = marker_pose_in_tool(p)
    add_marker_plate(ctx, ctx.spec.body("tool"), p.name, spec_marker, T, p.plate_thickness_m)
    T_tcp_tool = np.eye(4)
    T_tcp_tool[:3, 3] = -np.asarray(get_tool(p.tool).tcp_pos_m)
    ctx.info[f"{p.name}.T_tcp_marker"] = T_tcp_tool @ T
    ctx.info[f"{p.name}.spec"] = spec_marker
