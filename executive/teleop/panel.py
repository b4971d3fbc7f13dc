"""The operator's panel (paper 001 section 5.2, Fig. 5) in the terminal: contact force, mode, stiffness
and damping, the selected parameter changed with the panel commands while teleoperating.

Parameters (base frame): K_x, K_y, K_z (N/m), K_rot (N m/rad), D_x, D_y, D_z (N s/m). `up` / `down`
scale the selected one by `step` (1.25) / 1 / step, `zero` sets it to 0 (an axis without stiffness:
free for collaboration); stiffness is kept within [0, 10000] N/m, damping within [0, 1000] N s/m.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TextIO

import numpy as np

NAMES = ("K_x", "K_y", "K_z", "K_rot", "D_x", "D_y", "D_z")
UNITS = ("N/m", "N/m", "N/m", "Nm/rad", "Ns/m", "Ns/m", "Ns/m")
LIMITS = (10000.0, 10000.0, 10000.0, 500.0, 1000.0, 1000.0, 1000.0)


@dataclass
class ControllerPanel:
    values: list[float] = field(default_factory=lambda: [3000.0, 3000.0, 6000.0, 150.0, 100.0, 100.0, 150.0])
    selected: int = 0
    step: float = 1.25

    def apply(self, command: str) -> None:
        i = self.selected
        if command == "next":
            self.selected = (i + 1) % len(NAMES)
        elif command == "previous":
            self.selected = (i - 1) % len(NAMES)
        elif command == "up":
            self.values[i] = min(LIMITS[i], max(self.values[i], 1.0) * self.step)
        elif command == "down":
            self.values[i] = self.values[i] / self.step
        elif command == "zero":
            self.values[i] = 0.0

    @property
    def stiffness_N_m(self) -> np.ndarray:
        return np.array(self.values[0:3])

    @property
    def stiffness_rot_Nm_rad(self) -> float:
        return self.values[3]

    @property
    def damping_N_s_m(self) -> np.ndarray:
        return np.array(self.values[4:7])

    def line(self, mode: str, t_s: float, force_N: np.ndarray, stiffness_N_m: np.ndarray) -> str:
        """One status line: time, mode, contact force, the stiffness in force and every parameter."""
        cells = []
        for k, (name, unit) in enumerate(zip(NAMES, UNITS, strict=True)):
            value = stiffness_N_m[k] if k < 3 else self.values[k]
            text = f"{name} {value:.0f} {unit}"
            cells.append(f"[{text}]" if k == self.selected else text)
        f = np.asarray(force_N, dtype=float)
        return (
            f"t {t_s:6.2f} s  {mode:13s} F {np.linalg.norm(f):5.1f} N ({f[0]:+5.1f} {f[1]:+5.1f} "
            f"{f[2]:+5.1f})  " + "  ".join(cells)
        )

    def show(self, stream: TextIO, text: str) -> None:
        stream.write("\r\x1b[K" + text)
        stream.flush()
