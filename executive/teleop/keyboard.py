"""The keyboard as a teleoperation device, in a terminal (raw mode, no window system needed).

Keys: w/s +x/-x, a/d +y/-y, r/f +z/-z, i/k +-roll (about x), j/l +-pitch (about y), u/o +-yaw (about
z); 1 and 2 are the device's two buttons; Tab / Shift-Tab (or n / p) select the next / previous
panel parameter, + / - scale it up / down, 0 sets it to zero; x or Ctrl-C ends. A terminal reports
key presses, not releases: a motion key counts as held while it repeats, i.e. until `hold_s` after
its last repeat (the terminal's auto-repeat interval is about 30-50 ms after a first delay of about
250-500 ms, which `first_hold_s` bridges).
"""

from __future__ import annotations

import os
import select
import sys
import termios
import tty

from executive.teleop.device import DeviceInput

MOTION_KEYS = {
    "w": (0, 1.0),
    "s": (0, -1.0),
    "a": (1, 1.0),
    "d": (1, -1.0),
    "r": (2, 1.0),
    "f": (2, -1.0),
    "i": (3, 1.0),
    "k": (3, -1.0),
    "j": (4, 1.0),
    "l": (4, -1.0),
    "u": (5, 1.0),
    "o": (5, -1.0),
}
COMMAND_KEYS = {
    "\t": "next",
    "n": "next",
    "\x1b[Z": "previous",
    "p": "previous",
    "+": "up",
    "=": "up",
    "-": "down",
    "0": "zero",
    "x": "quit",
    "\x03": "quit",
}


class KeyboardDevice:
    """Reads the controlling terminal (`fd`, default stdin) in raw mode; restores it on close."""

    name = "keyboard"

    def __init__(self, fd: int | None = None, hold_s: float = 0.12, first_hold_s: float = 0.6) -> None:
        self.fd = sys.stdin.fileno() if fd is None else fd
        if not os.isatty(self.fd):
            raise ValueError(
                "the keyboard device needs a terminal (stdin is not a tty); use --device script "
                "for unattended runs"
            )
        self._saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)
        self.hold_s, self.first_hold_s = hold_s, first_hold_s
        self._held: dict[str, tuple[float, float]] = {}  # key -> (first seen, last seen)
        self._quit = False

    def _keys(self) -> list[str]:
        keys: list[str] = []
        while select.select([self.fd], [], [], 0.0)[0]:
            data = os.read(self.fd, 64).decode(errors="ignore")
            if not data:
                self._quit = True
                break
            i = 0
            while i < len(data):
                if data.startswith("\x1b[Z", i):
                    keys.append("\x1b[Z")
                    i += 3
                else:
                    keys.append(data[i])
                    i += 1
        return keys

    def read(self, t_s: float) -> DeviceInput:
        twist = [0.0] * 6
        buttons = [False, False]
        commands = []
        for key in self._keys():
            if key in MOTION_KEYS:
                first = self._held.get(key, (t_s, t_s))[0]
                self._held[key] = (first, t_s)
            elif key in ("1", "2"):
                buttons[int(key) - 1] = True
            elif key in COMMAND_KEYS:
                commands.append(COMMAND_KEYS[key])
        for key, (first, last) in list(self._held.items()):
            hold = self.first_hold_s if last == first else self.hold_s
            if t_s - last > hold:
                del self._held[key]
                continue
            axis, sign = MOTION_KEYS[key]
            twist[axis] = sign
        if "quit" in commands:
            self._quit = True
        return DeviceInput(tuple(twist), (buttons[0], buttons[1]), tuple(commands))

    @property
    def finished(self) -> bool:
        return self._quit

    def close(self) -> None:
        termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
