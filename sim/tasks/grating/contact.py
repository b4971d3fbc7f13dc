"""The grating contact model: the vegetable's end on the grater's blade surface, in the grater frame.

Pure numpy (no MuJoCo): `GratingContact.step(p, v, dt)` takes the centre of the vegetable's end face
(position and velocity in the grater frame: origin on the blade surface at the top of the blade rows,
z = outward normal, x = pass direction) and returns the force the grater exerts on the vegetable.

- Normal force: the flat end pressed into the plate, F_n = k_n d + c_n min(1, d / d_ramp) d' (d the
  penetration, only compressive), k_n the flat-punch stiffness of the flesh
  (`GratingMaterial.end_stiffness_N_m`); the damping grows in over the first `damping_ramp_m` of
  compression, as the uneven cut end comes into full contact, so touching down gives no force jump
  (the idea of Hunt and Crossley's penetration-proportional damping, J. Appl. Mech. 42, 1975).
- Blades: inside the blade rows with F_n inside the band [bite, break) the blades cut. The
  tangential resistance is an elasto-plastic (stick-slip) friction law: a stiff tangential spring
  anchored where the end last caught on a blade edge holds it until the arm's push exceeds
  mu_catch F_n; then it slides against mu_cut F_n until its speed drops below `stick_speed_m_s` and
  it catches again (D. Karnopp, ASME J. Dyn. Sys. 1985; P. Dupont et al., IEEE TAC 2002). An arm
  too compliant along the grater needs a long lag before its spring force frees the end, so the
  end trails the motion and stops short of the end of the blade rows, or stays caught: a stall
  (caught while pushed along the surface with at least a fifth of the breakaway force, and at
  least `stall_push_min_N`, for `stall_time_s`).
  Outside the rows or below the bite force the plate resists with plain wet friction.
- Removal (Archard-like, J. F. Archard, J. Appl. Phys. 24, 1953): while the blades cut, the
  removed volume grows as dV = k_w F_n ds (s the sliding distance); the vegetable shortens by
  dV / (pi r^2). k_w is calibrated so a full pass at the band's middle force shortens it by
  `shortening_per_pass_m` (about 2 mm, paper 003).
- Break: a sustained normal force at or above the break force breaks the vegetable (the force
  low-passed with `break_time_constant_s`: impact peaks of a few milliseconds carry too little
  energy to fracture the flesh); the run has failed.
- Passes: a pass is one contact episode (debounced) in which the end slides at least
  `pass_min_slide_m` along the plate (a touch-down that bounces off before the stroke is no pass);
  it is successful when the blades cut along at least `pass_coverage` of the blade rows' length
  during it, without a stall or a break (a stalled or breaking episode is a pass however short).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.tasks.grating.materials import GratingMaterial


@dataclass(frozen=True)
class GraterGeometry:
    """The blade surface in the grater frame: a plate x in [plate_start_m, plate_end_m], |y| <=
    half_width_m, with blade rows on x in [0, blade_length_m]."""

    blade_length_m: float = 0.12
    half_width_m: float = 0.04
    plate_start_m: float = -0.09
    plate_end_m: float = 0.15


@dataclass(frozen=True)
class ContactNumerics:
    """Numerical parameters of the contact law (not material properties)."""

    normal_damping_ratio: float = 0.6
    effective_mass_kg: float = 2.0
    """Apparent mass of the arm at the tool, for the contact damping c = 2 zeta sqrt(k m)."""
    damping_ramp_m: float = 2.0e-4
    break_time_constant_s: float = 0.02
    tangential_stiffness_N_m: float = 3.0e4
    tangential_damping_N_s_m: float = 150.0
    stick_speed_m_s: float = 0.004
    stall_time_s: float = 0.5
    stall_push_min_N: float = 1.0
    contact_on_N: float = 0.5
    contact_off_N: float = 0.2
    debounce_s: float = 0.05
    pass_coverage: float = 0.8
    pass_min_slide_m: float = 0.02
    coverage_bin_m: float = 0.002


@dataclass
class PassRecord:
    """One pass (contact episode)."""

    start_s: float
    end_s: float | None = None
    covered: set = field(default_factory=set)
    """Bins of the blade rows the blades cut along during the pass."""
    stalled: bool = False
    removed_m: float = 0.0
    force_max_N: float = 0.0
    slid_m: float = 0.0
    """Distance the end slid along the plate while in contact."""
    successful: bool = False


class GratingContact:
    """State and law of the vegetable-on-grater contact (module doc)."""

    def __init__(self, mat: GratingMaterial, radius_m: float, length_m: float,
                 grater: GraterGeometry | None = None, numerics: ContactNumerics | None = None) -> None:
        self.mat = mat
        self.radius_m = float(radius_m)
        self.length_init_m = float(length_m)
        self.grater = grater or GraterGeometry()
        self.num = numerics or ContactNumerics()
        self.k_n = mat.end_stiffness_N_m(self.radius_m)
        self.c_n = 2.0 * self.num.normal_damping_ratio * math.sqrt(self.k_n * self.num.effective_mass_kg)
        self.area_m2 = math.pi * self.radius_m**2
        # dh = k_w F ds / A; a full pass (blade_length) at the band's middle gives shortening_per_pass
        self.wear_m2_N = (mat.shortening_per_pass_m * self.area_m2
                          / (mat.band_middle_N * self.grater.blade_length_m))
        self.removed_m = 0.0
        self.broken = False
        self.break_time_s: float | None = None
        self.passes: list[PassRecord] = []
        self.force_N = np.zeros(3)
        self.normal_N = 0.0
        self.biting = False
        self.sustained_N = 0.0
        self._anchor: np.ndarray | None = None
        self._sliding = False
        self._stuck_push_s = 0.0
        self._above_s = 0.0
        self._below_s = 0.0
        self._in_pass = False
        self._last_p: np.ndarray | None = None

    # ------------------------------------------------------------------ derived state
    @property
    def length_m(self) -> float:
        return self.length_init_m - self.removed_m

    @property
    def grated_mass_g(self) -> float:
        return 1000.0 * self.mat.density_kg_m3 * self.area_m2 * self.removed_m

    @property
    def current_pass(self) -> PassRecord | None:
        return self.passes[-1] if self._in_pass and self.passes else None

    @property
    def stalled(self) -> bool:
        """The current pass has stalled."""
        p = self.current_pass
        return bool(p is not None and p.stalled)

    def _on_plate(self, p: np.ndarray) -> bool:
        g = self.grater
        return g.plate_start_m <= p[0] <= g.plate_end_m and abs(p[1]) <= g.half_width_m

    def _in_blades(self, p: np.ndarray) -> bool:
        return 0.0 <= p[0] <= self.grater.blade_length_m and abs(p[1]) <= self.grater.half_width_m

    # ------------------------------------------------------------------ one step
    def idle(self, t_s: float, dt_s: float) -> None:
        """A step with the end away from the plate (no contact): what `step` does there, cheaply."""
        self.normal_N = 0.0
        self.biting = False
        if self.force_N.any():
            self.force_N = np.zeros(3)
        self._anchor = None
        self._sliding = False
        self._stuck_push_s = 0.0
        self._last_p = None
        self.sustained_N -= min(1.0, dt_s / self.num.break_time_constant_s) * self.sustained_N
        self._passes(t_s, None, 0.0, dt_s)

    def step(self, t_s: float, p: np.ndarray, v: np.ndarray, dt_s: float) -> np.ndarray:
        """Force (grater frame, N) on the vegetable's end at `p` moving at `v`; updates the state."""
        force = np.zeros(3)
        normal = 0.0
        depth = -float(p[2])
        if not self.broken and depth > 0.0 and self._on_plate(p):
            ramp = min(1.0, depth / self.num.damping_ramp_m)
            normal = max(0.0, self.k_n * depth - ramp * self.c_n * float(v[2]))
        self.biting = False
        a = min(1.0, dt_s / self.num.break_time_constant_s)
        self.sustained_N += a * (normal - self.sustained_N)
        if normal > 0.0 and self.sustained_N >= self.mat.break_force_N:
            self._break(t_s)
            normal = 0.0
        if normal > 0.0:
            force[2] = normal
            biting = self._in_blades(p) and normal >= self.mat.bite_force_N
            self.biting = biting
            if biting:
                mu_static, mu_kinetic = self.mat.blade_catch_coefficient, self.mat.blade_kinetic_coefficient
            else:
                mu_static = mu_kinetic = self.mat.plate_friction_coefficient
            force[:2] = self._tangential(p[:2], v[:2], normal, mu_static, mu_kinetic, biting, dt_s)
            if self._last_p is not None:
                ds = float(np.hypot(*(p[:2] - self._last_p[:2])))
                if self.current_pass is not None:
                    self.current_pass.slid_m += ds
                if biting and self._sliding and ds > 0.0:
                    dh = self.wear_m2_N * normal * ds / self.area_m2
                    self.removed_m += dh
                    if self.current_pass is not None:
                        self.current_pass.removed_m += dh
        else:
            self._anchor = None
            self._sliding = False
            self._stuck_push_s = 0.0
        self._last_p = np.array(p, dtype=float)
        self.normal_N = normal
        self.force_N = force
        self._passes(t_s, p, normal, dt_s)
        return force

    def _tangential(self, pt: np.ndarray, vt: np.ndarray, normal: float, mu_s: float, mu_k: float,
                    biting: bool, dt_s: float) -> np.ndarray:
        k_t = self.num.tangential_stiffness_N_m
        if self._anchor is None:
            self._anchor = pt.copy()
            self._sliding = False
        e = pt - self._anchor
        stretch = float(np.hypot(*e))
        speed = float(np.hypot(*vt))
        if self._sliding:
            if speed < self.num.stick_speed_m_s:
                self._sliding = False  # caught on the next blade edge
            limit = mu_k * normal
        else:
            limit = mu_s * normal
            if k_t * stretch > limit:
                self._sliding = True  # the push frees it
                limit = mu_k * normal
        if k_t * stretch > limit:  # the anchor slips: the force stays at the friction limit
            self._anchor = pt - e * (limit / (k_t * stretch))
            e = pt - self._anchor
        f = -k_t * e
        if not self._sliding:
            f = f - self.num.tangential_damping_N_s_m * vt
        # stall: caught on the blades while the arm pushes along the surface (with at least a fifth
        # of the breakaway force, and 1 N: pressing alone pushes with almost nothing)
        pushing = k_t * float(np.hypot(*e)) >= max(self.num.stall_push_min_N, 0.2 * mu_s * normal)
        if biting and not self._sliding and pushing:
            self._stuck_push_s += dt_s
        else:
            self._stuck_push_s = 0.0
        if self._stuck_push_s >= self.num.stall_time_s and self.current_pass is not None:
            self.current_pass.stalled = True
        return f

    def _break(self, t_s: float) -> None:
        self.broken = True
        self.break_time_s = float(t_s)
        self._anchor = None
        self._sliding = False

    def _passes(self, t_s: float, p: np.ndarray, normal: float, dt_s: float) -> None:
        n = self.num
        if not self._in_pass:
            self._above_s = self._above_s + dt_s if normal > n.contact_on_N else 0.0
            if self._above_s >= n.debounce_s:
                self._in_pass = True
                self._below_s = 0.0
                self.passes.append(PassRecord(start_s=float(t_s) - self._above_s))
        else:
            record = self.passes[-1]
            record.force_max_N = max(record.force_max_N, normal)
            if self.biting and self._sliding:
                record.covered.add(int(p[0] // n.coverage_bin_m))
            self._below_s = self._below_s + dt_s if normal < n.contact_off_N else 0.0
            if self._below_s >= n.debounce_s or self.broken:
                self._end_pass(float(t_s))

    def _end_pass(self, t_s: float) -> None:
        record = self.passes[-1]
        self._in_pass = False
        self._above_s = 0.0
        if record.slid_m < self.num.pass_min_slide_m and not (record.stalled or self.broken):
            self.passes.pop()  # a touch, not a pass
            return
        record.end_s = t_s
        bins = int(math.ceil(self.grater.blade_length_m / self.num.coverage_bin_m))
        record.successful = (len(record.covered) >= self.num.pass_coverage * bins and not record.stalled
                             and not self.broken)

    def finish(self, t_s: float) -> None:
        """Close a pass still open at the end of the run."""
        if self._in_pass:
            self._end_pass(t_s)

    # ------------------------------------------------------------------ report
    def summary(self) -> dict:
        """The task record; a pass still open counts once it has slid far enough to be one."""
        done = [p for p in self.passes if p.end_s is not None]
        open_ = [p for p in self.passes if p.end_s is None
                 and (p.slid_m >= self.num.pass_min_slide_m or p.stalled or self.broken)]
        passes = len(done) + len(open_)
        successful = sum(p.successful for p in done)
        return {
            "passes": passes,
            "successful_passes": int(successful),
            "sp_ratio": successful / passes if passes else 0.0,
            "grated_mass_g": self.grated_mass_g,
            "h_ratio": self.removed_m / self.length_init_m,
            "broken": self.broken,
            "stalled_passes": int(sum(p.stalled for p in self.passes)),
            "vegetable_length_m": self.length_m,
            "removed_height_m": self.removed_m,
        }
