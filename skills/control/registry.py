"""Registries of the controller's parts: control laws, stiffness sources and modes, by name.

A mode is a (stiffness source, law) pair. Law and source names are also the keys of their settings
in the `controller:` mapping, so the two sets of names and the host's own keys never overlap.
Built-in laws register in `skills/control/laws/__init__.py`, sources at the end of
`skills/control/stiffness_sources.py`, modes at the end of `skills/control/modes.py`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from skills.control.laws.base import ControlLaw
    from skills.control.stiffness_sources import StiffnessSource

HOST_KEYS = frozenset({"mode", "law", "damping_ratio", "acceleration_max_m_s2", "torque_rate_limit_Nm_s",
                       "smoothing"})
"""The host's keys in the `controller:` mapping (see `skills.control.config.ControllerConfig`)."""


@dataclass(frozen=True)
class ControllerMode:
    """A mode name (`controller: {mode: NAME}`): where the stiffness comes from and which law applies it.

    law None: the law named by the `controller.law` setting (the stiffness-choosing baselines).
    replays_demonstration: skills follow their recorded demonstration segment instead of their learned
    model (the replay baselines of paper 003, Table II)."""

    name: str
    source: str
    law: str | None
    doc: str = ""
    replays_demonstration: bool = False


_LAWS: dict[str, type[ControlLaw]] = {}
_SOURCES: dict[str, type[StiffnessSource]] = {}
_MODES: dict[str, ControllerMode] = {}


def _check_part_name(name: str, what: str) -> None:
    if not (isinstance(name, str) and name.isidentifier()):
        raise ValueError(f"a {what} name must be a plain identifier, got {name!r}")
    if name in HOST_KEYS or name in _LAWS or name in _SOURCES:
        raise ValueError(f"{what} name {name!r} is taken (controller settings, laws and stiffness sources "
                         "share one namespace); choose another name")


def register_law(cls: type[ControlLaw]) -> type[ControlLaw]:
    """Make law `cls` selectable by its `name` (also usable as a class decorator)."""
    if _LAWS.get(cls.name) is cls:
        return cls
    _check_part_name(cls.name, "law")
    _LAWS[cls.name] = cls
    return cls


def unregister_law(name: str) -> None:
    """Remove a registered law (tests restore the registry with it)."""
    _LAWS.pop(name, None)


def law_class(name: str) -> type[ControlLaw]:
    if name not in _LAWS:
        raise ValueError(f"unknown control law {name!r}; known laws: {', '.join(sorted(_LAWS))}")
    return _LAWS[name]


def law_names() -> list[str]:
    return sorted(_LAWS)


def register_source(cls: type[StiffnessSource]) -> type[StiffnessSource]:
    """Make stiffness source `cls` usable by modes under its `name`."""
    if _SOURCES.get(cls.name) is cls:
        return cls
    _check_part_name(cls.name, "stiffness source")
    _SOURCES[cls.name] = cls
    return cls


def unregister_source(name: str) -> None:
    _SOURCES.pop(name, None)


def source_class(name: str) -> type[StiffnessSource]:
    if name not in _SOURCES:
        raise ValueError(f"unknown stiffness source {name!r}; known sources: {', '.join(sorted(_SOURCES))}")
    return _SOURCES[name]


def source_names() -> list[str]:
    return sorted(_SOURCES)


def register_mode(mode: ControllerMode) -> ControllerMode:
    """Make `mode` selectable as `controller: {mode: NAME}` and `--mode NAME`."""
    if _MODES.get(mode.name) == mode:
        return mode
    if mode.name in _MODES:
        raise ValueError(f"controller mode {mode.name!r} is registered twice")
    _MODES[mode.name] = mode
    return mode


def unregister_mode(name: str) -> None:
    _MODES.pop(name, None)


def mode_names() -> list[str]:
    """The registered mode names, in registration order (built-ins first)."""
    return list(_MODES)


def controller_mode(name: str) -> ControllerMode:
    """The mode called `name`; ValueError listing the modes otherwise."""
    if name not in _MODES:
        raise ValueError(f"unknown controller mode {name!r}; use one of {', '.join(_MODES)}")
    return _MODES[name]
