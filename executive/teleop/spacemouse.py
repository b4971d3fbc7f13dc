"""A 3Dconnexion SpaceMouse (the paper's 3D mouse) through `pyspacemouse` (optional extra `teleop`).

The device's six axes (already in [-1, 1]) are the twist, its two buttons the mode buttons; axes below
`deadband` are read as zero. Axes follow the device's convention (x right, y forward, z up), mapped to
the base frame with the operator facing the robot along base -x: base x = device y, base y = -device x.
"""

from __future__ import annotations

from executive.teleop.device import DeviceInput


class SpaceMouseDevice:
    name = "spacemouse"

    def __init__(self, deadband: float = 0.05) -> None:
        try:
            import pyspacemouse
        except ImportError as exc:
            raise ValueError(
                "the spacemouse device needs pyspacemouse: pip install 'hybridtree[teleop]' "
                f"(it also needs the hidapi system library) ({exc})"
            ) from exc
        try:
            self._mouse = pyspacemouse.open()
        except Exception as exc:  # noqa: BLE001 (the driver raises several kinds; all mean: not usable)
            raise ValueError(
                "no usable SpaceMouse (is it plugged in, and may this user read its hidraw "
                f"device? see the udev rule in pyspacemouse's documentation): {exc}"
            ) from exc
        if self._mouse is None:
            raise ValueError("no SpaceMouse found (is it plugged in?)")
        self.deadband = deadband

    def read(self, t_s: float) -> DeviceInput:
        s = self._mouse.read()
        raw = (s.y, -s.x, s.z, s.pitch, -s.roll, s.yaw)
        twist = tuple(0.0 if abs(a) < self.deadband else max(-1.0, min(1.0, float(a))) for a in raw)
        b = [*list(getattr(s, "buttons", None) or []), 0, 0]
        return DeviceInput(twist, (bool(b[0]), bool(b[1])))

    @property
    def finished(self) -> bool:
        return False

    def close(self) -> None:
        self._mouse.close()
