"""`hybridtree bench layup-figures`: the paper's Fig. 8-13 for each plate, and the measured figures.

For every plate (default: the three plates' object files; `--objects` also takes object-file paths)
one `hybridtree run trees/layup.yaml --object PLATE --out DIR/PLATE` in its own process (report.json,
timeseries.npz and task_arrays.npz: the ply's cells and the contact log), then per plate in DIR:
  PLATE_strokes.png    the roller's path over the plate outline, and the ply's cells (consolidated,
                       damaged, missed) (Fig. 8, 10, 12)
  PLATE_position.png   x, y, z of the tool and of the command over time (Fig. 8, 10, 12, rows)
  PLATE_tracking.png   position error per axis and orientation error (about x, y, z) while the
                       roller presses the ply (Fig. 9, 11, 13)
and a table: strokes, coverage, damaged fraction, largest position / orientation error in contact,
mean contact force, largest ply pressure, simulated and wall time.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[3]


def _run(tree: Path, obj: str, seed: int, folder: Path) -> float:
    """One `hybridtree run` (its own process, the command's own path) into `folder`; its wall time."""
    wall = time.perf_counter()
    command = [sys.executable, "-m", "executive.cli", "run", str(tree), "--object", obj, "--seed", str(seed),
               "--out", str(folder), "--quiet"]
    subprocess.run(command, check=False, cwd=REPO, stdout=subprocess.DEVNULL)
    return time.perf_counter() - wall


def _gaps(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """NaN where the contact log jumps (between strokes), so lines are not drawn across."""
    out = np.array(values, dtype=float)
    out[np.r_[False, np.diff(t) > 0.0015]] = np.nan
    return out


def _plots(name: str, ts: dict, arrays: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    log, outline, cells = arrays["contact_log"], arrays["plate_outline_uv_m"], arrays["ply_state"]
    inside = cells >= 0
    coverage = float((cells == 1).sum() / max(1, inside.sum()))
    damaged = float((cells == 2).sum() / max(1, inside.sum()))
    uv = (ts["x"] - arrays["plate_origin_m"]) @ arrays["plate_rotation"]
    pressing = np.isin(np.round(ts["t"], 6), np.round(log[:, 0], 6)) if len(log) else np.zeros(len(uv), bool)
    o = np.vstack([outline, outline[:1]])

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    ax[0].plot(uv[:, 0], uv[:, 1], color="0.7", lw=0.8, label="transitions")
    ax[0].plot(np.where(pressing, uv[:, 0], np.nan), np.where(pressing, uv[:, 1], np.nan), color="C0", lw=1.2,
               label="strokes (pressing)")
    ax[0].plot(o[:, 0], o[:, 1], "k-", lw=1.5, label="plate")
    ax[0].set(xlabel="u (m, along the strokes)", ylabel="v (m)", title=f"{name}: roller path", aspect="equal")
    ax[0].legend(fontsize=8, loc="upper right")
    c, lo = float(arrays["ply_cell_m"]), arrays["ply_origin_uv_m"]
    extent = (lo[0], lo[0] + c * cells.shape[0], lo[1], lo[1] + c * cells.shape[1])
    ax[1].imshow(np.where(inside, cells, np.nan).T, origin="lower", vmin=0, vmax=2, extent=extent,
                 cmap=ListedColormap(["tab:red", "tab:green", "black"]))
    ax[1].plot(o[:, 0], o[:, 1], "k-", lw=1.5)
    ax[1].set(xlabel="u (m)", ylabel="v (m)", aspect="equal",
              title=f"ply: {100 * coverage:.1f} % consolidated, {100 * damaged:.2f} % damaged")
    fig.tight_layout()
    fig.savefig(out / f"{name}_strokes.png", dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for k, axis in enumerate("xyz"):
        ax[k].plot(ts["t"], ts["x_d"][:, k], color="C1", lw=1.0, label="command")
        ax[k].plot(ts["t"], ts["x"][:, k], color="C0", lw=0.8, label="tool")
        ax[k].set_ylabel(f"{axis} (m)")
    ax[0].legend(fontsize=8)
    ax[0].set_title(f"{name}: tool position and command (base frame)")
    ax[2].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out / f"{name}_position.png", dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    if len(log):
        t = log[:, 0]
        for k, axis in enumerate("xyz"):
            ax[0].plot(t, _gaps(t, (log[:, 4 + k] - log[:, 1 + k]) * 1e3), lw=0.8, label=axis)
        for k, axis in enumerate(("about x (roll)", "about y (pitch)", "about z (yaw)")):
            ax[1].plot(t, _gaps(t, log[:, 7 + k]), lw=0.8, label=axis)
    for a, bound in ((ax[0], 5.0), (ax[1], 0.02)):
        a.axhline(bound, color="k", ls="--", lw=0.8)
        a.axhline(-bound, color="k", ls="--", lw=0.8)
        a.legend(fontsize=8)
    ax[0].set(ylabel="command - tool (mm)",
              title=f"{name}: tracking error while pressing the ply (bounds dashed)")
    ax[1].set(ylabel="orientation error (rad)", xlabel="t (s)")
    fig.tight_layout()
    fig.savefig(out / f"{name}_tracking.png", dpi=90)
    plt.close(fig)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="hybridtree bench layup-figures",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--tree", default=str(REPO / "trees" / "layup.yaml"))
    parser.add_argument("--objects", default="big_plate,small_plate,inclined_plate",
                        help="comma-separated object names or object-file paths")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs/layup-figures", help="folder for the runs and the PNG figures")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    print(f"{'plate':16s} {'status':8s} {'strokes':>7s} {'coverage':>9s} {'damaged':>8s} {'track max':>10s} "
          f"{'orient max':>11s} {'force mean':>11s} {'p max':>8s} {'sim s':>6s} {'wall s':>7s}")
    failed = 0
    for obj in [o.strip() for o in args.objects.split(",") if o.strip()]:
        name = Path(obj).stem
        folder = out / name
        wall = _run(Path(args.tree).resolve(), str(Path(obj).resolve()) if obj.endswith(".yaml") else obj,
                    args.seed, folder)
        if not (folder / "report.json").exists():
            print(f"{name:16s} the run wrote no report (see `hybridtree run ... --object {obj}`)")
            failed += 1
            continue
        report = json.loads((folder / "report.json").read_text())
        task = report["metrics"]["task"]
        with np.load(folder / "timeseries.npz") as f:
            ts = {k: f[k] for k in f.files}
        with np.load(folder / "task_arrays.npz") as f:
            arrays = {k: f[k] for k in f.files}
        log = arrays["contact_log"]
        strokes = int(1 + np.sum(np.diff(log[:, 0]) > 0.1)) if len(log) else 0  # pressing phases
        _plots(name, ts, arrays, out)
        ok = (report["status"] == "SUCCESS" and task["coverage"] >= 0.98 and task["damaged_fraction"] == 0.0
              and task["tracking_max_m"] < 0.005 and task["orientation_max_rad"] < 0.02)
        failed += not ok
        print(f"{name:16s} {report['status']:8s} {strokes:7d} {100 * task['coverage']:8.2f}% "
              f"{100 * task['damaged_fraction']:7.2f}% {task['tracking_max_m'] * 1e3:8.2f}mm "
              f"{task['orientation_max_rad']:10.4f}r {task['contact_force_mean_N']:9.1f} N "
              f"{task['ply_pressure_max_Pa'] / 1e3:5.0f}kPa {report['sim_time_s']:6.1f} {wall:7.1f}",
              flush=True)
    verdict = "met" if not failed else f"MISSED on {failed} plate(s)"
    print(f"figures in {args.out}/; acceptance (coverage >= 98 %, no damage, < 5 mm, < 0.02 rad): {verdict}")
    return 0 if not failed else 1
