"""Vegetable shapes as cross-sections along the cut.

Object frame: origin on the board surface under the centre of the object, x along the long axis,
z up. A cut is a plane x = const; every shape here has elliptic cross-sections across x, given by
their half-width (along y), half-height (along z) and the height of their centre above the board.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Section:
    """An elliptic cross-section: |y| <= half_width, z in z_center +- half_height * sqrt(1 - (y/hw)^2)."""

    half_width_m: float
    half_height_m: float
    z_center_m: float

    @property
    def area_m2(self) -> float:
        return math.pi * self.half_width_m * self.half_height_m

    @property
    def z_top_m(self) -> float:
        return self.z_center_m + self.half_height_m

    @property
    def z_bottom_m(self) -> float:
        return self.z_center_m - self.half_height_m


@dataclass(frozen=True)
class Ellipsoid:
    """Ellipsoid with semi-axes (a along x, b along y, c along z) resting on the board at x = 0."""

    semi_axes_m: tuple[float, float, float]

    @property
    def length_m(self) -> float:
        return 2.0 * self.semi_axes_m[0]

    @property
    def height_m(self) -> float:
        return 2.0 * self.semi_axes_m[2]

    @property
    def max_half_width_m(self) -> float:
        return self.semi_axes_m[1]

    def section(self, x_m: float) -> Section | None:
        a, b, c = self.semi_axes_m
        u = 1.0 - (x_m / a) ** 2
        if u <= 0.0:
            return None
        s = math.sqrt(u)
        return Section(b * s, c * s, c)

    def volume_m3(self) -> float:
        a, b, c = self.semi_axes_m
        return 4.0 / 3.0 * math.pi * a * b * c


@dataclass(frozen=True)
class TaperedCylinder:
    """Circular sections whose radius goes linearly from radius_start (x = -L/2) to radius_end (x = +L/2).

    The object lies on the board along its lowest line, so each section touches the board (z_center = r).
    A plain cylinder is the case radius_start == radius_end.
    """

    radius_start_m: float
    radius_end_m: float
    length_m: float

    @property
    def height_m(self) -> float:
        return 2.0 * max(self.radius_start_m, self.radius_end_m)

    @property
    def max_half_width_m(self) -> float:
        return max(self.radius_start_m, self.radius_end_m)

    def radius_at(self, x_m: float) -> float:
        u = x_m / self.length_m + 0.5
        return self.radius_start_m + (self.radius_end_m - self.radius_start_m) * u

    def section(self, x_m: float) -> Section | None:
        if abs(x_m) > 0.5 * self.length_m:
            return None
        r = self.radius_at(x_m)
        return Section(r, r, r)

    def volume_m3(self) -> float:
        r0, r1 = self.radius_start_m, self.radius_end_m
        return math.pi * self.length_m * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0


Shape = Ellipsoid | TaperedCylinder


def shape_from_spec(spec: dict[str, Any], where: str = "shape") -> Shape:
    """Build a shape from its YAML mapping ({kind: ellipsoid | cylinder | tapered_cylinder, ...})."""
    if not isinstance(spec, dict) or "kind" not in spec:
        raise ValueError(f"{where}: expected a mapping with 'kind' (ellipsoid, cylinder, tapered_cylinder)")
    kind = spec["kind"]
    keys = {
        "ellipsoid": {"semi_axes_m"},
        "cylinder": {"radius_m", "length_m"},
        "tapered_cylinder": {"radius_start_m", "radius_end_m", "length_m"},
    }
    if kind not in keys:
        raise ValueError(f"{where}: unknown shape kind {kind!r}; use one of {sorted(keys)}")
    given = set(spec) - {"kind"}
    if given != keys[kind]:
        raise ValueError(
            f"{where}: shape {kind!r} needs exactly {sorted(keys[kind])}, got {sorted(given)}"
        )

    def positive(name: str, value: Any) -> float:
        if not isinstance(value, int | float) or not value > 0:
            raise ValueError(f"{where}.{name}: must be a positive number of metres, got {value!r}")
        return float(value)

    if kind == "ellipsoid":
        axes = spec["semi_axes_m"]
        if not isinstance(axes, list | tuple) or len(axes) != 3:
            raise ValueError(f"{where}.semi_axes_m: expected 3 numbers [a, b, c], got {axes!r}")
        return Ellipsoid(tuple(positive(f"semi_axes_m[{i}]", v) for i, v in enumerate(axes)))
    if kind == "cylinder":
        r = positive("radius_m", spec["radius_m"])
        return TaperedCylinder(r, r, positive("length_m", spec["length_m"]))
    return TaperedCylinder(
        positive("radius_start_m", spec["radius_start_m"]),
        positive("radius_end_m", spec["radius_end_m"]),
        positive("length_m", spec["length_m"]),
    )
