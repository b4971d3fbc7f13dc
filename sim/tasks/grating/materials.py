"""Grating materials of the vegetables (`materials.yaml`, which gives every value's source)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields
from pathlib import Path

import yaml

_FILE = Path(__file__).resolve().parent / "materials.yaml"


@dataclass(frozen=True)
class GratingMaterial:
    """A vegetable's flesh as the grating contact model sees it (see materials.yaml)."""

    name: str
    youngs_modulus_Pa: float
    poisson_ratio: float
    bite_force_N: float
    break_force_N: float
    shortening_per_pass_m: float
    blade_kinetic_coefficient: float
    blade_catch_coefficient: float
    plate_friction_coefficient: float
    density_kg_m3: float

    def __post_init__(self) -> None:
        if not 0.0 < self.bite_force_N < self.break_force_N:
            raise ValueError(f"material {self.name!r}: need 0 < bite_force_N < break_force_N")
        if self.blade_catch_coefficient < self.blade_kinetic_coefficient:
            raise ValueError(f"material {self.name!r}: blade_catch_coefficient must be >= the kinetic one")

    @property
    def band_middle_N(self) -> float:
        """The band's middle force (geometric mean of bite and break force)."""
        return math.sqrt(self.bite_force_N * self.break_force_N)

    def end_stiffness_N_m(self, radius_m: float) -> float:
        """Normal stiffness of the flat end of radius `radius_m` (flat punch, Johnson 1985)."""
        return 2.0 * radius_m * self.youngs_modulus_Pa / (1.0 - self.poisson_ratio**2)


@functools.cache
def materials() -> dict[str, GratingMaterial]:
    raw = yaml.safe_load(_FILE.read_text(encoding="utf-8"))
    names = {f.name for f in fields(GratingMaterial)} - {"name"}
    out = {}
    for name, values in raw.items():
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"{_FILE.name}: {name}: unknown key(s) {unknown}; allowed: {sorted(names)}")
        out[name] = GratingMaterial(name=name, **{k: float(v) for k, v in values.items()})
    return out


def material(name: str) -> GratingMaterial:
    """The grating material called `name`; ValueError listing the known ones otherwise."""
    known = materials()
    if name not in known:
        raise ValueError(f"unknown grating material {name!r}; known: {', '.join(known)}")
    return known[name]
