"""Figures of a controller comparison, in the style of paper 000 Figs. 6-10.

Each figure overlays the compared modes (one colour per mode, the same in every figure):
  fig4   force tracking, for runs whose references gave a desired force (paper 002 Fig. 4): per
         axis the position error x - x_d, the contact force F against the desired F_d, the applied
         stiffness k, and the energy tank of the modes that have one; over the samples with F_d
  fig6   interaction force |F| over time, one panel per object
  fig7   joint torques tau_1..tau_7 over time, one figure per object
  fig8   reproduced position (reference dashed, tool solid) and stiffness K_xx, K_yy, K_zz, per object
  fig9   weighted joint power P = sum_i pi_i |tau_i omega_i| and cumulative energy, per object
  fig10  joint torque variation rate |d tau/dt| and angular acceleration |d omega/dt| (norms over the
         joints, moving RMS over SMOOTHING_WINDOW_S), per object
The quantities are those of `executive.metrics` (same functions), so a figure shows exactly what the
table summarises.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from executive.compare import NO_OBJECT
from executive.metrics import (
    JOINT_POWER_WEIGHTS,
    contact_force_N,
    cumulative_energy_J,
    joint_acceleration_rad_s2,
    torque_rate_Nm_s,
    weighted_power_W,
)
from executive.plots import stiffness_diagonal

MODE_COLOURS = {"hic": "tab:red", "aic": "tab:blue", "lic": "tab:green"}
OTHER_COLOURS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan")
SMOOTHING_WINDOW_S = 0.05

Series = dict[tuple[str, str], dict[str, np.ndarray]]


def mode_colour(mode: str, modes: list[str]) -> str:
    if mode in MODE_COLOURS:
        return MODE_COLOURS[mode]
    others = [m for m in modes if m not in MODE_COLOURS]
    return OTHER_COLOURS[others.index(mode) % len(OTHER_COLOURS)] if mode in others else "black"


def moving_rms(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving RMS of a 1-D signal over `window` samples (same length as the input)."""
    values = np.asarray(values, dtype=float)
    if window <= 1 or len(values) < window:
        return np.abs(values)
    kernel = np.ones(window) / window
    return np.sqrt(np.convolve(np.square(values), kernel, mode="same"))


def _window(t: np.ndarray) -> int:
    if len(t) < 2:
        return 1
    return max(1, int(round(SMOOTHING_WINDOW_S / float(np.median(np.diff(t))))))


def _has(ts: dict[str, np.ndarray], *names: str) -> bool:
    return all(name in ts and len(ts[name]) == len(ts["t"]) for name in names) and len(ts.get("t", ())) > 1


def _objects(series: Series) -> list[str]:
    return list(dict.fromkeys(obj for obj, _ in series))


def _title(obj: str) -> str:
    return "" if obj == NO_OBJECT else obj


def _suffix(obj: str) -> str:
    return "" if obj == NO_OBJECT else f"_{obj}"


def _runs(series: Series, obj: str, modes: list[str], *names: str) -> list[tuple[str, dict[str, np.ndarray]]]:
    """(mode, timeseries) of `obj` for the modes, in order, whose timeseries have all of `names`."""
    return [(m, series[(obj, m)]) for m in modes if (obj, m) in series and _has(series[(obj, m)], *names)]


def _runs_per_object(series: Series, modes: list[str], *names: str):
    """(object, its runs as `_runs` gives them) for every object with at least one such run."""
    per_object = [(obj, _runs(series, obj, modes, *names)) for obj in _objects(series)]
    return [(obj, runs) for obj, runs in per_object if runs]


def _grid(plt, rows: int, cols: int, width: float, height: float):
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False)
    return fig, axes


def interaction_force_figure(plt, series: Series, modes: list[str]):
    """Fig. 6: |F contact| over time, one panel per object, modes overlaid."""
    per_object = _runs_per_object(series, modes, "F_contact")
    if not per_object:
        return None
    cols = 2 if len(per_object) > 1 else 1
    rows = int(np.ceil(len(per_object) / cols))
    fig, axes = _grid(plt, rows, cols, 6.0, 3.0)
    for ax in axes.flat[len(per_object):]:
        ax.set_visible(False)
    for ax, (obj, runs) in zip(axes.flat, per_object, strict=False):
        for mode, ts in runs:
            ax.plot(ts["t"], contact_force_N(np.asarray(ts["F_contact"])), color=mode_colour(mode, modes),
                    lw=0.8, label=mode.upper())
        ax.set_title(_title(obj))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("interaction force [N]")
        ax.legend(loc="upper left", fontsize="small")
    fig.suptitle("Interaction force (cf. paper 000 Fig. 6)")
    return fig


def joint_torques_figure(plt, series: Series, obj: str, modes: list[str]):
    """Fig. 7: the seven joint torques of one object over time, modes overlaid."""
    runs = _runs(series, obj, modes, "tau")
    if not runs:
        return None
    joints = np.asarray(runs[0][1]["tau"]).shape[1]
    cols = 2
    rows = int(np.ceil(joints / cols))
    fig, axes = _grid(plt, rows, cols, 5.5, 2.0)
    for ax in axes.flat[joints:]:
        ax.set_visible(False)
    for j, ax in enumerate(axes.flat[:joints]):
        for mode, ts in runs:
            ax.plot(ts["t"], np.asarray(ts["tau"])[:, j], color=mode_colour(mode, modes), lw=0.8,
                    label=mode.upper())
        ax.set_ylabel(f"tau{j + 1} [N m]")
        ax.set_xlabel("time [s]")
    axes.flat[0].legend(loc="best", fontsize="small")
    fig.suptitle(f"Joint torques {_title(obj)} (cf. paper 000 Fig. 7)")
    return fig


def position_stiffness_figure(plt, series: Series, obj: str, modes: list[str]):
    """Fig. 8: reproduced position (reference x_d dashed, tool x solid) and stiffness diagonal (the one
    the tool sees solid, the mode's commanded one dashed, where they differ)."""
    runs = _runs(series, obj, modes, "x")
    if not runs:
        return None
    fig, axes = _grid(plt, 2, 3, 4.5, 2.8)
    for i, axis in enumerate("xyz"):
        for mode, ts in runs:
            colour = mode_colour(mode, modes)
            if _has(ts, "x_d"):
                axes[0, i].plot(ts["t"], np.asarray(ts["x_d"])[:, i], "--", color=colour, lw=0.8,
                                label=f"{mode.upper()} reference")
            axes[0, i].plot(ts["t"], np.asarray(ts["x"])[:, i], color=colour, lw=0.8,
                            label=f"{mode.upper()} tool")
            if _has(ts, "K"):
                diag = stiffness_diagonal(ts["K"])
                applied = stiffness_diagonal(ts["K_applied"]) if _has(ts, "K_applied") else None
                if applied is not None and np.isfinite(applied).any():
                    # what the tool sees (e.g. HIC bounded by Eq. 22 to the joint range), the mode's dashed
                    axes[1, i].plot(ts["t"], applied[:, i], color=colour, lw=0.8,
                                    label=f"{mode.upper()} at the tool")
                    axes[1, i].plot(ts["t"], diag[:, i], "--", color=colour, lw=0.6, alpha=0.7,
                                    label=f"{mode.upper()} commanded")
                else:
                    axes[1, i].plot(ts["t"], diag[:, i], color=colour, lw=0.8, label=mode.upper())
        axes[0, i].set_ylabel(f"{axis} [m]")
        axes[1, i].set_ylabel(f"K_{axis}{axis} [N/m]")
        axes[1, i].set_xlabel("time [s]")
    axes[0, 0].legend(loc="best", fontsize="x-small")
    axes[1, 0].legend(loc="best", fontsize="x-small")
    fig.suptitle(f"Reproduced position and stiffness {_title(obj)} (cf. paper 000 Fig. 8)")
    return fig


def power_energy_figure(plt, series: Series, modes: list[str]):
    """Fig. 9: weighted joint power and cumulative energy per object, modes overlaid."""
    per_object = _runs_per_object(series, modes, "tau", "dq")
    if not per_object:
        return None
    fig, axes = _grid(plt, len(per_object), 2, 6.0, 2.6)
    for row, (obj, runs) in enumerate(per_object):
        for mode, ts in runs:
            power = weighted_power_W(ts["tau"], ts["dq"])
            energy = cumulative_energy_J(ts["t"], power)
            colour = mode_colour(mode, modes)
            axes[row, 0].plot(ts["t"], power, color=colour, lw=0.8, label=mode.upper())
            axes[row, 1].plot(ts["t"], energy, color=colour, lw=1.2,
                              label=f"{mode.upper()}: {energy[-1]:.3g} J")
        axes[row, 0].set_ylabel("weighted power [W]")
        axes[row, 1].set_ylabel("energy [J]")
        axes[row, 0].set_title(_title(obj), loc="left")
        axes[row, 0].legend(loc="upper left", fontsize="small")
        axes[row, 1].legend(loc="upper left", fontsize="small")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    weights = ", ".join(f"{w:g}" for w in JOINT_POWER_WEIGHTS)
    fig.suptitle(f"Weighted power P = sum pi_i |tau_i omega_i|, pi = [{weights}] (cf. paper 000 Fig. 9)")
    return fig


def smoothness_figure(plt, series: Series, modes: list[str]):
    """Fig. 10: joint torque variation rate and angular acceleration (norms over joints, moving RMS)."""
    per_object = _runs_per_object(series, modes, "tau", "dq")
    if not per_object:
        return None
    fig, axes = _grid(plt, len(per_object), 2, 6.0, 2.6)
    for row, (obj, runs) in enumerate(per_object):
        for mode, ts in runs:
            t = np.asarray(ts["t"], dtype=float)
            window = _window(t)
            rate = np.linalg.norm(torque_rate_Nm_s(t, ts["tau"]), axis=1)
            acc = np.linalg.norm(joint_acceleration_rad_s2(t, ts["dq"]), axis=1)
            colour = mode_colour(mode, modes)
            axes[row, 0].plot(t[1:], moving_rms(rate, window), color=colour, lw=0.8, label=mode.upper())
            axes[row, 1].plot(t[1:], moving_rms(acc, window), color=colour, lw=0.8, label=mode.upper())
        axes[row, 0].set_ylabel("|d tau/dt| [N m/s]")
        axes[row, 1].set_ylabel("|d omega/dt| [rad/s^2]")
        axes[row, 0].set_title(_title(obj), loc="left")
        axes[row, 0].legend(loc="upper left", fontsize="small")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(
        f"(a) joint torque variation rate, (b) angular acceleration; moving RMS over "
        f"{SMOOTHING_WINDOW_S * 1000:g} ms (cf. paper 000 Fig. 10)"
    )
    return fig


def force_tracking_figure(plt, series: Series, obj: str, modes: list[str]):
    """Fig. 4 of paper 002: position error, F_contact vs F_d and stiffness per axis, tank energy."""
    runs = [(m, ts) for m, ts in _runs(series, obj, modes, "F_d", "F_contact", "x", "x_d")
            if np.isfinite(np.asarray(ts["F_d"])).all(axis=1).any()]
    if not runs:
        return None
    tank = any(_has(ts, "tank_energy_J") for _, ts in runs)
    fig, axes = _grid(plt, 4 if tank else 3, 3, 4.5, 2.5)
    for mode, ts in runs:
        colour = mode_colour(mode, modes)
        given = np.isfinite(np.asarray(ts["F_d"])).all(axis=1)
        t = np.asarray(ts["t"])[given]
        t = t - t[0]
        err = (np.asarray(ts["x"]) - np.asarray(ts["x_d"]))[given]
        F = np.asarray(ts["F_contact"])[given]
        stiffness = ts["K_applied"] if _has(ts, "K_applied") else ts.get("K")
        k = stiffness_diagonal(stiffness)[given] if stiffness is not None else None
        for i in range(3):
            axes[0, i].plot(t, 1e3 * err[:, i], color=colour, lw=0.8, label=mode.upper())
            axes[1, i].plot(t, F[:, i], color=colour, lw=0.8, label=f"{mode.upper()} F")
            if k is not None:
                axes[2, i].plot(t, k[:, i], color=colour, lw=0.8, label=mode.upper())
        if tank and _has(ts, "tank_energy_J"):
            axes[3, 0].plot(t, np.asarray(ts["tank_energy_J"])[given], color=colour, lw=0.8,
                            label=mode.upper())
    F_d_first = np.asarray(runs[0][1]["F_d"])
    given = np.isfinite(F_d_first).all(axis=1)
    t0 = np.asarray(runs[0][1]["t"])[given]
    for i, axis in enumerate("xyz"):
        axes[1, i].plot(t0 - t0[0], F_d_first[given][:, i], "k--", lw=1.0, label="F_d (prior)")
        axes[0, i].set_ylabel(f"{axis} - {axis}_d [mm]")
        axes[1, i].set_ylabel(f"F_{axis} [N]")
        axes[2, i].set_ylabel(f"k_{axis} [N/m]")
        axes[-1, i].set_xlabel("time since the desired force began [s]")
    if tank:
        axes[3, 0].set_ylabel("tank energy T [J]")
        axes[3, 0].legend(loc="best", fontsize="x-small")
        axes[3, 1].axis("off")
        axes[3, 2].axis("off")
    for row in range(3):
        axes[row, 0].legend(loc="best", fontsize="x-small")
    fig.suptitle(f"Force tracking {_title(obj)} (cf. paper 002 Fig. 4)")
    return fig


def write_comparison_plots(series: Series, folder: str, *, modes: list[str]) -> list[str]:
    """Write the figures the timeseries allow into `folder`; returns their file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(folder, exist_ok=True)
    written: list[str] = []

    def save(fig: Any, name: str) -> None:
        if fig is None:
            return
        fig.tight_layout()
        fig.savefig(os.path.join(folder, name), dpi=90)
        plt.close(fig)
        written.append(name)

    for obj in _objects(series):
        save(force_tracking_figure(plt, series, obj, modes), f"fig4_force_tracking{_suffix(obj)}.png")
    save(interaction_force_figure(plt, series, modes), "fig6_interaction_force.png")
    for obj in _objects(series):
        save(joint_torques_figure(plt, series, obj, modes), f"fig7_joint_torques{_suffix(obj)}.png")
    for obj in _objects(series):
        save(position_stiffness_figure(plt, series, obj, modes), f"fig8_position_stiffness{_suffix(obj)}.png")
    save(power_energy_figure(plt, series, modes), "fig9_power_energy.png")
    save(smoothness_figure(plt, series, modes), "fig10_torque_rate_acceleration.png")
    return written
