"""Recognising that the knife is through, from what a real robot observes (never the simulator's crack).

The paper's observation (section 4.2): once the object is cut through, the blade's contact moves from
the object to the board and, the board being far stiffer, the force rises quickly while the blade
stops. So the cut counts as through when, continuously for `dwell_s`:
  - the blade (the tool point, the middle of the edge) is within `tolerance_m` of the board height,
  - the estimated external force pushes the blade up by at least `force_min_N`,
  - the blade has stopped moving vertically (|vertical speed| at most `speed_max_m_s`).
A blade held up in the material (stuck or still cutting) is above the board and fails the first test.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CutThroughParams:
    tolerance_m: float = 0.0015
    force_min_N: float = 3.0
    speed_max_m_s: float = 0.01
    dwell_s: float = 0.15


class CutThroughDetector:
    """Stateful test over a stream of observations (call `update` once per tick)."""

    def __init__(self, params: CutThroughParams | None = None) -> None:
        self.params = params or CutThroughParams()
        self.reset()

    def reset(self) -> None:
        self._since: float | None = None
        self.through = False
        self._last: tuple[float, float, float] | None = None

    @property
    def last(self) -> str:
        """The last observation in words ("" before the first): height above the board, upward
        force, vertical speed. Written when asked for, not at every tick."""
        if self._last is None:
            return ""
        height, force_up_N, vertical_speed_m_s = self._last
        return (f"blade {height * 1e3:.1f} mm above the board, upward force {force_up_N:.1f} N, "
                f"vertical speed {vertical_speed_m_s * 1e3:.1f} mm/s")

    @property
    def onset_s(self) -> float | None:
        """When the current board-contact signature began (None: not on the board now)."""
        return self._since

    def update(self, t_s: float, tool_z_m: float, board_z_m: float, force_up_N: float,
               vertical_speed_m_s: float) -> bool:
        """Feed one observation; True once the board-contact signature has lasted `dwell_s`."""
        p = self.params
        height = tool_z_m - board_z_m
        on_board = height <= p.tolerance_m and force_up_N >= p.force_min_N \
            and abs(vertical_speed_m_s) <= p.speed_max_m_s
        self._last = (height, force_up_N, vertical_speed_m_s)
        if not on_board:
            self._since = None
            return self.through
        if self._since is None:
            self._since = t_s
        if t_s - self._since >= p.dwell_s - 1e-9:
            self.through = True
        return self.through


def board_height_m(target: object) -> float:
    """Board surface height from a detection record (its box centre lies on the board)."""
    centre = target.get("centre_m") if isinstance(target, dict) else getattr(target, "centre_m", None)
    if centre is None or len(centre) != 3:
        raise ValueError(f"the detection has no board-surface centre 'centre_m' (got {centre!r})")
    return float(centre[2])
