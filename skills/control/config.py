"""The controller's settings: the tree YAML's `controller:` mapping, nested per law and per source.

    controller:
      mode: aic                     # a registered mode (skills.control.modes); `--mode` overrides it
      law: joint                    # the law of aic / hic / lic / fixed: cartesian (default) or joint
      damping_ratio: 2.0            # overrides the reference's damping ratio (default: the reference's)
      acceleration_max_m_s2: 20.0   # bound on the reference acceleration estimated between references
      torque_rate_limit_Nm_s: null  # default: the robot model's limit (Panda: 1000 N m/s)
      smoothing: {bandwidth_rad_s: 20.0, acceleration_max_m_s2: 5.0, stiffness_time_s: 0.05}
      hic: {stiffness_N_m: 3000.0, stiffness_rot_Nm_rad: 100.0}     # a stiffness source's settings
      lic: {stiffness_N_m: 150.0}
      joint: {stiffness_max_Nm_rad: 1500.0}                          # a law's settings

Every key is optional (`mode` defaults to cartesian; a tree must name it). The settings of each law
and stiffness source are its own `Config` dataclass (`skills/control/laws/*.py`,
`skills/control/stiffness_sources.py`), validated there; a section may be given for any registered
law or source, also one the mode does not use. `check_controller_mapping` reports every bad setting
with its key path, so the tree loader can point at each one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import skills.control.laws  # noqa: F401 (registers the built-in laws)
import skills.control.modes  # noqa: F401 (registers the built-in modes)
import skills.control.stiffness_sources  # noqa: F401 (registers the built-in stiffness sources)
from skills.control.limits import MAX_ACCELERATION_M_S2, MAX_FREQUENCY_RAD_S, ROBOT_LIMITS
from skills.control.modes import DEFAULT_MODE
from skills.control.registry import (
    controller_mode,
    law_class,
    law_names,
    mode_names,
    source_class,
    source_names,
)
from skills.control.settings import (
    Problem,
    Settings,
    SettingsError,
    build,
    check_values,
    did_you_mean,
    name,
    number,
)


@dataclass(frozen=True)
class SmoothingConfig(Settings):
    """`controller.smoothing`: the reference smoother (`skills.control.safety.ReferenceSmoother`)."""

    bandwidth_rad_s: float = number(20.0, gt=0.0, le=MAX_FREQUENCY_RAD_S, doc="pose filter bandwidth")
    acceleration_max_m_s2: float = number(5.0, gt=0.0, le=MAX_ACCELERATION_M_S2,
                                          doc="linear acceleration bound (angular: 4x, rad/s^2)")
    stiffness_time_s: float = number(0.05, ge=0.001, le=10.0,
                                     doc="time constant of stiffness and wrench changes (>= 1 control step)")


def section_class(key: str) -> type[Settings] | None:
    """The settings class of the `controller.KEY` mapping (None if nothing is called `key`)."""
    if key == "smoothing":
        return SmoothingConfig
    if key in law_names():
        return law_class(key).Config
    if key in source_names():
        return source_class(key).Config
    return None


def stiffness_laws() -> list[str]:
    """Laws that apply a mode's stiffness: the values `controller.law` may take."""
    return [n for n in law_names() if law_class(n).applies_stiffness]


@dataclass(frozen=True)
class ControllerConfig(Settings):
    """The controller host's settings and the settings of the laws and sources given (module doc)."""

    PREFIX = "controller"

    mode: str = name(DEFAULT_MODE, doc="a registered controller mode")
    law: str = name("cartesian", doc="the law of the modes that leave it open (aic, hic, lic, fixed)")
    damping_ratio: float | None = number(None, ge=ROBOT_LIMITS.damping_ratio_min,
                                         le=ROBOT_LIMITS.damping_ratio_max, optional=True,
                                         doc="None: the reference's damping_ratio; a number overrides it")
    acceleration_max_m_s2: float = number(
        20.0, gt=0.0, le=MAX_ACCELERATION_M_S2,
        doc="bound on the reference acceleration estimated from consecutive references")
    torque_rate_limit_Nm_s: float | None = number(
        None, gt=0.0, le=ROBOT_LIMITS.torque_rate_limit_Nm_s, optional=True,
        doc="None: the robot model's torque-rate limit; a tree may lower it, never raise it")
    smoothing: SmoothingConfig = field(default_factory=SmoothingConfig)
    sections: Mapping[str, Settings] = field(default_factory=dict)
    """Settings of laws and stiffness sources by name (their defaults for those not given)."""

    def check(self) -> list[tuple[str, str, str]]:
        if self.mode not in mode_names():
            return [("mode", f"unknown controller mode '{self.mode}'", did_you_mean(self.mode, mode_names()))]
        mode = controller_mode(self.mode)
        if mode.source not in source_names() or (mode.law is not None and mode.law not in law_names()):
            return [("mode", f"controller mode '{self.mode}' needs stiffness source '{mode.source}' and law "
                     f"'{mode.law or self.law}', which are not both registered",
                     "register the law and the source along with the mode")]
        laws = stiffness_laws()
        if self.law not in laws:
            return [("law", f"{{name}} must be one of {', '.join(laws)}, got {self.law!r}",
                     did_you_mean(self.law, laws))]
        for key, settings in self.sections.items():
            expected = section_class(key)
            if key == "smoothing" or expected is None or not isinstance(settings, expected):
                return [("sections", f"{{name}}[{key!r}] is not the settings of a law or stiffness source "
                         f"called {key!r}", "")]
        return []

    @property
    def mode_law(self) -> str:
        """The law the mode runs: the mode's own, or `law` for the modes that leave it open."""
        return controller_mode(self.mode).law or self.law

    @property
    def mode_source(self) -> str:
        """The stiffness source of the mode."""
        return controller_mode(self.mode).source

    def section(self, key: str) -> Settings:
        """The settings of law or source `key` (its defaults if none were given)."""
        if key in self.sections:
            return self.sections[key]
        cls = section_class(key)
        if cls is None:
            raise ValueError(f"no law or stiffness source is called {key!r}")
        return cls()

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None) -> ControllerConfig:
        """Build from a `controller:` mapping; a SettingsError (ValueError) lists every problem."""
        config, problems = _parse(mapping or {}, require_mode=False)
        if problems:
            raise SettingsError(problems)
        return config


def check_controller_mapping(mapping: Mapping[str, Any], require_mode: bool = True) -> list[Problem]:
    """Every problem of a tree's `controller:` mapping, each with its key path, message and hint."""
    return _parse(mapping, require_mode)[1]


def _parse(mapping: Mapping[str, Any], require_mode: bool) -> tuple[ControllerConfig, list[Problem]]:
    host_fields = ControllerConfig.settings_fields()
    problems: list[Problem] = []
    if require_mode and "mode" not in mapping:
        problems.append(Problem((), "controller settings need `mode:`", "e.g. controller: {mode: cartesian}"))
    nested: dict[str, Settings] = {}
    for key, value in mapping.items():
        if key in host_fields:
            continue
        key = str(key)
        settings_class = section_class(key)
        if settings_class is None:
            problems.append(Problem((key,), f"unknown controller setting '{key}'", _unknown_hint(key),
                                    at_key=True))
        elif not isinstance(value, Mapping):
            example = next(iter(settings_class.settings_fields()), "NAME")
            problems.append(Problem((key,), f"controller.{key} must be a mapping of settings, got {value!r}",
                                    f"e.g. {key}: {{{example}: ...}}"))
        else:
            settings, found = settings_class.parse(value, (key,))
            problems += found
            nested[key] = settings
    host, found = check_values(ControllerConfig, mapping, (), "controller")
    problems += found
    smoothing = nested.pop("smoothing", SmoothingConfig())
    values = {**host, "smoothing": smoothing, "sections": nested}
    config, found = build(ControllerConfig, values, (), "controller")
    return config, problems + found


def _unknown_hint(key: str) -> str:
    """Point a flat or misspelt key at the section it belongs to (hic_stiffness_N_m -> hic: {...})."""
    sections = ["smoothing", *law_names(), *source_names()]
    for section in sections:
        if key.startswith(section + "_"):
            rest, fields = key[len(section) + 1:], section_class(section).settings_fields()
            if rest in fields:
                return f"settings of {section} go in its own mapping: {section}: {{{rest}: ...}}"
            close = did_you_mean(rest, fields)
            if close.startswith("did you mean"):
                return f"settings of {section} go in its own mapping: {close[:-1]} in {section}: {{...}}?"
    owners = [s for s in sections if key in section_class(s).settings_fields()]
    if owners:
        return f"{key} is a setting of {', '.join(owners)}: e.g. {owners[0]}: {{{key}: ...}}"
    return did_you_mean(key, [*ControllerConfig.settings_fields(), *sections])
