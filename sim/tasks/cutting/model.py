"""Fracture-energy cutting model (Atkins-style pressing and slicing), independent of any simulator.

A straight blade edge engaged over a length w with an uncut ligament of toughness G_c feels, for a
slice/push ratio xi = (edge speed along the edge) / (speed into the material),

    push force   P = G_c w / (1 + xi^2)          (against the feed, +z of the object frame)
    slice force  S = xi G_c w / (1 + xi^2)       (against the motion along the edge)

so that P v_n + S v_t = G_c w v_n: all the work goes into new cut area. The cut plane is sampled
in `n_cells` strips across the object (along y); each strip has a crack front height that only
moves down. Ahead of the front the tissue is an elastic foundation (stiffness per unit edge
length), so that a blade at rest is held by the material and the force rises continuously to the
fracture level; once the elastic force reaches G_c / (1 + xi^2) the front advances with the edge.
A blade in an existing cut (above the front) feels only face friction and the cut walls' lateral
restraint. When every strip's front has reached the bottom of the section the object is cut
through; below that the blade meets the board, which is the rigid-body simulator's job.

The step over the cut planes and their strips (`sim.tasks.cutting.strips`) is compiled with numba: a
step costs a few microseconds, so the model can run at the physics rate. Only looking up the section
of a new cut plane (the blade reaching uncut tissue away from every cut) is Python.

Frames. Everything is expressed in the object frame (see `sim.tasks.cutting.shapes`): x along the
object's long axis, z up, origin on the board. The blade's edge site frame has its origin at the
middle of the edge, its x axis along the edge, its z axis from the edge towards the spine and its
y axis normal to the blade faces. The returned wrench is the one the material applies to the blade,
with the torque taken about the edge site.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.tasks.cutting.materials import Material
from sim.tasks.cutting.shapes import Section
from sim.tasks.cutting.strips import CONTACT, NEW_CUT, TOTALS, advance_cuts, empty_out, try_new_cut


@dataclass(frozen=True)
class Blade:
    """Knife blade geometry: straight edge of `edge_length_m`, face height `height_m` above the edge.

    The defaults are the simulated kitchen knife (`skills.control.robot.tools`: 16 cm long, 5 cm tall blade).
    """

    edge_length_m: float = 0.16
    height_m: float = 0.05


@dataclass(frozen=True)
class CuttingNumerics:
    """Discretisation and regularisation of the model (numerical, not material, parameters).

    edge_stiffness_N_m2: elastic foundation ahead of the crack front per unit edge length; high
        enough that the elastic indentation at fracture (G_c / k, 0.02-0.3 mm) is negligible, low
        enough to stay stable with explicit force application at 1 kHz.
    edge_damping_N_s_m2: viscous part of that foundation (damps the blade's bounce on first contact).
    feed_speed_min_m_s: feed speed below which xi is computed with this speed (avoids 0/0).
    slice_ratio_max: cap on xi (a real edge has finite sharpness; Atkins reports gains levelling off).
    friction_speed_m_s: regularised Coulomb friction, full strength above about this sliding speed.
    lateral_damping_s: damping of the lateral restraint as a time constant (c = k_lat * tau).
    plane_tolerance_m: a blade within this distance of an existing cut plane re-enters that cut.
    final_ligament_m: a strip tears through when the fracturing edge comes this close to the bottom:
        a thin layer pressed by the blade onto the rigid board is crushed and separates (and the
        blade resting on the board, slightly tilted, would otherwise leave a ligament of a few tenths
        of a millimetre uncut). The toughness of that last layer is booked as `torn_energy_J`.
    """

    n_cells: int = 64
    edge_stiffness_N_m2: float = 5.0e6
    edge_damping_N_s_m2: float = 1.0e3
    feed_speed_min_m_s: float = 1.0e-3
    slice_ratio_max: float = 10.0
    friction_speed_m_s: float = 5.0e-3
    lateral_damping_s: float = 2.0e-3
    plane_tolerance_m: float = 0.004
    final_ligament_m: float = 1.0e-3


@dataclass
class Cut:
    """One cut plane x = x_m through a cross-section, sampled in strips across y.

    `strips` holds one column per strip: rows y, z_bottom, z_top and z_front, the crack front height
    (tissue between z_bottom and z_front is still uncut).
    """

    x_m: float
    section: Section
    dy_m: float
    strips: np.ndarray
    geometry: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = self.section
        self.geometry = np.array([self.dy_m, self.x_m, s.half_width_m, s.half_height_m, s.z_center_m])

    @classmethod
    def through(cls, x_m: float, section: Section, n_cells: int) -> Cut:
        hw = section.half_width_m
        dy = 2.0 * hw / n_cells
        y = -hw + (np.arange(n_cells) + 0.5) * dy
        half = section.half_height_m * np.sqrt(np.clip(1.0 - (y / hw) ** 2, 0.0, None))
        z_top = section.z_center_m + half
        return cls(x_m, section, dy, np.array([y, section.z_center_m - half, z_top, z_top]))

    @property
    def y_m(self) -> np.ndarray:
        return self.strips[0]

    @property
    def z_bottom_m(self) -> np.ndarray:
        return self.strips[1]

    @property
    def z_top_m(self) -> np.ndarray:
        return self.strips[2]

    @property
    def z_front_m(self) -> np.ndarray:
        """Crack front height per strip (a view: it changes as the cut grows)."""
        return self.strips[3]

    @property
    def cut_area_m2(self) -> float:
        return float(np.sum(self.z_top_m - self.z_front_m) * self.dy_m)

    @property
    def section_area_m2(self) -> float:
        """Area of the sampled section (pi * a * b up to the strip discretisation)."""
        return float(np.sum(self.z_top_m - self.z_bottom_m) * self.dy_m)

    @property
    def cut_fraction(self) -> float:
        return self.cut_area_m2 / self.section_area_m2

    @property
    def depth_m(self) -> float:
        """Crack depth below the section's top: deepest point of the front."""
        return float(self.section.z_top_m - np.min(self.z_front_m))

    @property
    def through_cells(self) -> np.ndarray:
        return self.z_front_m <= self.z_bottom_m + 1e-9

    @property
    def cut_through(self) -> bool:
        return bool(np.all(self.through_cells))


@dataclass(slots=True)
class CuttingStep:
    """Result of one model step: the wrench on the blade and what made it up (object frame)."""

    force_N: np.ndarray
    torque_Nm: np.ndarray
    """About the edge site."""
    push_N: float = 0.0
    """Fracture / elastic resistance against the feed (+z)."""
    slice_N: float = 0.0
    """Magnitude of the fracture force along the edge."""
    friction_N: float = 0.0
    """Magnitude of the blade-face friction."""
    lateral_N: float = 0.0
    """Magnitude of the cut walls' restraint normal to the cut plane."""
    engaged_length_m: float = 0.0
    """Edge length pressing on uncut tissue (w)."""
    fracturing_length_m: float = 0.0
    """Part of w where the front advanced this step."""
    slice_ratio: float = 0.0
    """xi at the edge site."""
    embedded_area_m2: float = 0.0
    """Blade face area inside the object (one face)."""
    fracture_energy_J: float = 0.0
    """Toughness times the cut area created this step (including torn ligaments)."""
    torn_energy_J: float = 0.0
    """Part of fracture_energy_J from final ligaments torn without work of the blade forces."""
    friction_power_W: float = 0.0
    """Power dissipated by face friction this step (>= 0)."""
    in_contact: bool = False


MIN_EDGE_ACROSS = 0.2
"""The edge must have at least this component across the object (|e_y|) to cut it."""


def model_params(material: Material, blade: Blade, numerics: CuttingNumerics) -> np.ndarray:
    """The fixed parameters of `cut_strips` (layout `sim.tasks.cutting.strips.PARAMS`)."""
    skin, core, n = material.skin, material.core, numerics
    xi_max = n.slice_ratio_max if material.slice_ratio_max is None else min(n.slice_ratio_max,
                                                                            material.slice_ratio_max)
    return np.array([
        0.5 * blade.edge_length_m, blade.height_m, material.toughness_J_m2,
        skin.toughness_J_m2 if skin else 0.0, skin.thickness_m if skin else 0.0,
        core.toughness_J_m2 if core else 0.0, core.radius_fraction if core else 0.0,
        2.0 * material.friction_coefficient * material.face_pressure_Pa, material.lateral_stiffness_N_m3,
        n.edge_stiffness_N_m2, n.edge_damping_N_s_m2, n.feed_speed_min_m_s, xi_max,
        n.friction_speed_m_s, n.lateral_damping_s, n.final_ligament_m,
    ])


def _zero_step() -> CuttingStep:
    return CuttingStep(force_N=np.zeros(3), torque_Nm=np.zeros(3))


@dataclass
class CuttingModel:
    """Cutting state of one object plus the step function that turns blade motion into a wrench."""

    material: Material
    blade: Blade = field(default_factory=Blade)
    numerics: CuttingNumerics = field(default_factory=CuttingNumerics)
    cuts: list[Cut] = field(default_factory=list)
    """The cut planes, oldest first (their strips are rows of the model's compiled state)."""
    _out: np.ndarray = field(default_factory=empty_out, repr=False)
    _params: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._params = model_params(self.material, self.blade, self.numerics)
        shape = self.material.shape
        self._bounds = np.array([shape.length_m, shape.max_half_width_m, shape.height_m, MIN_EDGE_ACROSS,
                                 self.numerics.plane_tolerance_m])
        self._totals = np.zeros(len(TOTALS))
        self._planes = np.zeros((0, 4, self.numerics.n_cells))
        self._geometry = np.zeros((0, 5))
        self._n_planes = 0
        self._store_cuts()

    @property
    def fracture_energy_J(self) -> float:
        """Total toughness x cut area created so far."""
        return float(self._totals[0])

    @property
    def torn_energy_J(self) -> float:
        """Part of fracture_energy_J from final ligaments that tore when the edge reached the bottom."""
        return float(self._totals[1])

    @property
    def misaligned_steps(self) -> int:
        """Steps with the blade in the object's bounds but its edge along the object's axis (within
        ~78 degrees of it): lengthwise cuts are outside the model, so these steps apply no force."""
        return int(self._totals[2])

    def reset(self) -> None:
        self.cuts.clear()
        self._totals[:] = 0.0
        self._store_cuts()

    @property
    def cut_through(self) -> bool:
        return any(c.cut_through for c in self.cuts)

    @property
    def crack_depth_m(self) -> float:
        return max((c.depth_m for c in self.cuts), default=0.0)

    @property
    def cut_fraction(self) -> float:
        return max((c.cut_fraction for c in self.cuts), default=0.0)

    def _store_cuts(self, capacity: int = 4) -> None:
        """Copy the cuts' strips and geometry into the compiled state's rows (at least `capacity`)
        and make each cut's arrays views of its rows, so that the compiled step updates the cuts."""
        n = len(self.cuts)
        capacity = max(capacity, n + 1)  # a spare row for a new cut's trial
        planes = np.zeros((capacity, 4, self.numerics.n_cells))
        geometry = np.zeros((capacity, 5))
        for k, cut in enumerate(self.cuts):
            planes[k], geometry[k] = cut.strips, cut.geometry
            cut.strips, cut.geometry = planes[k], geometry[k]
        self._planes, self._geometry, self._n_planes = planes, geometry, n
        self._publish()

    def _adopt_row(self, x_m: float, section: Section) -> None:
        """Keep row n of the compiled state (filled by `try_new_cut`) as a new cut, with a spare row
        after it for the next trial."""
        k = self._n_planes
        cut = Cut(x_m, section, float(self._geometry[k, 0]), self._planes[k])
        cut.geometry = self._geometry[k]
        self.cuts.append(cut)
        self._n_planes = k + 1
        if self._n_planes == self._planes.shape[0]:
            self._store_cuts(2 * self._planes.shape[0])
        else:
            self._publish()

    def _publish(self) -> None:
        """Refresh what `compiled_state` returns (after the rows moved or the number of cuts changed)."""
        self._compiled_args = (self._planes, self._geometry, self._n_planes, self._bounds, self._params,
                               self._out, self._totals)

    @property
    def output(self) -> np.ndarray:
        """The last step's output array (`sim.tasks.cutting.strips.OUT`), written in place by each step."""
        return self._out

    def compiled_state(self) -> tuple:
        """The model's arguments of `sim.tasks.cutting.strips.advance_cuts`: (planes, geometry,
        n_cuts, bounds, params) before the blade motion, (out, totals) after it; for a simulator's
        kernel that runs the step inside its own compiled call (then `advance_new_cut` on NEW_CUT)."""
        if self._n_planes != len(self.cuts):  # the list was changed from outside (e.g. cleared)
            self._store_cuts()
        return self._compiled_args

    def step(
        self,
        edge_position_m: np.ndarray,
        edge_rotation: np.ndarray,
        linear_velocity_m_s: np.ndarray,
        angular_velocity_rad_s: np.ndarray,
        dt_s: float,
        edge_mass_kg: float = math.inf,
    ) -> CuttingStep:
        """Advance the cut by one time step and return the wrench the material applies to the blade.

        edge_position_m (3), edge_rotation (3x3, columns = edge-site axes), linear/angular velocity
        of the edge site (3 each): all relative to the object, in the object frame. dt_s > 0.
        edge_mass_kg: the blade's apparent mass along the edge when a simulator integrates its motion
        (inf for a blade driven kinematically). The slice force S(v_t) behaves like a damper along
        the edge whose coefficient S / |v_t| = G_c w / v_n grows without bound as the feed slows; an
        explicit step with it would overshoot (the blade chatters along the edge at the step rate).
        With a finite mass it is applied linearly implicitly, S / (1 + (S / |v_t|) dt / m): the
        backward-Euler force of that damper, equal to S when S / |v_t| << m / dt.
        """
        p = np.ascontiguousarray(edge_position_m, dtype=float).reshape(3)
        R = np.asarray(edge_rotation, dtype=float).reshape(3, 3)
        v = np.ascontiguousarray(linear_velocity_m_s, dtype=float).reshape(3)
        w_ang = np.ascontiguousarray(angular_velocity_rad_s, dtype=float).reshape(3)
        if not dt_s > 0.0:
            raise ValueError(f"CuttingModel.step: dt_s must be > 0, got {dt_s!r}")
        e = np.ascontiguousarray(R[:, 0])
        if not math.isfinite(p @ p + v @ v + w_ang @ w_ang + e @ e):
            raise ValueError("CuttingModel.step: blade pose/velocity contains NaN or inf")
        return self.advance(p, e, v, w_ang, dt_s, edge_mass_kg)

    def advance(self, p: np.ndarray, e: np.ndarray, v: np.ndarray, w_ang: np.ndarray, dt_s: float,
                edge_mass_kg: float = math.inf) -> CuttingStep:
        """`step` on checked inputs: p, e (the edge direction, R[:, 0]), v, w_ang contiguous float
        3-vectors, all finite, dt_s > 0 (the simulator's hook checks them in its compiled kernel)."""
        self.advance_wrench(p, e, v, w_ang, dt_s, edge_mass_kg)
        return self.last_step()

    def advance_wrench(self, p: np.ndarray, e: np.ndarray, v: np.ndarray, w_ang: np.ndarray, dt_s: float,
                       edge_mass_kg: float = math.inf) -> np.ndarray | None:
        """`advance` without building its `CuttingStep`, for the per-step hook: the model's output
        array (`sim.tasks.cutting.strips.OUT`; the wrench is its first six entries) when the blade is
        in contact, None when it is not. `last_step` builds the step from it."""
        planes, geometry, n_cuts, bounds, params, out, totals = self.compiled_state()
        status = advance_cuts(planes, geometry, n_cuts, bounds, params, p, e, v, w_ang, dt_s, edge_mass_kg,
                              out, totals)
        if status == NEW_CUT:
            return self.advance_new_cut(p, e, v, w_ang, dt_s, edge_mass_kg)
        return out if status == CONTACT else None

    def advance_new_cut(self, p: np.ndarray, e: np.ndarray, v: np.ndarray, w_ang: np.ndarray, dt_s: float,
                        edge_mass_kg: float) -> np.ndarray | None:
        """The rest of `advance_wrench` after `advance_cuts` found no cut plane at the edge: a new
        cut at x = totals[4] when the edge presses on uncut tissue there (as `advance_wrench`)."""
        x_mid = float(self._totals[4])
        section = self.material.shape.section(x_mid)
        if section is None:
            return None
        planes, geometry, n_cuts, _, params, out, totals = self.compiled_state()
        if try_new_cut(planes, geometry, n_cuts, x_mid, section.half_width_m, section.half_height_m,
                       section.z_center_m, self.numerics.n_cells, p, e, v, w_ang, params, dt_s, edge_mass_kg,
                       out, totals):
            self._adopt_row(x_mid, section)
        return out if totals[3] else None

    def last_step(self) -> CuttingStep:
        """The last `advance_wrench`'s result as a `CuttingStep`."""
        if not self._totals[3]:
            return _zero_step()
        o = self._out.tolist()
        return CuttingStep(
            force_N=self._out[0:3].copy(),
            torque_Nm=self._out[3:6].copy(),
            push_N=o[6],
            slice_N=abs(o[7]),
            friction_N=math.hypot(o[8], o[9]),
            lateral_N=abs(o[10]),
            engaged_length_m=o[11],
            fracturing_length_m=o[12],
            slice_ratio=o[23],
            embedded_area_m2=o[13],
            fracture_energy_J=o[14],
            torn_energy_J=o[18],
            friction_power_W=o[15],
            in_contact=True,
        )
