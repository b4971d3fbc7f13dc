"""`hybridtree bench perception` (the cutting task's): detection accuracy on rendered vegetable scenes,
and training of the vegetable classifier.

Evaluation (default): each vegetable at 10 seeded poses (scene `cutting_vegetable`: position within
+-5 cm of the board centre, yaw in [-90, 90] deg), detected with the shipped calibration file (never
the simulator's camera pose) and compared with the simulator's truth: class, box centre on the board
(mm), yaw modulo the box symmetry (deg), cutting points on the top surface (mm, robot frame, worst
of the n points). Prints the distributions (the README table) and optionally writes them as JSON.

`--train`: renders the training scenes (seeds 1000 + k, disjoint from the evaluation seeds 0-9),
fits the Gaussian colour/shape classifier and writes `perception/models/vegetables.npz`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

KINDS = ("potato", "cucumber", "carrot", "eggplant")
SCENE = "cutting_vegetable"
TRAIN_SEED0 = 1000


def _frame(kind: str, seed: int, depth_noise_mm: float = 0.0):
    """RGB, depth and truth of one scene; optional depth noise, std depth_noise_mm * (d / 1 m)^2
    (a stereo RGB-D camera's error grows with the square of the distance)."""
    from sim.session import open_session

    s = open_session(SCENE, seed=seed, object_name=kind)
    try:
        rgb, depth = s.camera.rgb(), s.camera.depth_m()
        truth = s.scene.info["vegetable.truth"]
    finally:
        s.close()
    if depth_noise_mm > 0:
        rng = np.random.default_rng(10_000 + seed)
        depth = (
            depth
            + rng.normal(size=depth.shape) * 1e-3 * depth_noise_mm * np.nan_to_num(depth, posinf=0.0) ** 2
        )
    return rgb, depth, truth


def train(n_per_class: int, out: str | None, log) -> int:
    from perception.calibration.file import default_calibration_path, load_calibration
    from perception.detection.classical import ClassicalDetector
    from perception.detection.classifier import FEATURE_NAMES, GaussianClassifier
    from perception.detection.config import MODELS_DIR

    cal = load_calibration(default_calibration_path(SCENE))
    det = ClassicalDetector(cal, None)
    X, y = [], []
    for kind in KINDS:
        for k in range(n_per_class):
            rgb, depth, _ = _frame(kind, TRAIN_SEED0 + k)
            ds = [d for d in det.detect(rgb, depth) if not d.truncated] or det.detect(rgb, depth)
            if not ds:
                log(f"  {kind} seed {TRAIN_SEED0 + k}: nothing segmented, skipped")
                continue
            X.append([ds[0].features[f] for f in FEATURE_NAMES])
            y.append(kind)
        log(f"  {kind}: {sum(1 for v in y if v == kind)} training images")
    clf = GaussianClassifier.fit(np.array(X), y)
    path = out or str(MODELS_DIR / "vegetables.npz")
    clf.save(path, extra={"scene": SCENE, "train_seeds": [TRAIN_SEED0, TRAIN_SEED0 + n_per_class - 1]})
    print(
        f"trained on {len(y)} rendered images "
        f"(seeds {TRAIN_SEED0}-{TRAIN_SEED0 + n_per_class - 1}); wrote {path}"
    )
    return 0


def evaluate_scene(detector, kind: str, seed: int, depth_noise_mm: float = 0.0) -> dict:
    from perception.boxes import angle_difference_deg
    from perception.cutting import cutting_parameters

    rgb, depth, truth = _frame(kind, seed, depth_noise_mm)
    ds = detector.detect(rgb, depth)
    row = {"kind": kind, "seed": seed, "yaw_true_deg": math.degrees(truth.yaw_rad), "n_detections": len(ds)}
    if not ds:
        return {**row, "class": None}
    d = ds[0]
    spec = detector.cutting.for_class(d.class_name)
    T = np.array([truth.axis_point_m(t) for t in cutting_parameters(spec)])
    X = d.cutting_points_robot_m
    cut_err = min(np.linalg.norm(X - T, axis=1).max(), np.linalg.norm(X[::-1] - T, axis=1).max())
    return {
        **row,
        "class": d.class_name,
        "confidence": d.confidence,
        "centre_error_mm": float(1000 * np.linalg.norm(d.centre_robot_m[:2] - truth.position_m[:2])),
        "angle_error_deg": angle_difference_deg(d.yaw_rad, truth.yaw_rad),
        "cut_point_error_mm": float(1000 * cut_err),
        "length_error_mm": float(1000 * (d.size_m[0] - truth.length_m)),
        "truncated": d.truncated,
    }


def _dist(v) -> str:
    v = np.asarray(v, dtype=float)
    return f"{np.mean(v):6.2f} {np.median(v):6.2f} {np.percentile(v, 95):6.2f} {np.max(v):6.2f}"


def evaluate(n_seeds: int, out: str | None, log, depth_noise_mm: float = 0.0) -> int:
    from perception.calibration.file import default_calibration_path, load_calibration
    from perception.detection import make_detector

    cal_path = default_calibration_path(SCENE)
    cal = load_calibration(cal_path)
    det = make_detector(None, cal)
    rows = []
    nan = float("nan")
    t0 = time.perf_counter()
    for kind in KINDS:
        for seed in range(n_seeds):
            r = evaluate_scene(det, kind, seed, depth_noise_mm)
            rows.append(r)
            log(
                f"  {kind:8s} seed {seed}: {r.get('class')} "
                f"centre {r.get('centre_error_mm', nan):.2f} mm "
                f"angle {r.get('angle_error_deg', nan):.2f} deg "
                f"cut {r.get('cut_point_error_mm', nan):.2f} mm"
            )
    ok = [r for r in rows if r.get("class") is not None]
    acc = sum(r["class"] == r["kind"] for r in rows) / len(rows)
    print(
        f"perception: {len(rows)} scenes ({n_seeds} seeds x {len(KINDS)} vegetables), "
        f"calibration {cal_path.name} "
        f"(residual rms {cal.residual_rms_mm:.3f} mm, {cal.n_views} views), {time.perf_counter() - t0:.0f} s"
    )
    if depth_noise_mm > 0:
        print(f"depth noise: {depth_noise_mm} mm at 1 m (std, growing with the square of the distance)")
    print(f"class accuracy: {100 * acc:.1f} %")
    print("| metric | vegetable | mean | median | p95 | max |")
    print("|---|---|---|---|---|---|")
    for key, name in (
        ("centre_error_mm", "box-centre error (mm)"),
        ("angle_error_deg", "angle error (deg)"),
        ("cut_point_error_mm", "cutting-point error (mm)"),
    ):
        for kind in (*KINDS, "all"):
            v = [r[key] for r in ok if kind in ("all", r["kind"])]
            if v:
                m = _dist(v).split()
                print(f"| {name} | {kind} | {' | '.join(m)} |")
    if out:
        with open(out, "w") as f:
            json.dump({"rows": rows, "class_accuracy": acc}, f, indent=2)
        print(f"wrote {out}")
    return 0


def main(argv: list[str]) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    p = argparse.ArgumentParser(prog="hybridtree bench perception", description=__doc__.split("\n\n")[0])
    p.add_argument("--train", action="store_true", help="train the classifier instead of evaluating")
    p.add_argument("--seeds", type=int, default=10, help="poses per vegetable (evaluation: seeds 0..N-1)")
    p.add_argument("--train-images", type=int, default=12, help="training images per vegetable")
    p.add_argument("--out", help="JSON results (evaluation) or model file (training)")
    p.add_argument("--depth-noise-mm", type=float, default=0.0, help="add depth noise (std at 1 m, mm)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)

    def log(msg: str) -> None:
        if not a.quiet:
            print(msg, file=sys.stderr, flush=True)

    if a.train:
        return train(a.train_images, a.out, log)
    return evaluate(a.seeds, a.out, log, a.depth_noise_mm)
