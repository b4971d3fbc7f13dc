"""The input-device interface: a twist and two buttons per tick, plus panel commands.

A device's `read(t_s)` returns one `DeviceInput`: the twist (6 numbers in [-1, 1]: linear x y z,
angular x y z, base frame), the two buttons' states and the panel commands typed since the last
read. The teleoperation loop scales the twist into a displacement (paper 001 Eq. 32); the buttons'
presses switch modes (button 1: teleoperation <-> autonomous, button 2: collaboration on/off).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

PANEL_COMMANDS = ("next", "previous", "up", "down", "zero", "quit")
"""Panel commands: select the next / previous controller parameter, scale it up / down, set it to
zero, end the session."""


@dataclass(frozen=True)
class DeviceInput:
    twist: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    buttons: tuple[bool, bool] = (False, False)
    commands: tuple[str, ...] = field(default_factory=tuple)


class InputDevice(Protocol):
    name: str

    def read(self, t_s: float) -> DeviceInput: ...

    @property
    def finished(self) -> bool:
        """True when the device has nothing more to give (a script's end)."""
        ...

    def close(self) -> None: ...
