"""Benchmark: cost of the shared controller and of a full 1 kHz control step, and a reach run's speed.

In one process, on the simulated Panda (scene `table`, no rendering):
  * baseline: MuJoCo `mj_step` alone and pinocchio `computeAllTerms` alone (the two library calls
    a control step cannot avoid), per call;
  * per controller mode: the controller's `compute` per step (wall clock and thread CPU time, the
    latter excludes time the OS gave to other processes), and the full control step (encoders,
    controller, physics, recording), while tracking a moving reference sent at 100 Hz;
  * the real-time factor (simulated / wall time) of `trees/reach.yaml` run through the executive
    without rendering or output files, alone and under 100 force monitors (interleaved): the
    slowdown and the cost of one condition reading the robot per tick.
  * interleaved with each mode's controller, on the same joint state and smoothed reference, a
    minimal Lambda-weighted operational-space law on the same pinocchio terms (`MinimalOsc`, solves
    in eigenpy): the floor a law's cost is compared with.
Reported as median and p99 in microseconds, with the ratios to the bare physics step and to the
minimal law, and each mode's bare `mj_step` timed in the same loop (the last column): on a host whose
speed changes from one mode's measurement to the next, it says how fast the host was for that mode.
Targets on a 2-core machine: controller median <= 40 us and p99 <= 100 us, within 1.3x of the
minimal law (median), control step p99 <= 500 us, reach >= 10x real time, 100 force monitors slow
it by <= 1.5x, a condition costs <= 10 us per tick.
A mode whose law needs a desired force (qp) gets one in every reference (5 N along z, with a 5 N
external push on the tool so that the force is reachable), and the law's own optimisation (the
stiffness QP, solved inside the law's compiled step) is timed on its own too, each step's problem
solved again on a solver of its own (`qp_replay`): target p99 <= 100 us. The QP is timed three
ways: on the bench's own circle, on independent random step data (`--qp-random`, no warm start to
speak of), and, with `--qp-tree TREE [--qp-object NAME]`, over every control step of a real run of
that tree under its law (the instances a task actually produces); `--repeat N` repeats the QP
measurements and reports each repetition, so the spread on a shared machine shows.

Like a robot's 1 kHz control loop, the bench runs under the real-time scheduler (SCHED_FIFO,
priority 10) when the process may use it, so the numbers measure the loop and not the time other
processes on a shared machine get; `--normal-scheduling` measures under time sharing instead. The
first line of the output says which scheduler was used.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

CONTROLLER_MEDIAN_TARGET_US = 40.0
CONTROLLER_P99_TARGET_US = 100.0
OSC_RATIO_TARGET = 1.3
QP_P99_TARGET_US = 100.0
STEP_P99_TARGET_US = 500.0
REACH_RTF_TARGET = 10.0
MONITORS = 100
MONITOR_SLOWDOWN_TARGET = 1.5
CONDITION_TARGET_US = 10.0
REACH_TREE = Path(__file__).resolve().parents[2] / "trees" / "reach.yaml"


def _stats_us(samples_s: list[float]) -> tuple[float, float]:
    a = np.asarray(samples_s) * 1e6
    return float(np.median(a)), float(np.percentile(a, 99))


def baseline(steps: int) -> dict[str, tuple[float, float]]:
    """Bare mj_step and computeAllTerms on the same robot model."""
    import mujoco
    import pinocchio as pin

    from sim.session import open_session

    session = open_session("table", record=False)
    model, data = session.model, session.data
    arm = session.robot.controller.arm
    pdata = arm.model.createData()
    q, dq = data.qpos[:7].copy(), data.qvel[:7].copy()
    physics, terms = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        mujoco.mj_step(model, data)
        t1 = time.perf_counter()
        pin.computeAllTerms(arm.model, pdata, q, dq)
        t2 = time.perf_counter()
        physics.append(t1 - t0)
        terms.append(t2 - t1)
    session.close()
    return {"mj_step": _stats_us(physics), "computeAllTerms": _stats_us(terms)}


class MinimalOsc:
    """The reference a law's cost is compared with: a minimal Lambda-weighted operational-space law
    on the same pinocchio terms, its solves in eigenpy (no smoothing, null space, damping design or
    torque limits):

        tau = J^T Lambda (k_p e + k_d (v_d - J dq) - J_dot dq) + C dq + g,  Lambda = (J M^-1 J^T)^-1
    """

    def __init__(self, arm, k_p: float = 400.0, k_d: float = 40.0) -> None:
        import eigenpy

        self.model, self.data, self.frame = arm.model, arm.model.createData(), arm.tcp_frame_id
        self.k_p, self.k_d = k_p, k_d
        self._zero = np.zeros(arm.model.nv)
        self._eye6 = np.eye(6)
        self._llt_M = eigenpy.LLT(np.eye(arm.model.nv))
        self._llt_L = eigenpy.LLT(np.eye(6))

    def __call__(self, q: np.ndarray, dq: np.ndarray, p_d: np.ndarray, R_d: np.ndarray,
                 v_d: np.ndarray) -> np.ndarray:
        import pinocchio as pin

        m, d, f, lwa = self.model, self.data, self.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        M = pin.crba(m, d, q)
        nle = pin.rnea(m, d, q, dq, self._zero)
        pin.computeJointJacobians(m, d, q)
        pin.forwardKinematics(m, d, q, dq, self._zero)
        H = pin.updateFramePlacement(m, d, f).homogeneous
        J = pin.getFrameJacobian(m, d, f, lwa)
        drift = pin.getFrameClassicalAcceleration(m, d, f, lwa).vector
        self._llt_M.compute(M)
        X = self._llt_M.solve(J.T)
        self._llt_L.compute(J.dot(X))
        Lam = self._llt_L.solve(self._eye6)
        e = np.concatenate([p_d - H[:3, 3], pin.log3(R_d.dot(H[:3, :3].T))])
        return J.T.dot(Lam.dot(self.k_p * e + self.k_d * (v_d - J.dot(dq)) - drift)) + nle


def qp_replay(law, times: list[float]):
    """A function to call after each step of `law` (a law with a stiffness QP, `qp_problem`): it
    solves the QP that step solved again, on a solver of its own (same parameters, the same sequence
    of problems, so the same warm starts), appends the wall time (s) to `times` and returns it (0
    where the step held position)."""
    from skills.control.qp_stiffness import StiffnessQp

    solver = StiffnessQp(law.qp_params)

    def after_step() -> float:
        problem = law.qp_problem()
        if problem is None:
            return 0.0
        t0 = time.perf_counter()
        solver.solve(problem)
        elapsed = time.perf_counter() - t0
        times.append(elapsed)
        return elapsed

    return after_step


def measure_mode(mode: str, steps: int) -> dict[str, tuple[float, float]]:
    """Controller and full-step cost while tracking a 5 cm circle at 0.5 Hz (references at 100 Hz),
    and every tenth step a bare mj_step on data of its own (`floor`: the host's speed during the
    mode's measurement, which on a shared host changes between modes)."""
    import mujoco

    from sim.session import open_session
    from skills.control.reference import ImpedanceReference

    session = open_session("table", controller={"mode": mode})
    robot, ctrl = session.robot, session.robot.controller
    state = robot.state()
    wants_force = "desired_force_N" in type(ctrl.law).requires
    qp_times: list[float] = []
    if wants_force:
        body = session.model.body("tool").id

        def push(m, d) -> None:
            d.xfrc_applied[body][2] = 5.0

        robot.step_hooks.append(push)
    replay = qp_replay(ctrl.law, qp_times) if hasattr(ctrl.law, "qp_problem") else None
    centre, quat = state.tool_position_m + np.array([0.1, 0.0, -0.05]), state.tool_orientation_wxyz
    wall, cpu, step_times, osc_times, aside = [], [], [], [], []
    compute, step = ctrl.compute, robot.step
    osc, sm = MinimalOsc(ctrl.arm), ctrl.smoother

    def timed_osc(q, dq) -> None:
        p_d, R_d, v_d = sm.p, sm.R, np.array(sm.twist)
        t0 = time.perf_counter()
        osc(q, dq, p_d, R_d, v_d)
        osc_times.append(time.perf_counter() - t0)
        aside.append(osc_times[-1])

    def timed(t_s, q, dq):
        first = len(wall) % 2  # the reference law runs before and after ours on alternate steps
        if first:
            timed_osc(q, dq)
        c0, w0 = time.thread_time_ns(), time.perf_counter()
        tau = compute(t_s, q, dq)
        w1, c1 = time.perf_counter(), time.thread_time_ns()
        wall.append(w1 - w0)
        cpu.append((c1 - c0) * 1e-9)
        if not first:
            timed_osc(q, dq)
        if replay is not None:
            aside.append(replay())
        return tau

    floor_data, floor_times = mujoco.MjData(session.model), []
    start = (session.data.qpos.copy(), session.data.qvel.copy())

    def timed_floor() -> None:
        """One bare mj_step from the start state on data of its own: the host's speed now."""
        floor_data.qpos[:], floor_data.qvel[:] = start
        t0 = time.perf_counter()
        mujoco.mj_step(session.model, floor_data)
        floor_times.append(time.perf_counter() - t0)

    def timed_step():
        n_aside = len(aside)
        t0 = time.perf_counter()
        step()
        elapsed = time.perf_counter() - t0
        step_times.append(elapsed - sum(aside[n_aside:]))  # without the reference law's and the replay's time
        if len(step_times) % 10 == 0:
            timed_floor()

    ctrl.compute = timed
    robot.step = timed_step  # advance() calls it once per control period
    warmup = 300
    omega = np.pi
    for _ in range((steps + warmup) // 10):  # like the runner: a reference, then 10 ms of control
        t = robot.now_s()
        c, s = np.cos(omega * t), np.sin(omega * t)
        ctrl.set_reference(ImpedanceReference(
            position_m=centre + 0.05 * np.array([c, s, 0.0]), orientation_wxyz=quat,
            linear_velocity_m_s=0.05 * omega * np.array([-s, c, 0.0]),
            stiffness_translational_N_m=np.eye(3) * 2000.0,
            desired_force_N=np.array([0.0, 0.0, 5.0]) if wants_force else None))
        robot.advance(0.01)
    session.close()
    out = {"controller": _stats_us(wall[warmup:]), "controller_cpu": _stats_us(cpu[warmup:]),
           "step": _stats_us(step_times[warmup:]), "minimal_osc": _stats_us(osc_times[warmup:]),
           "floor": _stats_us(floor_times[warmup // 10:])}
    if qp_times:
        out["qp_solve"] = _stats_us(qp_times[warmup:])
    return out


def random_qp_problem(rng: np.random.Generator):
    """One stiffness-QP step of random data with every constraint in play: force bounds (60 %), a
    tank with little headroom (60 %), desired forces for stiffnesses beyond the bounds."""
    from skills.control.qp_stiffness import QpProblem

    e = rng.uniform(0.0005, 0.015, 3) * rng.choice([-1.0, 1.0], 3)
    F_d = np.exp(rng.uniform(np.log(3.0), np.log(12000.0), 3)) * e + rng.normal(0.0, 2.0, 3)
    bounded = rng.random() < 0.6
    return QpProblem(e=e, v=rng.uniform(-0.05, 0.05, 3), F_d=F_d,
                     F_min=np.minimum(F_d, 0.0) * 0.7 - 0.5 if bounded else None,
                     F_max=np.maximum(F_d, 0.0) * 0.7 + 0.5 if bounded else None,
                     mass_kg=rng.uniform(1.0, 5.0, 3),
                     k_prev=np.exp(rng.uniform(np.log(10.0), np.log(5000.0), 3)),
                     tank_headroom_J=float(rng.uniform(0.0, 0.01)) if rng.random() < 0.6 else None)


def qp_random_instances(count: int, seed: int = 0) -> tuple[float, float]:
    """(median, p99) us of the stiffness QP on independent random step data (`random_qp_problem`)."""
    from skills.control.qp_stiffness import QpParams, StiffnessQp

    rng = np.random.default_rng(seed)
    qp = StiffnessQp(QpParams())
    times = []
    for i in range(count + 100):
        problem = random_qp_problem(rng)
        t0 = time.perf_counter()
        qp.solve(problem)
        if i >= 100:
            times.append(time.perf_counter() - t0)
    return _stats_us(times)


def qp_tree_run(tree: str, object_name: str | None, mode: str | None) -> tuple[float, float, int, str]:
    """(median, p99 us, solves, status) of the law's stiffness QP over every control step of a run of
    `tree` (no output files)."""
    from executive.execute import execute
    from executive.loader import load_tree
    from sim.session import open_session

    doc = load_tree(tree, object_name)
    controller = dict(doc.controller or {})
    if mode:
        controller["mode"] = mode
    session = open_session(doc.scene, controller=controller, object_name=doc.scene_object,
                           object_values=doc.blackboard, record=False)
    ctrl = session.robot.controller
    if not hasattr(ctrl.law, "qp_problem"):
        session.close()
        raise SystemExit(f"error: mode {controller.get('mode')} of {tree} has no stiffness QP to time")
    times: list[float] = []
    replay, compute = qp_replay(ctrl.law, times), ctrl.compute

    def replayed(t_s, q, dq):
        tau = compute(t_s, q, dq)
        replay()
        return tau

    ctrl.compute = replayed
    report = execute(doc, robot=session.robot, mode=controller.get("mode"))
    session.close()
    median, p99 = _stats_us(times[100:])
    return median, p99, len(times), str(report["status"])


def monitored_reach_text(monitors: int) -> str:
    """trees/reach.yaml with its root under a monitor of `monitors` force_above conditions (thresholds
    the reach never reaches, so every condition reads the robot on every tick and none fires)."""
    lines = REACH_TREE.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("root:"))
    conditions = ", ".join(f"{{force_above: {100.0 + 0.1 * i:.1f}}}" for i in range(monitors))
    body = ["    " + line for line in lines[start + 1:]]
    return "\n".join([*lines[:start], "root:", "  monitor:", f"    abort_if: [{conditions}]", "    child:",
                      *body, ""])


def reach_real_time_factor(mode: str, monitors: int = 0) -> tuple[float, float, float, str]:
    """(sim time, wall time, factor, status) of trees/reach.yaml without rendering or files; with
    `monitors` > 0 under that many force monitors (`monitored_reach_text`)."""
    import tempfile

    from executive.execute import execute
    from executive.loader import load_tree
    from sim.session import open_session

    if monitors:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "reach_monitored.yaml"
            path.write_text(monitored_reach_text(monitors))
            doc = load_tree(path)
    else:
        doc = load_tree(REACH_TREE)
    controller = dict(doc.controller or {})
    controller["mode"] = mode
    session = open_session(doc.scene, controller=controller)
    start = time.perf_counter()
    report = execute(doc, robot=session.robot, mode=mode)
    wall = time.perf_counter() - start
    session.close()
    sim = float(report["sim_time_s"])
    return sim, wall, sim / wall, str(report["status"])


def _realtime_scheduling() -> str:
    """Switch this process to SCHED_FIFO (priority 10); returns what happened, in words."""
    import os

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
    except (AttributeError, PermissionError, OSError) as exc:
        return f"SCHED_FIFO not available ({exc}); measuring under the normal scheduler"
    return "SCHED_FIFO priority 10 (other processes cannot preempt the control loop)"


def main(argv: list[str]) -> int:
    from skills.control.modes import mode_names

    modes = mode_names()
    parser = argparse.ArgumentParser(prog="hybridtree bench control", description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="control steps measured per mode")
    parser.add_argument("--modes", nargs="*", default=list(modes), choices=modes,
                        help="controller modes to measure (default: all)")
    parser.add_argument("--reach-mode", default="cartesian", choices=modes,
                        help="controller mode of the reach run")
    parser.add_argument("--reach-repeats", type=int, default=3,
                        help="reach runs (each with and without the force monitors, interleaved)")
    parser.add_argument("--normal-scheduling", action="store_true",
                        help="measure under the normal time-sharing scheduler instead of SCHED_FIFO")
    parser.add_argument("--qp-random", type=int, default=5000,
                        help="random stiffness-QP instances timed on their own (0: none)")
    parser.add_argument("--qp-tree", help="also time the stiffness QP over a run of this tree")
    parser.add_argument("--qp-object", help="the object of the --qp-tree run")
    parser.add_argument("--qp-mode", help="controller mode of the --qp-tree run (default: the tree's)")
    parser.add_argument("--repeat", type=int, default=1, help="repetitions of the QP measurements")
    args = parser.parse_args(argv)
    if args.steps < 100:
        parser.error("--steps must be at least 100")
    if args.normal_scheduling:
        print("scheduling: normal time-sharing (other processes may preempt the control loop)")
    else:
        print(f"scheduling: {_realtime_scheduling()}")

    base = baseline(args.steps)
    physics_median = base["mj_step"][0]
    for name, (median, p99) in base.items():
        print(f"baseline {name:16s} median {median:7.1f} us   p99 {p99:7.1f} us")
    print()
    print(f"{'mode':10s} {'controller (wall) us':>22s} {'controller (CPU) us':>22s} {'control step us':>22s} "
          f"{'step / mj_step':>15s} {'minimal OSC law us':>22s} {'controller / OSC':>17s} "
          f"{'mj_step us':>11s}")
    print(f"{'':10s}" + f"{'median':>11s}{'p99':>11s}" * 3 + f"{'':15s}" + f"{'median':>12s}{'p99':>11s}"
          + f"{'median':>10s}{'p99':>8s}" + f"{'same loop':>12s}")
    p99_ctrl, p99_step, p99_qp, ctrl_median, osc_ratio = {}, {}, {}, {}, {}
    for mode in args.modes:
        r = measure_mode(mode, args.steps)
        if "qp_solve" in r:
            p99_qp[mode] = r["qp_solve"]
        (cm, cp), (um, up), (sm, sp) = r["controller"], r["controller_cpu"], r["step"]
        om, op = r["minimal_osc"]
        p99_ctrl[mode], p99_step[mode], ctrl_median[mode], osc_ratio[mode] = cp, sp, cm, (cm / om, cp / op)
        row = "".join(f"{v:11.1f}" for v in (cm, cp, um, up, sm, sp))
        print(f"{mode:10s}{row}{sm / physics_median:14.1f}x {om:11.1f}{op:11.1f}"
              f"{cm / om:9.2f}x{cp / op:7.2f}x{r['floor'][0]:12.1f}")
    for mode, (median, p99) in p99_qp.items():
        print(f"{mode:10s} stiffness QP solve alone: median {median:7.1f} us   p99 {p99:7.1f} us")
    qp_rows: dict[str, list[float]] = {}
    for rep in range(max(args.repeat, 1)):
        if rep:
            for mode in p99_qp:
                median, p99 = measure_mode(mode, args.steps)["qp_solve"]
                print(f"{mode:10s} stiffness QP solve alone: median {median:7.1f} us   p99 {p99:7.1f} us"
                      f"   (repeat {rep + 1})")
                qp_rows.setdefault(mode, []).append(p99)
        else:
            for mode, (_, p99) in p99_qp.items():
                qp_rows.setdefault(mode, []).append(p99)
        if args.qp_random:
            median, p99 = qp_random_instances(args.qp_random, seed=rep)
            print(f"{'random':10s} stiffness QP, {args.qp_random} random instances: "
                  f"median {median:7.1f} us   p99 {p99:7.1f} us")
            qp_rows.setdefault("random", []).append(p99)
        if args.qp_tree:
            median, p99, n, status = qp_tree_run(args.qp_tree, args.qp_object, args.qp_mode)
            what = f"{Path(args.qp_tree).name}" + (f" --object {args.qp_object}" if args.qp_object else "")
            print(f"{'tree':10s} stiffness QP over a run of {what} ({n} solves, {status}): "
                  f"median {median:7.1f} us   p99 {p99:7.1f} us")
            qp_rows.setdefault("tree", []).append(p99)
    if max(args.repeat, 1) > 1:
        for name, values in qp_rows.items():
            print(f"{name:10s} QP solve p99 over {len(values)} repetitions: min {min(values):7.1f}  "
                  f"median {float(np.median(values)):7.1f}  max {max(values):7.1f} us")
    runs: dict[int, list[tuple[float, float, float, str]]] = {0: [], MONITORS: []}
    for _ in range(args.reach_repeats):  # interleaved, so load changes hit both alike
        for monitors in runs:
            runs[monitors].append(reach_real_time_factor(args.reach_mode, monitors))
    sim, wall, rtf, status = sorted(runs[0], key=lambda r: r[1])[len(runs[0]) // 2]
    print()
    print(f"reach run ({REACH_TREE.name}, mode {args.reach_mode}, no rendering, median of "
          f"{args.reach_repeats}): {sim:.2f} s simulated in {wall:.2f} s wall = {rtf:.1f}x real time "
          f"({status})")
    sim_m, wall_m, rtf_m, status_m = sorted(runs[MONITORS], key=lambda r: r[1])[len(runs[MONITORS]) // 2]
    slowdown = float(np.median([m[1] / r[1] for r, m in zip(runs[0], runs[MONITORS], strict=True)]))
    ticks = sim_m * 100.0  # reach.yaml ticks at 100 Hz
    per_condition_us = max(0.0, (wall_m - wall) / ticks / MONITORS * 1e6)
    print(f"same under {MONITORS} force monitors: {wall_m:.2f} s wall = {rtf_m:.1f}x real time ({status_m}); "
          f"slowdown {slowdown:.2f}x (median of the interleaved pairs), {per_condition_us:.1f} us per "
          f"condition per tick")
    print()
    for mode in args.modes:
        for what, value, limit in ((f"controller median <= {CONTROLLER_MEDIAN_TARGET_US:.0f} us",
                                    ctrl_median[mode], CONTROLLER_MEDIAN_TARGET_US),
                                   (f"controller p99 <= {CONTROLLER_P99_TARGET_US:.0f} us", p99_ctrl[mode],
                                    CONTROLLER_P99_TARGET_US),
                                   (f"control step p99 <= {STEP_P99_TARGET_US:.0f} us", p99_step[mode],
                                    STEP_P99_TARGET_US)):
            verdict = "met" if value <= limit else "MISSED"
            print(f"target {what:30s} {mode:10s} measured {value:8.1f} us  {verdict}")
        ratio = osc_ratio[mode][0]
        verdict = "met" if ratio <= OSC_RATIO_TARGET else "MISSED"
        print(f"target {f'controller / OSC <= {OSC_RATIO_TARGET:.1f}x (median)':30s} {mode:10s} measured "
              f"{ratio:8.2f}x   {verdict}")
    for mode, values in qp_rows.items():
        p99 = float(np.median(values))
        verdict = "met" if p99 <= QP_P99_TARGET_US else "MISSED"
        print(f"target {f'QP solve p99 <= {QP_P99_TARGET_US:.0f} us':30s} {mode:10s} measured {p99:8.1f} us  "
              f"{verdict}")
    ok = rtf >= REACH_RTF_TARGET
    print(f"target reach real-time factor >= {REACH_RTF_TARGET:.0f}x      measured {rtf:8.1f}x  "
          f"{'met' if ok else 'MISSED'}")
    ok = slowdown <= MONITOR_SLOWDOWN_TARGET
    print(f"target {MONITORS} monitors slow reach <= {MONITOR_SLOWDOWN_TARGET:.1f}x  measured "
          f"{slowdown:8.2f}x  {'met' if ok else 'MISSED'}")
    ok = per_condition_us <= CONDITION_TARGET_US
    print(f"target condition per tick <= {CONDITION_TARGET_US:.0f} us     measured "
          f"{per_condition_us:8.1f} us {'met' if ok else 'MISSED'}")
    print("(wall-clock p99 includes time the OS gives to other processes; the CPU column does not)")
    return 0
