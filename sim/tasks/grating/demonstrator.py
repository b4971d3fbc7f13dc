"""Simulated kinesthetic grating demonstrations: a scripted person guides the simulated arm through the
whole task while the robot records what it measures.

The person is an impedance behaviour written as the shared controller's references (law
`cartesian`, 100 Hz), as a hand guiding a compliant arm: stiff along the grater and across it,
compliant along its normal, where the hand pushes by aiming below the surface (force = K_n times
the aim's depth). Per demonstration (deterministic in seed, layout and index):
1. reach the grater from a varied start pose along a varied path (a via point drawn around the
   straight line), ending with the vegetable's end on the top of the blade rows (optionally with a
   pause in the middle of the reach: the person stops to rearrange);
2. five passes down the blade rows, each pressing with a human-like force drawn inside the
   vegetable's band and varying along the pass, at a varied speed; lift, go back up, press again;
3. carry the remains to above the bowl along a varied path and open the gripper.
Recorded at 100 Hz (the tree rate): t, x (TCP, base frame), q (wxyz), F (the wrist sensor's
estimated external force), and the frames of the grater and the bowl located once from the camera
image by their markers (`perception.object_markers.locate_object` with the scene's calibration, as
the `locate` skill does at run time). N = 18 (3 vegetables x layouts 0..2 x 2) plus one with a
pause in the middle of the reach.

Regenerate the committed set with
    python -m sim.tasks.grating.demonstrator --out skills/grating/demonstrations --seed 0
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from perception.calibration import default_calibration_path, load_calibration
from perception.object_markers import locate_object, object_marker
from sim.session import SimSession, open_session
from sim.tasks.grating.station import StationParams
from skills.control.reference import ImpedanceReference
from skills.control.rotations import exp_rotation, log_rotation, rotation_from_wxyz, wxyz_from_rotation
from skills.learning.demonstration import Demonstration, Frame, save_demonstration

SCENE = "grating_table"
VEGETABLES = ("carrot", "cucumber", "zucchini")
LAYOUTS = (0, 1, 2)
REPEATS = 2
PASSES = 5
TICK_S = 0.01
FRAME_NAMES = ("grater", "bowl")
OBJECTS_DIR = Path(__file__).resolve().parents[3] / "trees" / "objects"


@dataclass(frozen=True)
class Person:
    """The guiding hand's impedance (grater frame: along the pass, across, along the normal)."""

    stiffness_pass_N_m: float = 2500.0
    stiffness_across_N_m: float = 2500.0
    stiffness_normal_N_m: float = 400.0
    stiffness_free_N_m: float = 1200.0
    stiffness_rot_Nm_rad: float = 60.0
    force_low: float = 0.45
    force_high: float = 0.8
    """The pressing force is drawn in [low, high] x the band (bite .. break) on a log scale."""
    lift_m: float = 0.025
    past_blades_m: float = 0.015


def vegetable_values(name: str) -> dict:
    """The vegetable of the object file trees/objects/NAME.yaml (material, length_m, diameter_m)."""
    path = OBJECTS_DIR / f"{name}.yaml"
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    try:
        return dict(data["blackboard"][StationParams.key])
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path}: needs blackboard: {{{StationParams.key}: {{material, length_m, "
                         f"diameter_m}}}}") from exc


def min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def locate_frames(session: SimSession) -> dict[str, Frame]:
    """The grater and bowl frames located from one camera image by their markers."""
    cal = load_calibration(default_calibration_path(SCENE))
    rgb, depth = session.camera.rgb(), session.camera.depth_m()
    frames = {}
    for name in FRAME_NAMES:
        T = locate_object(rgb, depth, cal.intrinsics, cal.T_robot_camera, object_marker(name))
        if T is None:
            raise RuntimeError(f"the camera does not see the {name}'s marker")
        frames[name] = Frame.from_matrix(T)
    return frames


class Script:
    """A chain of segments, each a function of the time since its start returning (position, rotation,
    stiffness in the base frame); the person's plan, executed one tick at a time."""

    def __init__(self) -> None:
        self.segments: list[tuple[float, object]] = []

    def add(self, duration_s: float, fn) -> None:
        self.segments.append((float(duration_s), fn))

    @property
    def duration_s(self) -> float:
        return sum(d for d, _ in self.segments)

    def at(self, t: float):
        for d, fn in self.segments:
            if t < d:
                return fn(t, d)
            t -= d
        d, fn = self.segments[-1]
        return fn(d, d)


def slerp(R0: np.ndarray, R1: np.ndarray, s: float) -> np.ndarray:
    return R0 @ exp_rotation(s * log_rotation(R0.T @ R1))


def generate_demonstration(vegetable: str, layout: int, index: int, seed: int = 0,
                           paused: bool = False, person: Person | None = None) -> Demonstration:
    """One demonstration of grating `vegetable` at object layout `layout`; deterministic."""
    person = person or Person()
    values = vegetable_values(vegetable)
    session = open_session(SCENE, seed=layout, object_name=vegetable, controller={"mode": "cartesian"},
                           object_values={StationParams.key: values}, record=False)
    try:
        return _demonstrate(session, vegetable, values, layout, index, seed, paused, person)
    finally:
        session.close()


def _demonstrate(session: SimSession, vegetable: str, values: dict, layout: int, index: int, seed: int,
                 paused: bool, person: Person) -> Demonstration:
    rng = np.random.default_rng([seed, VEGETABLES.index(vegetable), layout, index, int(paused)])
    info = session.scene.info
    hook = info["grating.hook"]
    mat = hook.contact.mat
    params = StationParams()
    lay = info["grating.layout"]
    R_g = info["grating.grater_rotation"]  # the person sees the real grater
    o_g = lay.grater_origin_m
    frames = locate_frames(session)
    robot = session.robot
    ctrl = robot.controller
    blade = hook.contact.grater.blade_length_m
    prot = params.protrusion_m

    def tcp_for_tip(tip_g: np.ndarray, removed_m: float = 0.0) -> np.ndarray:
        """TCP position (base) that puts the vegetable's end at `tip_g` (grater frame)."""
        return o_g + R_g @ (np.asarray(tip_g) + np.array([0.0, 0.0, prot - removed_m]))

    def K_grater(normal: float) -> np.ndarray:
        return R_g @ np.diag([person.stiffness_pass_N_m, person.stiffness_across_N_m, normal]) @ R_g.T

    K_free = np.diag([person.stiffness_free_N_m] * 3)
    # the grating orientation: tool z into the surface, tool x along the pass, a little tilt
    tilt = exp_rotation(rng.normal(0.0, 0.03, 3))
    R_grate = R_g @ np.diag([1.0, -1.0, -1.0]) @ tilt
    yaw_bowl = rng.uniform(-0.4, 0.4)
    R_bowl = np.array([[math.cos(yaw_bowl), -math.sin(yaw_bowl), 0.0],
                       [math.sin(yaw_bowl), math.cos(yaw_bowl), 0.0],
                       [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])

    # --- the start pose (reached before recording starts)
    state = robot.state()
    p_home = state.tool_position_m.copy()
    R_home = rotation_from_wxyz(state.tool_orientation_wxyz)
    p_start = np.array([rng.uniform(0.30, 0.42), rng.uniform(-0.12, 0.12), rng.uniform(0.30, 0.42)])
    R_start = exp_rotation(rng.normal(0.0, 0.12, 3)) @ R_home

    def move(p0, p1, R0, R1, K, via=None):
        def fn(t, d):
            s = min_jerk(t / d)
            if via is None:
                p = p0 + s * (p1 - p0)
            else:  # a quadratic Bezier through the via point: a curved, varied path
                p = (1 - s) ** 2 * p0 + 2 * s * (1 - s) * via + s**2 * p1
            return p, slerp(R0, R1, s), K
        return fn

    def run(script: Script, record: list | None) -> None:
        steps = int(round(script.duration_s / TICK_S))
        for k in range(steps):
            st = robot.state()
            if record is not None:
                record.append((st.t_s, st.tool_position_m.copy(), st.tool_orientation_wxyz.copy(),
                               st.wrench_external[:3].copy()))
            p, R, K = script.at(k * TICK_S)
            ctrl.set_reference(ImpedanceReference(
                position_m=p, orientation_wxyz=wxyz_from_rotation(R), stiffness_translational_N_m=K,
                stiffness_rotational_Nm_rad=np.diag([person.stiffness_rot_Nm_rad] * 3)))
            robot.advance(TICK_S)

    pre = Script()
    pre.add(2.5, move(p_home, p_start, R_home, R_start, K_free))
    pre.add(0.5, move(p_start, p_start, R_start, R_start, K_free))
    run(pre, None)

    # --- 1. reach the grater top
    top_tip = np.array([rng.uniform(-0.004, 0.004), rng.uniform(-0.006, 0.006), 0.0])
    above = tcp_for_tip(top_tip + [0.0, 0.0, person.lift_m])
    touch = tcp_for_tip(top_tip + [0.0, 0.0, -0.002])
    via = 0.5 * (p_start + above) + np.array([rng.uniform(-0.06, 0.06), rng.uniform(-0.08, 0.08),
                                              rng.uniform(0.0, 0.08)])
    reach = Script()
    t_reach = rng.uniform(2.6, 3.4)
    if paused:  # the person stops halfway to rearrange, then goes on
        mid = 0.5 * (p_start + via)
        R_mid = slerp(R_start, R_grate, 0.4)
        reach.add(0.5 * t_reach, move(p_start, mid, R_start, R_mid, K_free))
        reach.add(rng.uniform(1.5, 2.5), move(mid, mid, R_mid, R_mid, K_free))
        reach.add(0.6 * t_reach, move(mid, above, R_mid, R_grate, K_free, via=via))
    else:
        reach.add(t_reach, move(p_start, above, R_start, R_grate, K_free, via=via))
    K_touch = K_grater(person.stiffness_normal_N_m)
    reach.add(rng.uniform(0.4, 0.6), move(above, touch, R_grate, R_grate, K_touch))

    # --- 2. the passes
    K_press = K_grater(person.stiffness_normal_N_m)
    lo, hi = math.log(mat.bite_force_N), math.log(mat.break_force_N)
    passes = Script()
    tip_y = top_tip[1]
    removed_guess = 0.0
    for k in range(PASSES):
        force = math.exp(lo + rng.uniform(person.force_low, person.force_high) * (hi - lo))
        wobble = rng.uniform(0.05, 0.15)
        phase = rng.uniform(0.0, 2 * math.pi)
        depth = force / person.stiffness_normal_N_m
        x0 = top_tip[0] + rng.uniform(-0.003, 0.003)
        x1 = blade + person.past_blades_m + rng.uniform(-0.004, 0.006)
        y1 = tip_y + rng.uniform(-0.004, 0.004)
        t_pass = rng.uniform(1.4, 2.2)

        def press_fn(t, d, x0=x0, y0=tip_y, depth=depth, r=removed_guess):
            s = min_jerk(t / d)
            return tcp_for_tip([x0, y0, -0.002 - s * (depth - 0.002)], r), R_grate, K_press

        def slide_fn(t, d, x0=x0, y0=tip_y, x1=x1, y1=y1, depth=depth, w=wobble, ph=phase, r=removed_guess):
            s = min_jerk(t / d)
            aim = depth * (1.0 + w * math.sin(ph + 2 * math.pi * t / d))
            return tcp_for_tip([x0 + s * (x1 - x0), y0 + s * (y1 - y0), -aim], r), R_grate, K_press

        def lift_fn(t, d, x1=x1, y1=y1, depth=depth, r=removed_guess):
            s = min_jerk(t / d)
            return tcp_for_tip([x1, y1, -depth + s * (depth + person.lift_m)], r), R_grate, K_press

        passes.add(rng.uniform(0.25, 0.4), press_fn)
        passes.add(t_pass, slide_fn)
        passes.add(rng.uniform(0.3, 0.45), lift_fn)
        removed_guess += mat.shortening_per_pass_m
        if k < PASSES - 1:
            back_from = tcp_for_tip([x1, y1, person.lift_m], removed_guess - mat.shortening_per_pass_m)
            tip_y = top_tip[1] + rng.uniform(-0.006, 0.006)
            back_to = tcp_for_tip([top_tip[0], tip_y, person.lift_m], removed_guess)
            passes.add(rng.uniform(0.8, 1.2), move(back_from, back_to, R_grate, R_grate, K_press))
            touch_k = tcp_for_tip([top_tip[0], tip_y, -0.002], removed_guess)
            passes.add(rng.uniform(0.3, 0.45), move(back_to, touch_k, R_grate, R_grate, K_press))
    bottom = tcp_for_tip([x1, y1, person.lift_m], removed_guess - mat.shortening_per_pass_m)

    # --- 3. carry the remains to the bowl
    rim = lay.bowl_center_m
    over = rim + np.array([rng.uniform(-0.015, 0.015), rng.uniform(-0.015, 0.015),
                           prot + rng.uniform(0.06, 0.09)])
    via_b = 0.5 * (bottom + over) + np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05),
                                              rng.uniform(0.08, 0.16)])
    carry = Script()
    carry.add(rng.uniform(2.6, 3.4), move(bottom, over, R_grate, R_bowl, K_free, via=via_b))
    carry.add(rng.uniform(0.4, 0.6), move(over, over, R_bowl, R_bowl, K_free))

    samples: list = []
    run(reach, samples)
    t_reach_end = samples[-1][0]
    run(passes, samples)
    t_grate_end = samples[-1][0]
    run(carry, samples)
    hook.open_gripper()
    hold = Script()
    hold.add(0.5, move(over, over, R_bowl, R_bowl, K_free))
    run(hold, samples)

    t = np.array([s[0] for s in samples])
    t = t - t[0]
    x = np.array([s[1] for s in samples])
    q = np.array([s[2] for s in samples])
    F = np.array([s[3] for s in samples])
    truth = hook.ground_truth()
    t0 = samples[0][0]
    meta = {
        "task": "grating",
        "object": vegetable,
        "source": "simulated kinesthetic demonstration",
        "generator": "sim.tasks.grating.demonstrator",
        "seed": int(seed),
        "layout": int(layout),
        "index": int(index),
        "passes": PASSES,
        "vegetable_length_m": float(values["length_m"]),
        "vegetable_diameter_m": float(values["diameter_m"]),
        "paused": bool(paused),
        "frame_names": list(FRAME_NAMES),
        "tool_point": "gripper TCP (between the fingertips); the vegetable's end is 5 cm beyond it "
                      "along tool z, less what was grated",
        "phases_s": {"reach": [0.0, t_reach_end - t0], "grate": [t_reach_end - t0, t_grate_end - t0],
                     "carry": [t_grate_end - t0, float(t[-1])]},
        "successful_passes": truth["successful_passes"],
        "recorded_passes": truth["passes"],
        "grated_mass_g": truth["grated_mass_g"],
        "broken": truth["broken"],
        "in_bowl": truth["in_bowl"],
    }
    return Demonstration(t, x, q, None, F, {k: frames[k] for k in FRAME_NAMES}, meta)


def plan() -> list[tuple[str, int, int, bool]]:
    """(vegetable, layout, index, paused) of the committed set: 18 regular + 1 paused."""
    items = [(v, layout, r, False) for v in VEGETABLES for layout in LAYOUTS for r in range(REPEATS)]
    items.append(("carrot", 1, REPEATS, True))
    return items


def generate_all(seed: int, out_dir: str | Path, limit: int | None = None) -> list[Path]:
    out = Path(out_dir)
    paths = []
    for n, (veg, layout, index, paused) in enumerate(plan()[:limit]):
        demo = generate_demonstration(veg, layout, index, seed, paused)
        paths.append(save_demonstration(demo, out / f"{n:02d}.npz"))
        m = demo.meta
        print(f"{paths[-1]}: {veg} layout {layout} #{index}{' paused' if paused else ''}: "
              f"{m['successful_passes']}/{m['recorded_passes']} passes, {m['grated_mass_g']:.2f} g, "
              f"broken {m['broken']}, in bowl {m['in_bowl']}, {demo.duration_s:.1f} s", flush=True)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sim.tasks.grating.demonstrator",
        description="Simulate the kinesthetic grating demonstrations (18 + 1 with a pause).")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0, the committed set)")
    parser.add_argument("--out", type=Path, required=True,
                        help="output folder (the committed set is skills/grating/demonstrations)")
    parser.add_argument("--limit", type=int, default=None, help="only the first N demonstrations")
    args = parser.parse_args(argv)
    generate_all(args.seed, args.out, args.limit)
    return 0


if __name__ == "__main__":
    sys.exit(main())
