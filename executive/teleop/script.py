"""The scripted operator: reproducible teleoperation for demonstrations and tests.

Either a YAML script of segments, each held for its duration,

    segments:
      - {duration_s: 1.0}                                   # hands off
      - {duration_s: 1.25, twist: [0, 0, -0.1, 0, 0, 0]}    # the twist, as a device gives it
      - {duration_s: 0.01, buttons: [true, false]}          # press button 1
      - {duration_s: 0.01, commands: [next, up]}            # panel commands (given once)

or the inputs recorded with a demonstration (`NAME.inputs.npz`), replayed tick by tick: the same
inputs on the same tree, scene and seed give the same demonstration, bit for bit.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import yaml

from executive.teleop.device import PANEL_COMMANDS, DeviceInput


class ScriptedOperator:
    name = "script"

    def __init__(self, inputs: list[tuple[float, DeviceInput]]) -> None:
        self._inputs = inputs
        self._i = 0

    @classmethod
    def load(cls, path: str | Path) -> ScriptedOperator:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"operator script not found: {path} (a .yaml script or a recorded .inputs.npz)")
        if path.name.endswith(".inputs.npz"):
            return cls(load_inputs(path))
        data = yaml.safe_load(path.read_text()) or {}
        segments = data.get("segments") if isinstance(data, dict) else None
        if not isinstance(segments, list) or not segments:
            raise ValueError(
                f"{path}: an operator script needs `segments:`, a list of "
                "{duration_s, twist, buttons, commands}"
            )
        inputs, t = [], 0.0
        for k, seg in enumerate(segments):
            where = f"{path}: segments[{k}]"
            unknown = set(seg) - {"duration_s", "twist", "buttons", "commands"}
            if unknown:
                raise ValueError(f"{where}: unknown key(s) {sorted(unknown)}")
            twist = tuple(float(v) for v in seg.get("twist", [0.0] * 6))
            if len(twist) != 6 or max(abs(v) for v in twist) > 1.0:
                raise ValueError(f"{where}: twist must be 6 numbers in [-1, 1]")
            commands = tuple(seg.get("commands", ()))
            bad = [c for c in commands if c not in PANEL_COMMANDS]
            if bad:
                raise ValueError(
                    f"{where}: unknown panel command(s) {bad}; known: {', '.join(PANEL_COMMANDS)}"
                )
            buttons = tuple(bool(b) for b in seg.get("buttons", (False, False)))
            inputs.append((t, DeviceInput(twist, (buttons[0], buttons[1]), commands)))
            t += float(seg.get("duration_s", 0.0))
        inputs.append((t, DeviceInput(commands=("quit",))))
        return cls(inputs)

    def read(self, t_s: float) -> DeviceInput:
        """The input in force at t_s; buttons and commands only at the tick their segment starts."""
        current = None
        while self._i < len(self._inputs) and self._inputs[self._i][0] <= t_s + 1e-9:
            current = self._inputs[self._i][1]
            self._i += 1
        if current is not None:
            self._last = DeviceInput(current.twist)
            return current
        return getattr(self, "_last", DeviceInput())

    @property
    def finished(self) -> bool:
        return self._i >= len(self._inputs)

    def close(self) -> None:
        pass


def save_inputs(path: str | Path, log: list[tuple[float, DeviceInput]]) -> Path:
    """Write the per-tick inputs of a session (replayable by `ScriptedOperator.load`)."""
    path = Path(path)
    np.savez_compressed(
        path,
        t=np.array([t for t, _ in log], dtype=float),
        twist=np.array([i.twist for _, i in log], dtype=float).reshape(len(log), 6),
        buttons=np.array([i.buttons for _, i in log], dtype=bool).reshape(len(log), 2),
        commands=np.array(json.dumps([list(i.commands) for _, i in log])),
    )
    return path


def load_inputs(path: Path) -> list[tuple[float, DeviceInput]]:
    with np.load(path, allow_pickle=False) as d:
        t, twist, buttons = d["t"], d["twist"], d["buttons"]
        commands = json.loads(str(d["commands"]))
    return [
        (
            float(t[k]),
            DeviceInput(
                tuple(float(v) for v in twist[k]),
                (bool(buttons[k][0]), bool(buttons[k][1])),
                tuple(commands[k]),
            ),
        )
        for k in range(len(t))
    ]
