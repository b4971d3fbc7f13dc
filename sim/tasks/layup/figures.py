"""`hybridtree bench layup-figures`: the paper's Fig. 8-13 for each plate, and the measured figures.

For every plate (default: the layup tree's object files; `--objects` also takes object-file paths)
one run of trees/layup.yaml through the same path as `hybridtree run`, with the ply's contact log
kept, then per plate in `--out DIR`:
  PLATE_strokes.png    the roller's path over the plate outline, and the ply's cells (consolidated,
                       damaged, missed) (Fig. 8, 10, 12)
  PLATE_position.png   x, y, z of the tool and of the command over time (Fig. 8, 10, 12, rows)
  PLATE_tracking.png   position error per axis and orientation error (roll, pitch, yaw) while the
                       roller presses the ply (Fig. 9, 11, 13)
and a table: coverage, damaged fraction, largest position / orientation error in contact, mean
contact force, simulated and wall time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[3]


def _run(tree: Path, obj: str, seed: int):
    from executive.execute import execute
    from executive.loader import load_tree
    from sim.session import open_session

    doc = load_tree(str(tree), obj)
    session = open_session(
        doc.scene,
        seed=seed,
        controller=dict(doc.controller),
        object_name=doc.object_name,
        object_values=doc.blackboard,
    )
    hook = next(h for h in session.robot.step_hooks if type(h).__name__ == "PlyContact")
    hook.keep_log = True
    wall = time.perf_counter()
    try:
        report = execute(
            doc,
            robot=session.robot,
            mode=doc.controller.get("mode"),
            seed=seed,
            ground_truth=session.ground_truth,
        )
        ts = session.robot.timeseries()
    finally:
        session.close()
    return doc, report, ts, hook, time.perf_counter() - wall


def _plots(name: str, ts: dict, hook, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    geo, grid = hook.geo, hook.grid
    log = np.array(hook.log) if hook.log else np.zeros((0, 11))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    uv = geo.to_plate(ts["x"])
    pressing = np.zeros(len(uv), dtype=bool)
    if len(log):
        pressing = np.isin(np.round(ts["t"], 6), np.round(log[:, 0], 6))
    ax[0].plot(uv[:, 0], uv[:, 1], color="0.7", lw=0.8, label="transitions")
    ax[0].plot(
        np.where(pressing, uv[:, 0], np.nan),
        np.where(pressing, uv[:, 1], np.nan),
        color="C0",
        lw=1.2,
        label="strokes (pressing)",
    )
    o = np.vstack([geo.outline_uv_m, geo.outline_uv_m[:1]])
    ax[0].plot(o[:, 0], o[:, 1], "k-", lw=1.5, label="plate")
    ax[0].set(xlabel="u (m, along the strokes)", ylabel="v (m)", title=f"{name}: roller path", aspect="equal")
    ax[0].legend(fontsize=8, loc="upper right")
    state = np.where(~grid.inside, np.nan, np.where(grid.damaged, 2.0, np.where(grid.consolidated, 1.0, 0.0)))
    c = grid.params.cell_m
    lo = grid.origin_uv
    ax[1].imshow(
        state.T,
        origin="lower",
        cmap=matplotlib.colors.ListedColormap(["tab:red", "tab:green", "black"]),
        vmin=0,
        vmax=2,
        extent=(lo[0], lo[0] + c * grid.shape[0], lo[1], lo[1] + c * grid.shape[1]),
    )
    ax[1].plot(o[:, 0], o[:, 1], "k-", lw=1.5)
    ax[1].set(
        xlabel="u (m)",
        ylabel="v (m)",
        aspect="equal",
        title=f"ply: {100 * grid.coverage:.1f} % consolidated, {100 * grid.damaged_fraction:.2f} % damaged",
    )
    fig.tight_layout()
    fig.savefig(out / f"{name}_strokes.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for k, axis in enumerate("xyz"):
        ax[k].plot(ts["t"], ts["x_d"][:, k], color="C1", lw=1.0, label="command")
        ax[k].plot(ts["t"], ts["x"][:, k], color="C0", lw=0.8, label="tool")
        ax[k].set_ylabel(f"{axis} (m)")
    ax[0].legend(fontsize=8)
    ax[2].set_xlabel("t (s)")
    ax[0].set_title(f"{name}: tool position and command (base frame)")
    fig.tight_layout()
    fig.savefig(out / f"{name}_position.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    if len(log):
        t = log[:, 0]
        err = log[:, 4:7] - log[:, 1:4]
        for k, axis in enumerate("xyz"):
            ax[0].plot(
                t,
                np.where(np.diff(t, prepend=t[0]) < 0.0015, err[:, k], np.nan) * 1e3,
                lw=0.8,
                label=f"{axis}",
            )
        for k, axis in enumerate(("roll (x)", "pitch (y)", "yaw (z)")):
            ax[1].plot(
                t, np.where(np.diff(t, prepend=t[0]) < 0.0015, log[:, 7 + k], np.nan), lw=0.8, label=axis
            )
    ax[0].axhline(5.0, color="k", ls="--", lw=0.8)
    ax[0].axhline(-5.0, color="k", ls="--", lw=0.8)
    ax[1].axhline(0.02, color="k", ls="--", lw=0.8)
    ax[1].axhline(-0.02, color="k", ls="--", lw=0.8)
    ax[0].set(
        ylabel="command - tool (mm)", title=f"{name}: tracking error while pressing the ply (bounds dashed)"
    )
    ax[1].set(ylabel="orientation error (rad)", xlabel="t (s)")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"{name}_tracking.png", dpi=110)
    plt.close(fig)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="hybridtree bench layup-figures", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--tree", default=str(REPO / "trees" / "layup.yaml"))
    parser.add_argument(
        "--objects",
        default="big_plate,small_plate,inclined_plate",
        help="comma-separated object names or object-file paths",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs/layup-figures", help="folder for the PNG figures")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(
        f"{'plate':16s} {'status':8s} {'strokes':>7s} {'coverage':>9s} {'damaged':>8s} {'track max':>10s} "
        f"{'orient max':>11s} {'force mean':>11s} {'p max':>8s} {'sim s':>6s} {'wall s':>7s}"
    )
    failed = 0
    for obj in [o.strip() for o in args.objects.split(",") if o.strip()]:
        doc, report, ts, hook, wall = _run(Path(args.tree), obj, args.seed)
        name = doc.object_name
        task = report["metrics"]["task"]
        log = np.array(hook.log)
        strokes = int(1 + np.sum(np.diff(log[:, 0]) > 0.1)) if len(log) else 0  # pressing phases
        _plots(name, ts, hook, out)
        ok = (
            task["coverage"] >= 0.98
            and task["damaged_fraction"] == 0.0
            and task["tracking_max_m"] < 0.005
            and task["orientation_max_rad"] < 0.02
            and report["status"] == "SUCCESS"
        )
        failed += not ok
        print(
            f"{name:16s} {report['status']:8s} {strokes:7d} {100 * task['coverage']:8.2f}% "
            f"{100 * task['damaged_fraction']:7.2f}% {task['tracking_max_m'] * 1e3:8.2f}mm "
            f"{task['orientation_max_rad']:10.4f}r {task['contact_force_mean_N']:9.1f} N "
            f"{task['ply_pressure_max_Pa'] / 1e3:5.0f}kPa {report['sim_time_s']:6.1f} {wall:7.1f}",
            flush=True,
        )
    print(
        f"figures in {out}/; acceptance (coverage >= 98 %, no damage, < 5 mm, < 0.02 rad): "
        f"{'met' if not failed else f'MISSED on {failed} plate(s)'}"
    )
    return 0 if not failed else 1
