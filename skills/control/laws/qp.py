"""QP-tuned variable impedance with an energy tank (paper 002), law `qp` (mode `qp`).

Every control step the stiffness QP (`skills.control.qp_stiffness`) chooses the diagonal
translational stiffness k and damping d = 2 xi sqrt(k m) (m: apparent mass per axis) so that the
impedance force F_ext = K x_err + D x_err_dot (x_err = x - x_d, in the base axes) matches the
reference's desired force F_d within k, xi and force bounds, and the energy tank
(`skills.control.energy_tank`) can pay for the stiffness change (T >= epsilon, a linear constraint
on the next step's k). The tool is then driven with the Cartesian impedance of
`skills.control.laws.cartesian`: translational wrench -(K x_err + D x_err_dot), rotational
stiffness from the reference with damping critical for the rotational task inertia, feed-forward
Lambda (a_d - J_dot dq) and the reference's feed-forward wrench, null-space posture, gravity and
Coriolis compensation.

Apparent mass: by default the diagonal of the translational block of the actual task-space inertia
Lambda (so xi is the damping ratio of each axis taken alone); `unit_mass: true` uses 1 kg, as the
paper writes D = 2 xi sqrt(K).

Without a desired force (an approach, a hold, a lift) the law holds position: the reference's
stiffness (its diagonal in base axes, within [k_min, k_max]) with the reference's damping ratio
(critical by default; the QP's xi bounds are for force tracking), still paying stiffness increases
from the tank. Settings: `controller: {qp: {k_min_N_m: 10, k_max_N_m: 5000, xi_max_z: 0.1,
tank_enabled: true, tank_epsilon_J: 0.05, ...}}`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.control import qp_kernels
from skills.control.damping import CriticalDamping
from skills.control.energy_tank import EnergyTank, TankParams
from skills.control.kernels import cartesian_step
from skills.control.laws.base import ControlLaw, LawContext
from skills.control.qp_kernels import impedance_step_w
from skills.control.qp_stiffness import QpParams, QpProblem, StiffnessQp
from skills.control.settings import Settings, flag, number


class QpImpedance(ControlLaw):
    """Paper 002's QP stiffness and damping inside an energy tank (see module doc)."""

    name = "qp"
    applies_stiffness = False
    requires = ("desired_force_N",)
    channels = {"k_qp_N_m": (3,), "xi_qp": (3,), "F_model_N": (3,), "tank_energy_J": (),
                "tank_state": (), "tank_drawn_J": (), "tank_overdrawn_J": (), "tank_held_s": (),
                "qp_solves": (), "qp_force_bounds_dropped": ()}

    @dataclass(frozen=True)
    class Config(Settings):
        k_min_N_m: float = number(10.0, gt=0.0, doc="lower stiffness bound k_min")
        k_max_N_m: float = number(5000.0, gt=0.0, doc="upper stiffness bound k_max")
        xi_max_x: float = number(1.0, ge=0.0, doc="damping ratio bound, base x")
        xi_max_y: float = number(1.0, ge=0.0, doc="damping ratio bound, base y")
        xi_max_z: float = number(0.1, ge=0.0, doc="damping ratio bound, base z")
        weight_force: float = number(1.0, gt=0.0, doc="Q = weight_force I")
        weight_stiffness: float = number(1e-9, ge=0.0, doc="R = weight_stiffness I")
        unit_mass: bool = flag(False, doc="damping for 1 kg (paper notation) instead of the task inertia")
        tank_enabled: bool = flag(True, doc="T >= epsilon as a QP constraint (false: ablation)")
        tank_epsilon_J: float = number(0.05, gt=0.0, doc="tank floor epsilon")
        tank_initial_J: float = number(0.5, gt=0.0, doc="tank energy at the start")
        tank_max_J: float = number(1.0, gt=0.0, doc="tank cap (energy above it is not stored)")
        nullspace_frequency_rad_s: float = number(5.0, gt=0.0, doc="natural frequency of the posture")

        def check(self) -> list[tuple[str, str, str]]:
            problems = []
            if self.k_min_N_m >= self.k_max_N_m:
                problems.append(("k_min_N_m", f"{{name}} = {self.k_min_N_m} must be below k_max_N_m = "
                                 f"{self.k_max_N_m}", "e.g. k_min_N_m: 10, k_max_N_m: 5000"))
            if not self.tank_epsilon_J < self.tank_initial_J <= self.tank_max_J:
                problems.append(("tank_initial_J", "{name} must lie in (tank_epsilon_J, tank_max_J]",
                                 "e.g. tank_epsilon_J: 0.05, tank_initial_J: 0.5, tank_max_J: 1.0"))
            return problems

    def __init__(self, context: LawContext, config: Config) -> None:
        super().__init__(context, config)
        arm = context.arm
        self.qp_params = QpParams(k_min_N_m=config.k_min_N_m, k_max_N_m=config.k_max_N_m,
                                  xi_max=(config.xi_max_x, config.xi_max_y, config.xi_max_z),
                                  weight_force=config.weight_force, weight_stiffness=config.weight_stiffness)
        self.qp = StiffnessQp(self.qp_params)
        self.tank = EnergyTank(TankParams(config.tank_epsilon_J, config.tank_initial_J, config.tank_max_J),
                               context.dt_s)
        self.xi_max = np.array(self.qp_params.xi_max)
        w_n = config.nullspace_frequency_rad_s
        self._posture_gain = (w_n * w_n) * np.ones(arm.model.nv)
        self._null_damping = 2.0 * w_n
        self._damping3 = CriticalDamping(3, floor_rad_s=1.0)
        self._damped = False
        """Whether the rotational damping was designed since the last reset."""
        self._phase = 0
        self._step = np.zeros(qp_kernels.STEP_SIZE)
        """The compiled step's buffer (`qp_kernels.impedance_step_w`); k, d, xi, F_model and counts
        are views of it, written in place (the Python-interface path rebinds them instead)."""
        views = qp_kernels.step_views(self._step)
        views["settings"][:] = (config.unit_mass, config.tank_enabled, config.tank_epsilon_J,
                                config.tank_max_J, context.dt_s)
        self.k, self.d, self.xi, self.F_model = views["k"], views["d"], views["xi"], views["F"]
        self.k[:] = config.k_min_N_m
        self.counts = views["counts"]
        """(QP solves, force bounds dropped) of the step."""
        self._tank_terms = views["tank_terms"]
        self._e, self._v, self._mass, self._k_prev = views["e"], views["v"], views["mass"], views["k_prev"]
        self._qp_args = self.qp.c_api()
        self._zero3 = np.zeros(3)
        self._no_min = np.full(3, -qp_kernels.INF)
        self._no_max = np.full(3, qp_kernels.INF)
        self._problem: QpProblem | None = None
        self._started = False
        self._K6 = np.zeros((6, 6))
        self._D6 = np.zeros((6, 6))
        """The step's 6x6 stiffness and damping: diag(k), diag(d) and the rotational blocks."""
        self._K_rot, self._D_rot = self._K6[3:, 3:], self._D6[3:, 3:]
        self._K_source: np.ndarray | None = None

    def reset(self, q: np.ndarray) -> None:
        self._damped = False
        self._K_source = None
        self._phase = 0
        self.qp.reset()
        self._qp_args = self.qp.c_api()
        self.tank.reset()
        self._started = False

    def applied_stiffness_N_m(self) -> np.ndarray | None:
        return np.diag(self.k)

    def record(self, rows: dict[str, np.ndarray], i: int) -> None:
        rows["k_qp_N_m"][i] = self.k
        rows["xi_qp"][i] = self.xi
        rows["F_model_N"][i] = self.F_model
        rows["tank_energy_J"][i] = self.tank.energy_J
        rows["tank_state"][i] = self.tank.state
        rows["tank_drawn_J"][i] = self.tank.drawn_J
        rows["tank_overdrawn_J"][i] = self.tank.overdrawn_J
        rows["tank_held_s"][i] = self.tank.held_s
        rows["qp_solves"][i], rows["qp_force_bounds_dropped"][i] = self.counts

    def qp_problem(self) -> QpProblem | None:
        """The stiffness QP the last step solved (None: it held position), e.g. to time it on its own."""
        if self._qp_args is None:
            return self._problem
        if self.counts[0] == 0:
            return None
        t = self.context.targets
        headroom, sigma = self._tank_terms.tolist()
        return QpProblem(e=self._e.copy(), v=self._v.copy(), F_d=t.desired_force_N, F_min=t.force_min_N,
                         F_max=t.force_max_N, mass_kg=self._mass.copy(), k_prev=self._k_prev.copy(),
                         tank_headroom_J=headroom if self.config.tank_enabled else None, dt_s=self.tank.dt_s,
                         sigma=sigma)

    def compute(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        ctx = self.context
        dyn, sm, targets = ctx.dynamics, ctx.reference, ctx.targets
        self._phase ^= 1
        first = not self._damped
        dyn.update_terms(q, dq)
        if first or self._phase == 1:
            dyn.update_task_inertia()
        Lam = dyn.Lambda
        K6, D6 = self._K6, self._D6
        if sm.K is not self._K_source:  # the smoother gives a new array when its stiffness changes
            self._K_source = sm.K
            self._K_rot[:] = sm.K[3:, 3:]
        if first or self._phase == 0:
            self._damping3(self._K_rot, Lam[3:, 3:], targets.damping_ratio, out=self._D_rot)
            self._damped = True
        Jv = dyn.J[:3].dot(dq)  # numpy's product, as the Python path's error rate
        if not self._started:
            self.k[:] = np.clip(np.diag(sm.K[:3, :3]), self.qp_params.k_min_N_m, self.qp_params.k_max_N_m)
            self._started = True
        if self._qp_args is None:  # DAQP through its Python interface
            x_err = -(sm.desired[:3] - dyn.homogeneous[:3, 3])
            x_err_dot = Jv - sm.desired[7:10]
            mass = np.ones(3) if self.config.unit_mass else np.array([Lam[0, 0], Lam[1, 1], Lam[2, 2]])
            self._choose_impedance(x_err, x_err_dot, mass, self.k, targets)
            K6[0, 0], K6[1, 1], K6[2, 2] = self.k.tolist()
            D6[0, 0], D6[1, 1], D6[2, 2] = self.d.tolist()
        else:  # errors, QP or hold, tank and the gains' diagonals in one compiled call
            F_d, F_min, F_max = targets.desired_force_N, targets.force_min_N, targets.force_max_N
            has_force, use_force = F_d is not None, F_min is not None or F_max is not None
            F_d = self._zero3 if F_d is None else F_d
            F_min = self._no_min if F_min is None else F_min
            F_max = self._no_max if F_max is None else F_max
            zeta = float(targets.damping_ratio)
            if not impedance_step_w(self._step, dyn.homogeneous, Jv, sm.desired, Lam, sm.K, F_d, F_min, F_max,
                                    has_force, use_force, zeta, self.tank.values, K6, D6, *self._qp_args):
                self._set_up_failed()
        # the Cartesian law's step with K = diag(k), D = diag(d) on the translation: its wrench
        # is -(K x_err + D x_err_dot); the rotational impedance and everything else as there
        tau = np.empty(q.shape[0])
        cartesian_step(dyn.M, dyn.nle, dyn.J, dyn.drift, dyn.homogeneous, q, dq, sm.desired, sm.a_ff, K6,
                       sm.F, sm.F_active, D6, dyn.MinvJt, Lam, targets.posture_q, self._posture_gain,
                       self._null_damping, tau)
        return tau

    def _set_up_failed(self) -> None:
        """Raise DAQP's set-up failure; its fresh workspace's arguments are then at hand for a next step."""
        try:
            self.qp.check_set_up()
        finally:
            self._qp_args = self.qp.c_api()

    def _choose_impedance(self, e: np.ndarray, v: np.ndarray, mass: np.ndarray, k_prev: np.ndarray,
                          targets) -> None:
        """k, d for this step (QP with a desired force, the reference's stiffness without), tank booked:
        what `qp_kernels.impedance_step_w` does, with the QP solved through `StiffnessQp.solve`."""
        p, tank = self.qp_params, self.tank
        enabled = self.config.tank_enabled
        root_m = np.sqrt(mass)
        if targets.desired_force_N is not None:
            headroom = tank.energy_J - tank.params.epsilon_J if enabled else None
            self._problem = QpProblem(e=e, v=v, F_d=targets.desired_force_N, F_min=targets.force_min_N,
                                      F_max=targets.force_max_N, mass_kg=mass, k_prev=k_prev,
                                      tank_headroom_J=None if headroom is None else max(headroom, 0.0),
                                      dt_s=tank.dt_s, sigma=tank.sigma)
            sol = self.qp.solve(self._problem)
            k, d, xi_cap = sol.k, sol.d, self.xi_max
            self.counts = (sol.solves, sol.force_bounds_dropped)
        else:
            self._problem = None
            k, d, xi_cap = np.empty(3), np.empty(3), np.empty(3)
            qp_kernels.hold_impedance(self.context.reference.K, p.k_min_N_m, p.k_max_N_m,
                                      float(targets.damping_ratio), root_m, k, d, xi_cap)
            self.counts = (0, 0)
        xi, F = np.empty(3), np.empty(3)
        qp_kernels.book_impedance(k, d, k_prev, e, v, root_m, xi_cap, tank.values, tank.params.epsilon_J,
                                  tank.params.max_J, tank.dt_s, enabled, np.empty(3), np.empty(3), xi, F)
        self.k, self.d, self.xi, self.F_model = k, d, xi, F


class QpImpedanceWithoutTank(QpImpedance):
    """Ablation of `QpImpedance`: the same QP without the tank constraint (`tank_enabled` defaults to
    false); the tank's bookkeeping still runs, without its floor, and shows the energy the stiffness
    variations inject (mode `qp_notank`)."""

    name = "qp_notank"

    @dataclass(frozen=True)
    class Config(QpImpedance.Config):
        tank_enabled: bool = flag(False, doc="T >= epsilon as a QP constraint (the ablation: off)")
