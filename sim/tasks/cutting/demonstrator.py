"""Synthetic human cutting demonstrations: wrist trajectories, EMG-style stiffness and measured force.

Stands in for the paper's recording set-up (body tracker for the wrist, EMG armband for stiffness,
paper 000 section 2.2 and 4.2): four demonstrations per vegetable and cutting style (slice for potato
and cucumber, saw for carrot and eggplant) on the `cutting_board` scene, saved in the demonstration
format of `skills.learning.demonstration`.

Each demonstration is a chain of minimum-jerk segments of the knife edge's midpoint (the tool point):
approach from a start point to above the cutting point, touch down, cutting strokes along the edge
that descend to the board (slice: two long draws; saw: several short back-and-forth strokes), a short
press on the board, and a lift. The human variability is drawn from the seed: object position and yaw
on the board, start point, cutting point along the object, stroke length and count, and the duration
of every segment, plus a small tremor. The stiffness is K(t) = alpha(t) * K_bar with K_bar SPD and
anisotropic, its eigenvectors along the blade edge, the blade face normal (across the cut) and the
vertical; alpha(t) is a muscle co-activation that rises with the cutting load, as EMG does. The force
is what a wrist force sensor would measure: the fracture-energy cutting model (`sim.tasks.cutting.model`)
driven along the trajectory, plus the board's reaction once the blade is through (the hand's
impedance pressing a little below the board: K_zz times the overshoot), plus sensor noise.

Regenerate the committed data set with
    python -m sim.tasks.cutting.demonstrator --seed 0 --out skills/cutting/demonstrations
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.tasks.cutting.materials import material
from sim.tasks.cutting.model import Blade, CuttingModel
from skills.learning.demonstration import Demonstration, Frame, save_demonstration

STYLES: dict[str, str] = {"potato": "slice", "cucumber": "slice", "carrot": "saw", "eggplant": "saw"}
"""Cutting style demonstrated for each vegetable (paper 000, section 4)."""
N_DEMOS = 4
MODEL_DT_S = 0.002
"""The cutting model is driven kinematically here, so 500 Hz resolves the force well."""
SAMPLE_HZ = 100.0
"""Rate of the saved samples (the tree rate; body trackers record at 30-100 Hz)."""


@dataclass(frozen=True)
class StyleProfile:
    """Nominal human parameters of a cutting style (the generator varies them per demonstration)."""

    strokes: int
    stroke_length_m: float
    stroke_duration_s: float
    stiffness_bar_N_m: tuple[float, float, float]
    """K_bar eigenvalues along (blade edge, blade face normal, vertical)."""
    alpha_rest: float
    alpha_gain: float
    """alpha = alpha_rest + alpha_gain * load / (load + load_half_N) while cutting."""


PROFILES: dict[str, StyleProfile] = {
    # slicing: the arm drives long draws along the edge (stiff along the draw, against the slicing
    # force and face friction) and keeps the blade in the cut plane, while it lets the blade sink under
    # a light, compliant press (Atkins: a light push with a long draw cuts with the least force)
    "slice": StyleProfile(2, 0.07, 1.3, (900.0, 900.0, 600.0), 0.35, 0.65),
    # sawing: short strokes, stiffer along the edge to drive them, stiffest vertically to press
    "saw": StyleProfile(6, 0.035, 0.45, (600.0, 1000.0, 800.0), 0.4, 0.7),
}
CUT_POINT_X_M: dict[str, float] = {"potato": 0.0, "cucumber": 0.03, "carrot": -0.03, "eggplant": -0.02}
"""Nominal cutting point along each object's long axis (object frame)."""
LOAD_HALF_N = 8.0
BOARD_OVERSHOOT_M = 0.015
"""How far below the board the hand aims at the end of the cut (its impedance presses on the board)."""


def min_jerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk time scaling on [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def quat_wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w x y z, w >= 0) of a rotation matrix."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0.0 else -q


def small_rotation(rx: float, ry: float, rz: float) -> np.ndarray:
    """Rotation by the vector (rx, ry, rz) (Rodrigues)."""
    w = np.array([rx, ry, rz])
    a = float(np.linalg.norm(w))
    if a < 1e-12:
        return np.eye(3)
    k = w / a
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * K + (1.0 - math.cos(a)) * K @ K


def smooth_noise(rng: np.random.Generator, n: int, dt_s: float, sigma: float, corr_s: float) -> np.ndarray:
    """Band-limited Gaussian noise (first-order low-pass of white noise), standard deviation ~sigma."""
    a = math.exp(-dt_s / corr_s)
    white = rng.normal(0.0, sigma * math.sqrt(1.0 - a * a), n)
    out = np.empty(n)
    acc = rng.normal(0.0, sigma)
    for i in range(n):
        acc = a * acc + white[i]
        out[i] = acc
    return out


@dataclass(frozen=True)
class Scene:
    """What the demonstrator needs of the cutting_board scene: board top and camera pose (base frame)."""

    board_top_m: np.ndarray
    camera: Frame


def cutting_scene() -> Scene:
    """Board top and camera pose from the `cutting_board` scene preset (this task's scenes folder)."""
    from sim.scene import load_preset

    preset = load_preset("cutting_board")
    boards = [o for o in preset.objects if o.get("type") == "board"]
    if not boards or preset.camera is None:
        raise ValueError("scene cutting_board: the demonstrator needs a board object and a camera")
    board = boards[0]
    pos = np.array(board.get("pos_m", (0.5, 0.0, 0.0)), dtype=float)
    height = float(board.get("size_m", (0.4, 0.3, 0.02))[2])
    cam = preset.camera
    return Scene(pos + [0.0, 0.0, height], Frame(cam.rotation_base_camera_cv(), np.array(cam.pos_m, float)))


def _segments(
    waypoints: list[np.ndarray], durations: list[float], dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Chain minimum-jerk segments through `waypoints` (each K-dim); returns time and samples."""
    t_knots = np.concatenate([[0.0], np.cumsum(durations)])
    t = np.arange(0.0, t_knots[-1] + 0.5 * dt_s, dt_s)
    out = np.empty((t.size, waypoints[0].size))
    idx = np.clip(np.searchsorted(t_knots, t, side="right") - 1, 0, len(durations) - 1)
    s = min_jerk((t - t_knots[idx]) / np.asarray(durations)[idx])
    W = np.array(waypoints)
    out[:] = W[idx] + s[:, None] * (W[idx + 1] - W[idx])
    return t, out


def _phases(durations: list[float], t_end: float) -> dict[str, list[float]]:
    """Start and end time of each phase: approach, touch down, strokes, press on the board, lift."""
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    n = len(durations)
    spans = {"approach": (0, 1), "touch_down": (1, 2), "strokes": (2, n - 2), "board": (n - 2, n - 1),
             "lift": (n - 1, n)}
    return {k: [float(knots[a]), float(min(knots[b], t_end))] for k, (a, b) in spans.items()}


def generate_demonstration(
    vegetable: str, index: int, seed: int, scene: Scene | None = None
) -> Demonstration:
    """One synthetic demonstration of cutting `vegetable` in its style; deterministic in (seed, index)."""
    if vegetable not in STYLES:
        raise ValueError(f"unknown vegetable {vegetable!r}; known: {', '.join(STYLES)}")
    scene = scene or cutting_scene()
    style = STYLES[vegetable]
    prof = PROFILES[style]
    veg_id = list(STYLES).index(vegetable)
    rng = np.random.default_rng([seed, veg_id, index])
    mat = material(vegetable)
    shape = mat.shape

    # Object pose on the board: long axis along base y (across the robot's reach), varied.
    yaw = math.pi / 2.0 + rng.uniform(-0.25, 0.25)
    R_obj = rot_z(yaw)
    p_obj = scene.board_top_m + np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 0.0])
    x_cut = CUT_POINT_X_M[vegetable] + rng.uniform(-0.01, 0.01)
    section = shape.section(x_cut)
    edge_dir = R_obj[:, 1]  # blade edge along the object's y axis: cut across the long axis
    if edge_dir[0] < 0.0:
        edge_dir = -edge_dir  # the edge is a line: hold the knife with its tip away from the robot
    R_cut = np.column_stack([edge_dir, np.cross(np.array([0.0, 0.0, 1.0]), edge_dir), [0.0, 0.0, 1.0]])
    cut_point = p_obj + R_obj @ np.array([x_cut, 0.0, section.z_top_m])
    end_point = p_obj + R_obj @ np.array([x_cut, 0.0, 0.0])

    # Waypoints in the cutting frame (edge direction u, vertical z), relative to the cut point.
    n_strokes = prof.strokes + int(rng.integers(0, 2)) if style == "saw" else prof.strokes
    length = prof.stroke_length_m * rng.uniform(0.8, 1.2)
    timing = rng.uniform(0.85, 1.15)
    start = cut_point + np.array(
        [rng.uniform(-0.14, -0.10), rng.uniform(-0.05, 0.05), rng.uniform(0.12, 0.18)]
    )
    u0 = 0.5 * length if style == "slice" else 0.5 * length * rng.uniform(0.6, 1.0)
    above = cut_point + edge_dir * u0 + [0.0, 0.0, 0.01 + rng.uniform(0.0, 0.01)]
    touch = cut_point + edge_dir * u0 + [0.0, 0.0, 0.001]
    waypoints = [start, above, touch]
    durations = [rng.uniform(1.2, 1.6) * timing, rng.uniform(0.35, 0.5) * timing]
    depth_total = section.z_top_m + BOARD_OVERSHOOT_M * rng.uniform(0.8, 1.2)
    increments = rng.uniform(0.7, 1.3, n_strokes)  # depth gained per stroke varies from stroke to stroke
    depths = np.cumsum(increments) / increments.sum() * depth_total
    u = u0
    for k in range(n_strokes):
        u = -u if style == "slice" else -np.sign(u) * 0.5 * length * rng.uniform(0.7, 1.0)
        waypoints.append(cut_point + edge_dir * u - [0.0, 0.0, depths[k] - 0.001])
        durations.append(prof.stroke_duration_s * rng.uniform(0.85, 1.15) * timing)
    dwell = waypoints[-1].copy()
    waypoints.append(dwell)
    durations.append(rng.uniform(0.15, 0.3))
    waypoints.append(dwell + [0.0, 0.0, depth_total + rng.uniform(0.06, 0.09)])
    durations.append(rng.uniform(0.7, 0.9) * timing)

    t, target = _segments(waypoints, durations, MODEL_DT_S)
    n = t.size
    tremor = np.column_stack([smooth_noise(rng, n, MODEL_DT_S, 3e-4, 0.08) for _ in range(3)])
    # In contact the material carries the blade: no vertical tremor from touch-down to lift-off.
    in_contact = (t >= sum(durations[:1])) & (t <= sum(durations[:-1]))
    tremor[:, 2] *= 1.0 - np.convolve(in_contact.astype(float), np.ones(100) / 100.0, mode="same")
    target = target + tremor
    board_z = scene.board_top_m[2]
    x = target.copy()
    x[:, 2] = np.maximum(x[:, 2], board_z)  # the board stops the blade; the hand aims lower
    overshoot = np.maximum(board_z - target[:, 2], 0.0)
    v = np.gradient(x, MODEL_DT_S, axis=0)

    # Knife orientation: vertical blade, edge along edge_dir, small wobble (tool z down, tool x on edge).
    # (the cut guides the blade: little yaw; a little more roll and pitch)
    wobble = np.column_stack([smooth_noise(rng, n, MODEL_DT_S, s, 0.3) for s in (0.015, 0.015, 0.004)])
    R_tool0 = np.column_stack([edge_dir, np.cross([0.0, 0.0, -1.0], edge_dir), [0.0, 0.0, -1.0]])

    # Force: cutting model along the trajectory (edge-site frame: x edge, z towards the spine).
    model = CuttingModel(mat, Blade())
    flip = np.diag([1.0, -1.0, -1.0])
    force = np.zeros((n, 3))
    through_t = None
    q = np.empty((n, 4))
    for i in range(n):
        R_tool = small_rotation(*wobble[i]) @ R_tool0
        q[i] = quat_wxyz(R_tool)
        p_o = R_obj.T @ (x[i] - p_obj)
        step = model.step(p_o, R_obj.T @ R_tool @ flip, R_obj.T @ v[i], np.zeros(3), MODEL_DT_S)
        force[i] = R_obj @ step.force_N
        if through_t is None and model.cut_through:
            through_t = float(t[i])

    # Stiffness: K(t) = alpha(t) * K_bar, alpha from the load (EMG co-activation) with EMG-like noise.
    scale = rng.uniform(0.9, 1.1, 3)  # eigenvectors: edge, face normal (= across the cut), vertical
    K_bar = R_cut @ np.diag(np.array(prof.stiffness_bar_N_m) * scale) @ R_cut.T
    cutting = (t >= sum(durations[:2])) & (t <= sum(durations[:-1]))
    board_force = K_bar[2, 2] * overshoot
    load = np.linalg.norm(force, axis=1) + board_force
    load_s = np.convolve(load, np.ones(50) / 50.0, mode="same")  # muscles respond within ~0.1 s
    ramp = np.convolve(cutting.astype(float), np.ones(150) / 150.0, mode="same")
    alpha = prof.alpha_rest + ramp * prof.alpha_gain * (0.4 + load_s / (load_s + LOAD_HALF_N))
    alpha *= np.exp(smooth_noise(rng, n, MODEL_DT_S, 0.05, 0.08))
    K = alpha[:, None, None] * K_bar[None, :, :]
    force[:, 2] += board_force
    force += np.column_stack([smooth_noise(rng, n, MODEL_DT_S, 0.15, 0.01) for _ in range(3)])

    # Resample to the saved rate.
    every = int(round(1.0 / (SAMPLE_HZ * MODEL_DT_S)))
    sel = slice(0, n, every)
    frames = {
        "start": Frame(R_cut, x[0].copy()),
        "end": Frame(R_cut, end_point),
        "camera": scene.camera,
        "object": Frame(R_obj, p_obj),
    }
    meta = {
        "task": "cutting",
        "object": vegetable,
        "style": style,
        "source": "synthetic",
        "generator": "sim.tasks.cutting.demonstrator",
        "seed": int(seed),
        "index": int(index),
        "strokes": int(n_strokes),
        "stroke_length_m": float(length),
        "cut_point_m": [float(c) for c in cut_point],
        "cut_through": through_t is not None,
        "cut_through_time_s": through_t,
        "phases_s": _phases(durations, t[-1]),
        "tool_point": "middle of the knife edge",
    }
    K_saved = K[sel]
    K_saved = 0.5 * (K_saved + np.swapaxes(K_saved, 1, 2))
    return Demonstration(
        t[sel].copy(), x[sel].copy(), q[sel].copy(), K_saved, force[sel].copy(), frames, meta
    )


def generate_all(seed: int, out_dir: str | Path, vegetables: list[str] | None = None,
                 n_demos: int = N_DEMOS) -> list[Path]:
    """Write `n_demos` demonstrations per vegetable into `out_dir` as `<vegetable>_<style>_<k>.npz`."""
    scene = cutting_scene()
    out = Path(out_dir)
    paths = []
    for veg in vegetables or list(STYLES):
        for k in range(n_demos):
            demo = generate_demonstration(veg, k, seed, scene)
            paths.append(save_demonstration(demo, out / f"{veg}_{STYLES[veg]}_{k}.npz"))
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sim.tasks.cutting.demonstrator",
        description="Generate the synthetic cutting demonstrations (4 per vegetable and style).",
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0, the committed set)")
    parser.add_argument("--out", type=Path, required=True,
                        help="output folder (the committed set is skills/cutting/demonstrations)")
    parser.add_argument("--objects", default=",".join(STYLES), help="comma-separated vegetables")
    parser.add_argument("--demos", type=int, default=N_DEMOS, help="demonstrations per vegetable")
    args = parser.parse_args(argv)
    vegetables = [v.strip() for v in args.objects.split(",") if v.strip()]
    unknown = [v for v in vegetables if v not in STYLES]
    if unknown:
        parser.error(f"unknown vegetable(s) {unknown}; known: {', '.join(STYLES)}")
    if args.demos < 1:
        parser.error("--demos must be at least 1")
    paths = generate_all(args.seed, args.out, vegetables, args.demos)
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
