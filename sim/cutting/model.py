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

Frames. Everything is expressed in the object frame (see `sim.cutting.shapes`): x along the
object's long axis, z up, origin on the board. The blade's edge site frame has its origin at the
middle of the edge, its x axis along the edge, its z axis from the edge towards the spine and its
y axis normal to the blade faces. The returned wrench is the one the material applies to the blade,
with the torque taken about the edge site.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim.cutting.materials import Material
from sim.cutting.shapes import Section


@dataclass(frozen=True)
class Blade:
    """Knife blade geometry: straight edge of `edge_length_m`, face height `height_m` above the edge.

    The defaults are the simulated kitchen knife (`sim.tools`: 16 cm long, 5 cm tall blade).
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
    final_ligament_m: a strip tears through when the fracturing edge comes this close to the bottom
        (the edge has a finite radius and stops on the board, where the elastic indentation ahead of
        the front would otherwise leave a ligament of G_c / k uncut).
    """

    n_cells: int = 64
    edge_stiffness_N_m2: float = 5.0e6
    edge_damping_N_s_m2: float = 1.0e3
    feed_speed_min_m_s: float = 1.0e-3
    slice_ratio_max: float = 10.0
    friction_speed_m_s: float = 5.0e-3
    lateral_damping_s: float = 2.0e-3
    plane_tolerance_m: float = 0.004
    final_ligament_m: float = 2.0e-4


@dataclass
class Cut:
    """One cut plane x = x_m through a cross-section, sampled in strips across y."""

    x_m: float
    section: Section
    y_m: np.ndarray
    dy_m: float
    z_bottom_m: np.ndarray
    z_top_m: np.ndarray
    z_front_m: np.ndarray
    """Crack front height per strip: tissue between z_bottom and z_front is still uncut."""

    @classmethod
    def through(cls, x_m: float, section: Section, n_cells: int) -> Cut:
        hw = section.half_width_m
        dy = 2.0 * hw / n_cells
        y = -hw + (np.arange(n_cells) + 0.5) * dy
        half = section.half_height_m * np.sqrt(np.clip(1.0 - (y / hw) ** 2, 0.0, None))
        z_top = section.z_center_m + half
        return cls(x_m, section, y, dy, section.z_center_m - half, z_top, z_top.copy())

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


@dataclass(frozen=True)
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
    """Toughness times the cut area created this step."""
    friction_power_W: float = 0.0
    """Power dissipated by face friction this step (>= 0)."""
    in_contact: bool = False


def _zero_step() -> CuttingStep:
    return CuttingStep(force_N=np.zeros(3), torque_Nm=np.zeros(3))


@dataclass
class CuttingModel:
    """Cutting state of one object plus the step function that turns blade motion into a wrench."""

    material: Material
    blade: Blade = field(default_factory=Blade)
    numerics: CuttingNumerics = field(default_factory=CuttingNumerics)
    cuts: list[Cut] = field(default_factory=list)
    fracture_energy_J: float = 0.0
    """Total toughness x cut area created so far."""

    def reset(self) -> None:
        self.cuts.clear()
        self.fracture_energy_J = 0.0

    @property
    def cut_through(self) -> bool:
        return any(c.cut_through for c in self.cuts)

    @property
    def crack_depth_m(self) -> float:
        return max((c.depth_m for c in self.cuts), default=0.0)

    @property
    def cut_fraction(self) -> float:
        return max((c.cut_fraction for c in self.cuts), default=0.0)

    def _find_cut(self, x_m: float) -> Cut | None:
        best, best_d = None, self.numerics.plane_tolerance_m
        for c in self.cuts:
            d = abs(c.x_m - x_m)
            if d <= best_d:
                best, best_d = c, d
        return best

    def step(
        self,
        edge_position_m: np.ndarray,
        edge_rotation: np.ndarray,
        linear_velocity_m_s: np.ndarray,
        angular_velocity_rad_s: np.ndarray,
        dt_s: float,
    ) -> CuttingStep:
        """Advance the cut by one time step and return the wrench the material applies to the blade.

        edge_position_m (3), edge_rotation (3x3, columns = edge-site axes), linear/angular velocity
        of the edge site (3 each): all relative to the object, in the object frame. dt_s > 0.
        """
        p = np.asarray(edge_position_m, dtype=float).reshape(3)
        R = np.asarray(edge_rotation, dtype=float).reshape(3, 3)
        v = np.asarray(linear_velocity_m_s, dtype=float).reshape(3)
        w_ang = np.asarray(angular_velocity_rad_s, dtype=float).reshape(3)
        if not dt_s > 0.0:
            raise ValueError(f"CuttingModel.step: dt_s must be > 0, got {dt_s!r}")
        if not np.isfinite(p.sum() + R.sum() + v.sum() + w_ang.sum()):
            raise ValueError("CuttingModel.step: blade pose/velocity contains NaN or inf")

        shape = self.material.shape
        num = self.numerics
        half_len = 0.5 * self.blade.edge_length_m
        e = R[:, 0]
        # Fast exit: the whole blade is above the object, or the edge does not run across the object.
        if p[2] - half_len * abs(e[2]) > shape.height_m or abs(e[1]) < 0.2:
            return _zero_step()

        s_mid = float(np.clip(-p[1] / e[1], -half_len, half_len))
        x_mid = p[0] + s_mid * e[0]
        cut = self._find_cut(x_mid)
        new_cut = cut is None
        if new_cut:
            section = shape.section(x_mid)
            if section is None:
                return _zero_step()
            cut = Cut.through(x_mid, section, num.n_cells)

        y = cut.y_m
        s = (y - p[1]) / e[1]
        covered = np.abs(s) <= half_len
        # Edge point of each strip relative to the edge site (rx, ry, rz) and in the object frame.
        rx, ry, rz = s * e[0], s * e[1], s * e[2]
        x_edge, z_edge = p[0] + rx, p[2] + rz
        ligament = cut.z_front_m > cut.z_bottom_m + 1e-9
        delta = cut.z_front_m - z_edge
        engaged = covered & ligament & (delta > 0.0)
        inside = covered & (z_edge < cut.z_top_m)
        if new_cut:
            if not engaged.any():
                return _zero_step()
            self.cuts.append(cut)
        if not inside.any():
            return _zero_step()

        # Velocity of each edge point (rigid blade: v + omega x r) and the slice/push ratio per strip.
        vx = v[0] + w_ang[1] * rz - w_ang[2] * ry
        vy = v[1] + w_ang[2] * rx - w_ang[0] * rz
        vz = v[2] + w_ang[0] * ry - w_ang[1] * rx
        v_feed = -vz
        xi = np.minimum(np.abs(vy) / np.maximum(v_feed, num.feed_speed_min_m_s), num.slice_ratio_max)
        xi_site = min(abs(v[1]) / max(-v[2], num.feed_speed_min_m_s), num.slice_ratio_max)

        # Pressing: elastic foundation ahead of the front, capped at the fracture level G_c / (1 + xi^2).
        k = num.edge_stiffness_N_m2
        dy = cut.dy_m
        toughness = self.material.toughness_at(cut.section, y, cut.z_front_m)
        g = toughness / (1.0 + xi * xi)
        p_trial = np.maximum(k * delta + num.edge_damping_N_s_m2 * v_feed, 0.0) * engaged
        fracturing = engaged & (k * delta > g)
        p_line = np.minimum(p_trial, g)
        front_new = np.minimum(np.where(fracturing, z_edge + g / k, cut.z_front_m), cut.z_front_m)
        torn = fracturing & (z_edge < cut.z_bottom_m + num.final_ligament_m)
        front_new = np.where(torn, cut.z_bottom_m, front_new)
        energy = float(np.dot(toughness, cut.z_front_m - front_new)) * dy
        cut.z_front_m = front_new
        self.fracture_energy_J += energy

        fz_push = p_line * dy
        fy_slice = (-dy * fracturing) * np.sign(vy) * xi * g

        # Embedded blade faces: friction against the in-plane motion, lateral restraint out of plane.
        face_top = np.minimum(cut.z_top_m, z_edge + self.blade.height_m)
        face_bottom = np.maximum(z_edge, cut.z_bottom_m)
        area = np.maximum(face_top - face_bottom, 0.0) * (dy * inside)
        mat = self.material
        speed = np.hypot(vy, vz)
        fric = mat.friction_coefficient * 2.0 * mat.face_pressure_Pa * area * np.tanh(
            speed / num.friction_speed_m_s
        ) / np.maximum(speed, 1e-12)
        fy_fric, fz_fric = -fric * vy, -fric * vz
        fx_lat = -mat.lateral_stiffness_N_m3 * area * ((x_edge - cut.x_m) + num.lateral_damping_s * vx)

        # Resultant and moment about the edge site (edge forces at the edge, friction at face centres).
        fx, fy, fz = fx_lat, fy_slice + fy_fric, fz_push + fz_fric
        rz_face = 0.5 * (face_top + face_bottom) - p[2]
        force = np.array([fx.sum(), fy.sum(), fz.sum()])
        torque = np.array([
            np.dot(ry, fz_push) - np.dot(rz, fy_slice) + np.dot(ry, fz_fric) - np.dot(rz_face, fy_fric),
            np.dot(rz, fx_lat) - np.dot(rx, fz),
            np.dot(rx, fy) - np.dot(ry, fx_lat),
        ])
        friction_power = float(np.dot(fric, speed * speed))
        fy_fric_sum, fz_fric_sum = fy_fric.sum(), fz_fric.sum()

        return CuttingStep(
            force_N=force,
            torque_Nm=torque,
            push_N=float(fz_push.sum()),
            slice_N=float(abs(fy_slice.sum())),
            friction_N=float(np.hypot(fy_fric_sum, fz_fric_sum)),
            lateral_N=float(abs(fx_lat.sum())),
            engaged_length_m=float(np.count_nonzero(engaged) * dy),
            fracturing_length_m=float(np.count_nonzero(fracturing) * dy),
            slice_ratio=float(xi_site),
            embedded_area_m2=float(area.sum()),
            fracture_energy_J=energy,
            friction_power_W=friction_power,
            in_contact=True,
        )
