"""PNG plots of a run: tool position vs reference, stiffness, joint torques, contact force.

Every figure is titled with the run (tree, object, mode, seed), every axis named with its unit, and
the run's events (strategy decisions and switches, monitor verdicts, FSM transitions, first contact)
are marked on the time axis. The stiffness plot shows the mode's (commanded) stiffness and the one the
tool sees under the control law (`K_applied`, e.g. after Eq. 22's joint-range bound) when recorded.
"""

from __future__ import annotations

import os

import numpy as np


def stiffness_diagonal(K: np.ndarray) -> np.ndarray:
    """Per sample, the diagonal of N x 3 x 3 stiffness records (N x k records are taken as they are)."""
    K = np.asarray(K, dtype=float)
    return np.diagonal(K, axis1=1, axis2=2) if K.ndim == 3 else K.reshape(len(K), -1)


CONTACT_N = 0.5
"""A contact force above this (N) counts as contact (as the force metrics do)."""


def contact_onsets(ts: dict[str, np.ndarray]) -> list[tuple[float, str]]:
    """(time, "contact") where the contact force rises above CONTACT_N after being below it."""
    if "F_contact" not in ts or len(ts["t"]) == 0:
        return []
    touching = np.linalg.norm(np.asarray(ts["F_contact"], dtype=float), axis=1) > CONTACT_N
    starts = np.flatnonzero(touching & ~np.r_[False, touching[:-1]])
    return [(float(ts["t"][i]), "contact") for i in starts[:20]]


def write_plots(ts: dict[str, np.ndarray], folder: str, *, title: str = "",
                events: list[tuple[float, str]] = ()) -> list[str]:
    """Write the plots the timeseries allows into `folder`; returns the file names written.
    title: the run (tree, object, mode, seed); events: (time, label) marked on every time axis."""
    if not ts or "t" not in ts or len(ts["t"]) == 0:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(ts["t"], dtype=float)
    written = []
    marks = sorted([*events, *contact_onsets(ts)])

    def save(fig, name: str, what: str) -> None:
        axes = fig.get_axes()
        for ax in axes:
            for when, _ in marks:
                ax.axvline(when, color="0.5", lw=0.7, ls=":")
        for when, label in marks[:12]:
            axes[0].annotate(label, (when, 1.0), xycoords=("data", "axes fraction"), rotation=90, fontsize=6,
                             va="top", ha="right", color="0.3", xytext=(-1, -2), textcoords="offset points")
        fig.suptitle(f"{what}: {title}" if title else what, fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, name), dpi=100)
        plt.close(fig)
        written.append(name)

    if "x" in ts:
        x = np.asarray(ts["x"], dtype=float)
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 6))
        for i, axis in enumerate("xyz"):
            axes[i].plot(t, x[:, i], label="tool")
            if "x_d" in ts:
                axes[i].plot(t, np.asarray(ts["x_d"], dtype=float)[:, i], "--", label="reference")
            axes[i].set_ylabel(f"{axis} [m]")
        axes[0].legend(loc="best")
        axes[-1].set_xlabel("time [s]")
        save(fig, "position.png", "tool position and reference (base frame)")
    if "K" in ts:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        diag = stiffness_diagonal(ts["K"])
        applied = stiffness_diagonal(ts["K_applied"]) if "K_applied" in ts else None
        shown = applied is not None and np.isfinite(applied).any() and not np.allclose(applied, diag)
        for i in range(diag.shape[1]):
            name = "K_" + "xyz"[i] * 2 if diag.shape[1] == 3 else f"K[{i},{i}]"
            line = ax.plot(t, diag[:, i], "--" if shown else "-",
                           label=f"{name} commanded" if shown else name)[0]
            if shown:
                ax.plot(t, applied[:, i], color=line.get_color(), label=f"{name} at the tool")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("stiffness [N/m]")
        ax.legend(loc="best", fontsize="small", ncol=2 if shown else 1)
        save(fig, "stiffness.png", "translational stiffness (base frame)")
    if "tau" in ts:
        tau = np.asarray(ts["tau"], dtype=float)
        fig, ax = plt.subplots(figsize=(8, 3.5))
        for j in range(tau.shape[1]):
            ax.plot(t, tau[:, j], label=f"joint {j + 1}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("torque [N m]")
        ax.legend(loc="best", fontsize="small", ncol=4)
        save(fig, "torques.png", "joint torques")
    if "F_contact" in ts:
        from executive.metrics import contact_force_N

        fig, ax = plt.subplots(figsize=(8, 3))
        ax.plot(t, contact_force_N(np.asarray(ts["F_contact"], dtype=float)))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("|F contact| [N]")
        save(fig, "force.png", "contact force on the tool (simulator)")
    return written
