"""PNG plots of a run: tool position vs reference, stiffness, joint torques, contact force."""

from __future__ import annotations

import os

import numpy as np


def stiffness_diagonal(K: np.ndarray) -> np.ndarray:
    """Per sample, the diagonal of N x 3 x 3 stiffness records (N x k records are taken as they are)."""
    K = np.asarray(K, dtype=float)
    return np.diagonal(K, axis1=1, axis2=2) if K.ndim == 3 else K.reshape(len(K), -1)


def write_plots(ts: dict[str, np.ndarray], folder: str) -> list[str]:
    """Write the plots the timeseries allows into `folder`; returns the file names written."""
    if not ts or "t" not in ts or len(ts["t"]) == 0:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(ts["t"], dtype=float)
    written = []

    def save(fig, name: str) -> None:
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
        save(fig, "position.png")
    if "K" in ts:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        diag = stiffness_diagonal(ts["K"])
        for i in range(diag.shape[1]):
            ax.plot(t, diag[:, i], label=f"K[{i},{i}]")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("stiffness")
        ax.legend(loc="best", fontsize="small")
        save(fig, "stiffness.png")
    if "tau" in ts:
        tau = np.asarray(ts["tau"], dtype=float)
        fig, ax = plt.subplots(figsize=(8, 3.5))
        for j in range(tau.shape[1]):
            ax.plot(t, tau[:, j], label=f"joint {j + 1}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("torque [N m]")
        ax.legend(loc="best", fontsize="small", ncol=4)
        save(fig, "torques.png")
    if "F_contact" in ts:
        from executive.metrics import contact_force_N

        fig, ax = plt.subplots(figsize=(8, 3))
        ax.plot(t, contact_force_N(np.asarray(ts["F_contact"], dtype=float)))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("|F contact| [N]")
        save(fig, "force.png")
    return written
