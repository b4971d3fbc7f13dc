"""Cutting materials: toughness (with skin and core layers), friction, density and shape per vegetable.

Values and their reasoning live in `materials.yaml` next to this module; `load_materials()` reads
and validates them, `material(name)` returns one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache, lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sim.tasks.cutting.shapes import Section, Shape, shape_from_spec

MATERIALS_PATH = Path(__file__).with_name("materials.yaml")


@dataclass(frozen=True)
class Skin:
    """An outer layer of higher toughness, `thickness_m` deep below the surface."""

    toughness_J_m2: float
    thickness_m: float


@dataclass(frozen=True)
class Core:
    """An inner region of different toughness: normalised section radius below `radius_fraction`."""

    toughness_J_m2: float
    radius_fraction: float


@dataclass(frozen=True)
class Material:
    """Mechanical parameters of one vegetable for the cutting model."""

    name: str
    toughness_J_m2: float
    friction_coefficient: float
    face_pressure_Pa: float
    lateral_stiffness_N_m3: float
    density_kg_m3: float
    shape: Shape
    skin: Skin | None = None
    core: Core | None = None
    slice_ratio_max: float | None = None
    """Cap on the effective slice/push ratio xi for this tissue (None: the model's numerical cap).
    Fibrous, lignified tissue is not severed by the edge sliding along it: the fibres must be
    crushed through, so a slicing or sawing motion lowers the press force far less than in soft,
    brittle flesh."""

    def toughness_at(self, section: Section, y_m: np.ndarray, z_m: np.ndarray) -> np.ndarray:
        """Toughness G_c (J/m^2) at points (y, z) of a cross-section (arrays of equal shape).

        The normalised radius rho = |((y / half_width), (z - z_center) / half_height)| decides the
        core; the depth below the surface along the ray from the section centre decides the skin.
        """
        y = np.asarray(y_m, dtype=float)
        dz = np.asarray(z_m, dtype=float) - section.z_center_m
        g = np.full(np.broadcast(y, dz).shape, self.toughness_J_m2)
        rho = np.hypot(y / section.half_width_m, dz / section.half_height_m)
        if self.core is not None:
            g = np.where(rho < self.core.radius_fraction, self.core.toughness_J_m2, g)
        if self.skin is not None:
            dist = np.hypot(y, dz)
            ray_m = np.where(rho > 1e-9, dist / np.maximum(rho, 1e-9),
                             min(section.half_width_m, section.half_height_m))
            depth = (1.0 - rho) * ray_m
            g = np.where(depth < self.skin.thickness_m, self.skin.toughness_J_m2, g)
        return g

    def with_changes(self, **changes: Any) -> Material:
        """A copy with some fields replaced (material variants, e.g. a tougher skin)."""
        return replace(self, **changes)


def _number(spec: dict, key: str, where: str, *, minimum: float = 0.0, strict: bool = True) -> float:
    if key not in spec:
        raise ValueError(f"{where}: missing '{key}'")
    value = spec[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where}.{key}: expected a number, got {value!r}")
    if (strict and not value > minimum) or (not strict and value < minimum):
        bound = ">" if strict else ">="
        raise ValueError(f"{where}.{key}: must be {bound} {minimum}, got {value!r}")
    return float(value)


def material_from_spec(name: str, spec: dict[str, Any], where: str = "") -> Material:
    """Build and validate one material from its YAML mapping."""
    where = where or name
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected a mapping of material parameters, got {type(spec).__name__}")
    known = {
        "toughness_J_m2", "friction_coefficient", "face_pressure_Pa", "lateral_stiffness_N_m3",
        "density_kg_m3", "shape", "skin", "core", "slice_ratio_max",
    }
    unknown = set(spec) - known
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)}; known keys are {sorted(known)}")
    skin = core = None
    if spec.get("skin") is not None:
        s = spec["skin"]
        if not isinstance(s, dict):
            raise ValueError(f"{where}.skin: expected a mapping with toughness_J_m2 and thickness_m")
        skin = Skin(_number(s, "toughness_J_m2", f"{where}.skin"), _number(s, "thickness_m", f"{where}.skin"))
    if spec.get("core") is not None:
        c = spec["core"]
        if not isinstance(c, dict):
            raise ValueError(f"{where}.core: expected a mapping with toughness_J_m2 and radius_fraction")
        frac = _number(c, "radius_fraction", f"{where}.core")
        if frac >= 1.0:
            raise ValueError(f"{where}.core.radius_fraction: must be in (0, 1), got {frac}")
        core = Core(_number(c, "toughness_J_m2", f"{where}.core"), frac)
    if "shape" not in spec:
        raise ValueError(f"{where}: missing 'shape'")
    return Material(
        name=name,
        toughness_J_m2=_number(spec, "toughness_J_m2", where),
        friction_coefficient=_number(spec, "friction_coefficient", where, strict=False),
        face_pressure_Pa=_number(spec, "face_pressure_Pa", where, strict=False),
        lateral_stiffness_N_m3=_number(spec, "lateral_stiffness_N_m3", where),
        density_kg_m3=_number(spec, "density_kg_m3", where),
        shape=shape_from_spec(spec["shape"], f"{where}.shape"),
        skin=skin,
        core=core,
        slice_ratio_max=(_number(spec, "slice_ratio_max", where, strict=False)
                         if spec.get("slice_ratio_max") is not None else None),
    )


def load_materials(path: str | Path | None = None) -> dict[str, Material]:
    """Read all materials from a YAML file (default: the packaged `materials.yaml`)."""
    path = Path(path) if path is not None else MATERIALS_PATH
    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{path.name}: expected a mapping of material name -> parameters")
    return {name: material_from_spec(name, spec, f"{path.name}:{name}") for name, spec in data.items()}


@lru_cache(maxsize=1)
def _default_materials() -> dict[str, Material]:
    return load_materials()


def material_names() -> tuple[str, ...]:
    return tuple(_default_materials())


VARIANTS_PATH = Path(__file__).with_name("variants.yaml")


@lru_cache(maxsize=1)
def _variant_specs() -> dict[str, dict[str, Any]]:
    """Material variants (variants.yaml): name -> {base, changes}."""
    if not VARIANTS_PATH.exists():
        return {}
    with open(VARIANTS_PATH, encoding="utf-8") as fh:
        data = yaml.safe_load(fh) or {}
    table = _default_materials()
    for name, spec in data.items():
        ok = isinstance(spec, dict) and spec.get("base") in table and isinstance(spec.get("changes"), dict)
        if not ok:
            raise ValueError(f"{VARIANTS_PATH.name}:{name}: a variant needs 'base' (one of "
                             f"{', '.join(table)}) and a mapping 'changes'")
    return data


def variant_names() -> tuple[str, ...]:
    return tuple(_variant_specs())


def variant_base(name: str) -> str | None:
    """The base vegetable of a material variant (None if `name` is not a variant)."""
    spec = _variant_specs().get(name)
    return None if spec is None else spec["base"]


@cache
def _variant_material(name: str) -> Material:
    spec = _variant_specs()[name]
    with open(MATERIALS_PATH, encoding="utf-8") as fh:
        merged = dict(yaml.safe_load(fh)[spec["base"]])
    for key, value in spec["changes"].items():
        both_maps = isinstance(value, dict) and isinstance(merged.get(key), dict)
        merged[key] = {**merged[key], **value} if both_maps else value
    return material_from_spec(name, merged, f"{VARIANTS_PATH.name}:{name}")


def material(name: str) -> Material:
    """One packaged material by name (potato, cucumber, carrot, eggplant, or a variant of variants.yaml)."""
    table = _default_materials()
    if name in table:
        return table[name]
    if name in _variant_specs():
        return _variant_material(name)
    known = ", ".join((*table, *_variant_specs()))
    raise ValueError(f"unknown cutting material {name!r}; known materials: {known}")
