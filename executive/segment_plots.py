"""Plots of a segmentation: the states over the aligned data (paper 003 Fig. 8) and the criteria
with the frame and variables of interest chosen from them (Fig. 3/4)."""

from __future__ import annotations

import os

import numpy as np

from skills.learning.segmentation import Segmentation, in_frame, warp

AXES = "xyz"
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _states(ax, seg: Segmentation, dt_s: float) -> None:
    for k, s in enumerate(seg.states):
        ax.axvspan(s.start * dt_s, s.stop * dt_s, color=COLOURS[k % len(COLOURS)], alpha=0.12, lw=0)
    for p in seg.points[1:-1]:
        ax.axvline(p * dt_s, color="k", lw=0.8, ls="--")


def write_segmentation_plots(seg: Segmentation, demos, dt_s: float, folder: str) -> list[str]:
    """segmentation.png (aligned position and force of every demonstration in each state's frame,
    states shaded, segmentation points dashed) and criteria.png (the criteria per axis, frame and
    variable, with the chosen frame and variables of interest). Returns the file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(folder, exist_ok=True)
    T = seg.n_aligned
    t = np.arange(T) * dt_s
    fig, axes = plt.subplots(3, 2, figsize=(13, 8), sharex=True)
    for i, demo in enumerate(demos):
        for s in seg.states:
            x, F = in_frame(demo, s.frame)
            k = np.arange(s.start, s.stop)
            xa = warp(np.asarray(x, float), seg.index_map[i, k])
            Fa = warp(np.asarray(F, float), seg.index_map[i, k])
            for d in range(3):
                axes[d, 0].plot(t[k], xa[:, d], lw=0.6, color="0.3", alpha=0.5)
                axes[d, 1].plot(t[k], Fa[:, d], lw=0.6, color="0.3", alpha=0.5)
    for d in range(3):
        for col, (what, unit) in enumerate((("position", "m"), ("force", "N"))):
            ax = axes[d, col]
            _states(ax, seg, dt_s)
            ax.set_ylabel(f"{what} {AXES[d]} [{unit}]")
    labels = [f"{s.index + 1}: {s.frame}, " + "".join("F" if v == "force" else "x" for v in s.variables)
              for s in seg.states]
    for k, s in enumerate(seg.states):
        axes[0, 0].text((s.start + s.stop) / 2 * dt_s, 1.02, labels[k], ha="center", fontsize=8,
                        transform=axes[0, 0].get_xaxis_transform())
    axes[2, 0].set_xlabel("aligned time [s]")
    axes[2, 1].set_xlabel("aligned time [s]")
    fig.suptitle("Segmentation over the aligned demonstrations, each state in its frame "
                 "(state: frame, variable of interest per axis x/F)")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "segmentation.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(3, 2, figsize=(13, 8), sharex=True)
    for col, crit in enumerate((seg.frame_criteria, seg.variable_criteria)):
        for d in range(3):
            ax = axes[d, col]
            for o, frame in enumerate(crit.frames):
                for lv, (what, ls) in enumerate((("x", "-"), ("F", ":"))):
                    ax.plot(t, crit.C[o, lv, d], ls, lw=0.9, color=COLOURS[o % len(COLOURS)],
                            label=f"C({what}) in {frame}")
            _states(ax, seg, dt_s)
            ax.set_ylim(-1.05, 1.05)
            ax.set_ylabel(f"criterion, axis {AXES[d]}")
        axes[0, col].set_title(f"window w = {crit.window} samples"
                               + (" (reference frame)" if col == 0 else " (variable of interest)"))
        axes[2, col].set_xlabel("aligned time [s]")
    ax = axes[0, 0]
    chosen = [seg.frames[i] for i in seg.frame_index]
    for a, frame in _runs(chosen):
        ax.text(a * dt_s, 0.92, frame, fontsize=7)
    axes[0, 1].legend(fontsize=6, ncol=3, loc="lower left")
    fig.suptitle("Criteria C = Var_win - Var_trial per frame and variable (Eq. 3-5); "
                 "dashed: segmentation points")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "criteria.png"), dpi=110)
    plt.close(fig)
    return ["segmentation.png", "criteria.png"]


def _runs(values):
    out, last = [], None
    for k, v in enumerate(values):
        if v != last:
            out.append((k, v))
            last = v
    return out
