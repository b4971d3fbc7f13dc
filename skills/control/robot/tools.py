"""Tools mounted at the Panda flange: the knife (cutting), the layup roller, the scalpel and the
gripper (grating: a parallel gripper holding the vegetable).

A tool is rigid and welded to the flange: its mass and inertia enter the controller's dynamics model
(`build_pinocchio`) and the simulator's physics model, its geoms (simple primitives, plain data
here) are the shapes the simulator collides with the scene, and its tool-centre point (TCP) is the
frame the impedance controller regulates. The tool frame is the flange frame (panda_link8: z along
the last joint axis, pointing away from the arm) turned by `mount_yaw_rad` about z, like the Franka
hand (-45 deg), so the Panda's usual ready pose has the tool axes aligned with the base axes.
Geoms, centre of mass, inertia and TCP are given in the tool frame.

A tool may carry a wheel (`ToolWheel`, the layup roller): a cylinder on a frictionless axle, a body
of its own with a hinge in the simulator. A free wheel transmits no torque about its axle, so the
inertia the arm carries is the rigid inertia of the tool with the wheel's axial moment removed
(the Schur complement of the wheel's spin coordinate in the full mass matrix); that composite is
`Tool.mass_kg / com_m / inertia_diag_kg_m2` (pinocchio), while the simulator gets the frame parts
(`Tool.frame_*`) and the wheel with its full inertia on its hinge.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ToolGeom:
    """One collision/visual primitive of a tool, in the tool frame."""

    name: str
    type: str
    """"box" (size = half extents, 3), "capsule" or "cylinder" (size = radius, half length)."""
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)


@dataclass(frozen=True)
class ToolWheel:
    """A cylinder free to spin on an axle along tool y, centred at `pos_m` (tool frame).

    Its collision shape is a capsule: the cylindrical part of length `width_m` presses the ply,
    the rounded ends (radius `radius_m`) keep the edges from digging in.
    """

    name: str
    mass_kg: float
    radius_m: float
    width_m: float
    pos_m: tuple[float, float, float]
    rgba: tuple[float, float, float, float] = (0.2, 0.2, 0.22, 1.0)

    @property
    def axial_inertia_kg_m2(self) -> float:
        """Moment of inertia about the axle (solid cylinder)."""
        return 0.5 * self.mass_kg * self.radius_m**2

    @property
    def transverse_inertia_kg_m2(self) -> float:
        """Moment of inertia about a diameter through the centre (solid cylinder)."""
        return self.mass_kg * (3.0 * self.radius_m**2 + self.width_m**2) / 12.0


@dataclass(frozen=True)
class Tool:
    """A rigid tool: inertia (about its centre of mass, tool axes), geoms and TCP offset."""

    name: str
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_diag_kg_m2: tuple[float, float, float]
    tcp_pos_m: tuple[float, float, float]
    """TCP position in the tool frame; the TCP axes are the tool axes."""
    mount_yaw_rad: float = -np.pi / 4
    geoms: tuple[ToolGeom, ...] = field(default_factory=tuple)
    doc: str = ""
    wheel: ToolWheel | None = None
    """A wheel spinning freely on its axle (its rigid part is included in the inertia above)."""
    frame_mass_kg: float | None = None
    frame_com_m: tuple[float, float, float] | None = None
    frame_inertia_diag_kg_m2: tuple[float, float, float] | None = None
    """With a wheel: the inertia of the tool without the wheel (the simulator's tool body)."""

    def __post_init__(self) -> None:
        if self.mass_kg <= 0.0:
            raise ValueError(f"tool {self.name!r}: mass_kg must be > 0, got {self.mass_kg}")
        if min(self.inertia_diag_kg_m2) <= 0.0:
            raise ValueError(f"tool {self.name!r}: inertia_diag_kg_m2 must be positive")

    @property
    def mount_rotation(self) -> np.ndarray:
        """Rotation of the tool frame in the flange frame."""
        c, s = np.cos(self.mount_yaw_rad), np.sin(self.mount_yaw_rad)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    @property
    def inertia_matrix(self) -> np.ndarray:
        return np.diag(self.inertia_diag_kg_m2)


def _box_inertia(mass_kg: float, half: tuple[float, float, float]) -> np.ndarray:
    a, b, c = (2.0 * h for h in half)
    return mass_kg / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def _knife() -> Tool:
    """A kitchen knife in a holder: holder along flange z, blade in the flange x-z plane.

    The cutting edge is the blade's lower (+z) edge, parallel to tool x, so a vertical tool
    (tool z pointing down) saws along x and slices down along z. TCP = middle of the edge.
    """
    holder_half = (0.02, 0.02, 0.04)  # 8 cm holder
    blade_half = (0.08, 0.001, 0.025)  # 16 cm long, 2 mm thick, 5 cm tall blade
    holder_pos = (0.0, 0.0, 0.04)
    blade_pos = (0.0, 0.0, 0.08 + 0.025)
    m_holder, m_blade = 0.15, 0.10
    mass = m_holder + m_blade
    com = (m_holder * np.array(holder_pos) + m_blade * np.array(blade_pos)) / mass
    inertia = np.zeros(3)
    for m, half, pos in ((m_holder, holder_half, holder_pos), (m_blade, blade_half, blade_pos)):
        d = np.array(pos) - com
        inertia += _box_inertia(m, half) + m * (d @ d - d * d)  # parallel axis, diagonal part
    return Tool(
        name="knife",
        mass_kg=mass,
        com_m=tuple(float(c) for c in com),
        inertia_diag_kg_m2=tuple(float(i) for i in inertia),
        tcp_pos_m=(0.0, 0.0, 0.13),
        geoms=(
            ToolGeom("knife_holder", "box", holder_half, holder_pos, (0.15, 0.15, 0.15, 1.0)),
            ToolGeom("knife_blade", "box", blade_half, blade_pos, (0.8, 0.8, 0.85, 1.0)),
        ),
        doc="kitchen knife, edge parallel to tool x, TCP at the middle of the edge",
    )


def _roller() -> Tool:
    """A composite layup roller: a holder along flange z and a wheel on an axle along tool y.

    The wheel (radius 25 mm, 40 mm wide, 0.15 kg) rolls along tool x; with tool z pointing into the
    plate the TCP is the middle of the wheel's contact line, 13.5 cm from the flange.
    """
    holder_half = (0.015, 0.03, 0.04)
    holder_pos = (0.0, 0.0, 0.04)
    m_holder = 0.2
    wheel = ToolWheel("roller_wheel", mass_kg=0.15, radius_m=0.025, width_m=0.04, pos_m=(0.0, 0.0, 0.11))
    frame_inertia = _box_inertia(m_holder, holder_half)
    mass = m_holder + wheel.mass_kg
    com = (m_holder * np.array(holder_pos) + wheel.mass_kg * np.array(wheel.pos_m)) / mass
    # composite about the common centre of mass; the wheel without its axial (tool y) moment
    wheel_rigid = np.array([wheel.transverse_inertia_kg_m2, 0.0, wheel.transverse_inertia_kg_m2])
    inertia = np.zeros(3)
    for m, own, pos in ((m_holder, frame_inertia, holder_pos), (wheel.mass_kg, wheel_rigid, wheel.pos_m)):
        d = np.array(pos) - com
        inertia += own + m * (d @ d - d * d)
    return Tool(
        name="roller",
        mass_kg=mass,
        com_m=tuple(float(c) for c in com),
        inertia_diag_kg_m2=tuple(float(i) for i in inertia),
        tcp_pos_m=(0.0, 0.0, wheel.pos_m[2] + wheel.radius_m),
        geoms=(ToolGeom("roller_holder", "box", holder_half, holder_pos, (0.15, 0.15, 0.15, 1.0)),),
        doc="layup roller, axle along tool y, TCP at the middle of the wheel's contact line",
        wheel=wheel,
        frame_mass_kg=m_holder,
        frame_com_m=holder_pos,
        frame_inertia_diag_kg_m2=tuple(float(i) for i in frame_inertia),
    )


def _scalpel() -> Tool:
    """A scalpel in a holder: holder along flange z, a No. 10-style blade whose edge (TCP at its
    lowest, rearmost point) rises forward along tool x at 45 deg (the sheet model's edge angle).

    The blade geom is a thin box above and in front of the TCP (the simulator's sheet model supplies
    the cutting forces; the geom only shows the blade and keeps it out of the table)."""
    holder_half = (0.012, 0.012, 0.05)  # 10 cm handle in a holder
    blade_half = (0.01, 0.0003, 0.006)
    holder_pos = (0.0, 0.0, 0.05)
    tcp_z = 0.125
    blade_pos = (0.008, 0.0, tcp_z - 0.006)
    m_holder, m_blade = 0.12, 0.01
    mass = m_holder + m_blade
    com = (m_holder * np.array(holder_pos) + m_blade * np.array(blade_pos)) / mass
    inertia = np.zeros(3)
    for m, half, pos in ((m_holder, holder_half, holder_pos), (m_blade, blade_half, blade_pos)):
        d = np.array(pos) - com
        inertia += _box_inertia(m, half) + m * (d @ d - d * d)
    return Tool(
        name="scalpel",
        mass_kg=mass,
        com_m=tuple(float(c) for c in com),
        inertia_diag_kg_m2=tuple(float(i) for i in inertia),
        tcp_pos_m=(0.0, 0.0, tcp_z),
        geoms=(
            ToolGeom("scalpel_holder", "box", holder_half, holder_pos, (0.2, 0.2, 0.25, 1.0)),
            ToolGeom("scalpel_blade", "box", blade_half, blade_pos, (0.85, 0.85, 0.9, 1.0)),
        ),
        doc="scalpel, edge rising forward along tool x at 45 deg, TCP at the edge's lowest point",
    )


def _gripper() -> Tool:
    """A parallel gripper like the Franka hand (0.73 kg): a palm box along flange z and two fingers.

    The fingers close on a vegetable held along tool z (the grating task's object builder adds the
    vegetable itself: its length depends on the run). TCP = between the fingertips, 10.3 cm from the
    flange as on the Franka hand. The vegetable's mass (< 0.1 kg) is left out of the tool's inertia.
    """
    palm_half = (0.025, 0.09, 0.03)
    palm_pos = (0.0, 0.0, 0.03)
    finger_half = (0.01, 0.006, 0.022)
    finger_z = 0.1034 - 0.022
    m_palm, m_finger = 0.65, 0.04
    parts = [(m_palm, palm_half, palm_pos)] + [
        (m_finger, finger_half, (0.0, side * 0.016, finger_z)) for side in (-1.0, 1.0)]
    mass = sum(m for m, _, _ in parts)
    com = sum(m * np.array(pos) for m, _, pos in parts) / mass
    inertia = np.zeros(3)
    for m, half, pos in parts:
        d = np.array(pos) - com
        inertia += _box_inertia(m, half) + m * (d @ d - d * d)
    return Tool(
        name="gripper",
        mass_kg=mass,
        com_m=tuple(float(c) for c in com),
        inertia_diag_kg_m2=tuple(float(i) for i in inertia),
        tcp_pos_m=(0.0, 0.0, 0.1034),
        geoms=(
            ToolGeom("gripper_palm", "box", palm_half, palm_pos, (0.9, 0.9, 0.92, 1.0)),
            ToolGeom("gripper_finger_left", "box", finger_half, (0.0, -0.016, finger_z), (0.2,) * 3 + (1.0,)),
            ToolGeom("gripper_finger_right", "box", finger_half, (0.0, 0.016, finger_z), (0.2,) * 3 + (1.0,)),
        ),
        doc="parallel gripper holding the vegetable along tool z, TCP between the fingertips",
    )


_TOOL_BUILDERS: dict[str, Callable[[], Tool]] = {"knife": _knife, "roller": _roller, "scalpel": _scalpel,
                                                 "gripper": _gripper}


def register_tool(name: str, builder: Callable[[], Tool]) -> None:
    """Make a tool available to scene presets under `name` (one line per tool module)."""
    if name in _TOOL_BUILDERS and _TOOL_BUILDERS[name] is not builder:
        raise ValueError(f"tool {name!r} is registered twice")
    _TOOL_BUILDERS[name] = builder


def tool_names() -> list[str]:
    return sorted(_TOOL_BUILDERS)


def get_tool(name: str) -> Tool:
    """The tool called `name`; ValueError listing the known tools otherwise."""
    if name not in _TOOL_BUILDERS:
        raise ValueError(f"unknown tool {name!r}; known tools: {', '.join(tool_names())}")
    return _TOOL_BUILDERS[name]()
