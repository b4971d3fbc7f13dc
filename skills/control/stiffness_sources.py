"""Where a mode's stiffness comes from, separate from the law that applies it.

A source turns each `ImpedanceReference` into the 6x6 Cartesian stiffness the controller smooths
and hands to its law, and says how its level relates to the profile's peak (Eq. 22 normalisation of
the joint law, see `skills.control.stiffness_mapping`). Built-in sources and their settings
(`controller: {NAME: {...}}`):

reference  the reference's own (learned, varying) stiffness, checked symmetric positive semi-definite
           (modes cartesian, joint_vs, aic, position); no settings.
hic        constant high stiffness: `hic: {stiffness_N_m: 3000.0, stiffness_rot_Nm_rad: 100.0}`.
lic        constant low stiffness: `lic: {stiffness_N_m: 300.0, stiffness_rot_Nm_rad: 10.0}`.
fixed      a configured constant: `fixed: {stiffness_N_m: 1000.0, stiffness_rot_Nm_rad: 50.0}`.
constant   paper 002's constant baseline: `constant: {stiffness_N_m: 500.0}` translational, the
           reference's rotational stiffness.
kmax       paper 002's k_max baseline: `kmax: {stiffness_N_m: 5000.0}` (the `qp` law's default
           k_max), the reference's rotational stiffness.

A constant stiffness is its own peak. A new source is a `StiffnessSource` subclass and one
`register_source` line.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from skills.control.kernels import same_values, symmetric_eigen, symmetrised_smallest_eigenvalue
from skills.control.limits import ROBOT_LIMITS as _LIMITS
from skills.control.reference import ImpedanceReference
from skills.control.registry import register_source
from skills.control.settings import NoSettings, Settings, number


def block_stiffness(K_t: np.ndarray, K_r: np.ndarray) -> np.ndarray:
    """The 6x6 stiffness diag(K_t, K_r) (translation N/m, rotation N m/rad)."""
    K = np.zeros((6, 6))
    K[:3, :3] = K_t
    K[3:, 3:] = K_r
    return K


def _eigenvalues(K: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues of the symmetric 3x3 K (compiled: numpy's call costs 10x more here)."""
    w = np.empty(3)
    symmetric_eigen(np.ascontiguousarray(K, dtype=float), w, np.empty((3, 3)))
    return w


def _check_spd(name: str, K: np.ndarray) -> np.ndarray:
    """K's symmetric part, checked finite 3x3 and positive semi-definite (one compiled call)."""
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got shape {K.shape}")
    out = np.empty((3, 3))
    smallest = symmetrised_smallest_eigenvalue(K, out)
    if not math.isfinite(smallest):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got shape {K.shape}")
    if smallest < 0.0:
        raise ValueError(f"{name} must be symmetric positive semi-definite")
    return out


class StiffnessSource(ABC):
    """Gives the stiffness for each reference; `Config` holds its settings."""

    name: ClassVar[str]
    Config: ClassVar[type[Settings]] = NoSettings

    def __init__(self, config: Settings) -> None:
        self.config = config

    @abstractmethod
    def stiffness(self, ref: ImpedanceReference) -> np.ndarray:
        """The 6x6 stiffness to hold `ref` with (ValueError if the reference's is unusable)."""

    @abstractmethod
    def peak_ratio(self, ref: ImpedanceReference, K: np.ndarray) -> float | None:
        """Current / peak translational stiffness level (None: the profile's peak is unknown)."""


class ReferenceStiffness(StiffnessSource):
    """The reference's stiffness, as the skill sends it (checked once per distinct value)."""

    name = "reference"

    def __init__(self, config: Settings) -> None:
        super().__init__(config)
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._last_rotational: tuple[np.ndarray, np.ndarray] | None = None
        """The last rotational block checked, and its checked value (a cut's profile changes only the
        translational block at every tick)."""
        self._level: tuple[np.ndarray, float] | None = None
        """The last stiffness whose level (largest translational eigenvalue) was computed, and it."""

    def stiffness(self, ref: ImpedanceReference) -> np.ndarray:
        K_t = np.asarray(ref.stiffness_translational_N_m, dtype=float)
        K_r = np.asarray(ref.stiffness_rotational_Nm_rad, dtype=float)
        last = self._last
        if last is not None and same_values(K_t, last[0]) and same_values(K_r, last[1]):
            return last[2]  # skills resend the same stiffness every tick: checked once
        translational = _check_spd("stiffness_translational_N_m", K_t)
        rotational = self._last_rotational
        if rotational is None or not same_values(K_r, rotational[0]):
            rotational = self._last_rotational = (K_r.copy(), _check_spd("stiffness_rotational_Nm_rad", K_r))
        K = block_stiffness(translational, rotational[1])
        self._last = (K_t.copy(), K_r.copy(), K)
        return K

    def peak_ratio(self, ref: ImpedanceReference, K: np.ndarray) -> float | None:
        if ref.stiffness_peak_N_m is None:
            return None
        peak = float(ref.stiffness_peak_N_m)
        if not (math.isfinite(peak) and peak > 0):
            raise ValueError(f"reference stiffness_peak_N_m must be positive, got {ref.stiffness_peak_N_m}")
        level = self._level
        if level is None or level[0] is not K:  # the same stiffness array as last time: its level
            level = self._level = (K, float(_eigenvalues(K[:3, :3])[-1]))
        return min(1.0, level[1] / peak)


@dataclass(frozen=True)
class ConstantStiffnessConfig(Settings):
    """A constant isotropic stiffness (the defaults are the fixed baseline's)."""

    stiffness_N_m: float = number(1000.0, gt=0.0, le=_LIMITS.stiffness_max_N_m,
                                  doc="translational stiffness (N/m)")
    stiffness_rot_Nm_rad: float = number(50.0, gt=0.0, le=_LIMITS.stiffness_rot_max_Nm_rad,
                                         doc="rotational stiffness (N m/rad)")


class ConstantStiffness(StiffnessSource):
    """A constant stiffness in place of the reference's (its own peak)."""

    name = "fixed"
    Config = ConstantStiffnessConfig

    def stiffness(self, ref: ImpedanceReference) -> np.ndarray:
        c, eye = self.config, np.eye(3)
        return block_stiffness(eye * c.stiffness_N_m, eye * c.stiffness_rot_Nm_rad)

    def peak_ratio(self, ref: ImpedanceReference, K: np.ndarray) -> float | None:
        return 1.0


class HighStiffness(ConstantStiffness):
    """Constant high impedance (HIC baseline)."""

    name = "hic"

    @dataclass(frozen=True)
    class Config(ConstantStiffnessConfig):
        stiffness_N_m: float = number(3000.0, gt=0.0, le=_LIMITS.stiffness_max_N_m,
                                      doc="translational stiffness (N/m)")
        stiffness_rot_Nm_rad: float = number(100.0, gt=0.0, le=_LIMITS.stiffness_rot_max_Nm_rad,
                                             doc="rotational stiffness (N m/rad)")


class LowStiffness(ConstantStiffness):
    """Constant low impedance (LIC baseline)."""

    name = "lic"

    @dataclass(frozen=True)
    class Config(ConstantStiffnessConfig):
        stiffness_N_m: float = number(300.0, gt=0.0, le=_LIMITS.stiffness_max_N_m,
                                      doc="translational stiffness (N/m)")
        stiffness_rot_Nm_rad: float = number(10.0, gt=0.0, le=_LIMITS.stiffness_rot_max_Nm_rad,
                                             doc="rotational stiffness (N m/rad)")


@dataclass(frozen=True)
class TranslationalConstantConfig(Settings):
    """A constant isotropic translational stiffness (paper 002's constant k = 500 N/m)."""

    stiffness_N_m: float = number(500.0, gt=0.0, le=_LIMITS.stiffness_max_N_m,
                                  doc="translational stiffness (N/m)")


class TranslationalConstant(ReferenceStiffness):
    """A constant translational stiffness; the rotational stiffness stays the reference's."""

    name = "constant"
    Config = TranslationalConstantConfig

    def stiffness(self, ref: ImpedanceReference) -> np.ndarray:
        K = super().stiffness(ref).copy()
        K[:3, :3] = np.eye(3) * self.config.stiffness_N_m
        return K

    def peak_ratio(self, ref: ImpedanceReference, K: np.ndarray) -> float | None:
        return 1.0


class MaximumStiffness(TranslationalConstant):
    """Paper 002's k_max baseline: the largest stiffness the QP may choose, all the time."""

    name = "kmax"

    @dataclass(frozen=True)
    class Config(TranslationalConstantConfig):
        stiffness_N_m: float = number(5000.0, gt=0.0, le=_LIMITS.stiffness_max_N_m,
                                      doc="translational stiffness (N/m)")


register_source(ReferenceStiffness)
register_source(HighStiffness)
register_source(LowStiffness)
register_source(ConstantStiffness)
register_source(TranslationalConstant)
register_source(MaximumStiffness)
