"""Typed settings of the controller's parts, each validated where it is declared.

A law, a stiffness source or the controller host declares its settings as a frozen dataclass that
derives from `Settings`, with each field's default and bounds given by `number(...)` or `flag(...)`:

    @dataclass(frozen=True)
    class Config(Settings):
        stiffness_N_m: float = number(3000.0, gt=0.0, doc="translational stiffness")
        tank_enabled: bool = flag(True, doc="energy tank on")

Building one checks every field (a ValueError names the field, the value and the bound), then the
class's own `check()` for relations between fields. `from_mapping` builds one from a YAML mapping
and returns every problem found (unknown keys, wrong types, bounds) as a `Problem` with the key path,
a message and a hint, so a tree loader can point at each bad value.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar


@dataclass(frozen=True)
class Problem:
    """One bad setting: its key path in the `controller:` mapping, what is wrong, how to fix it.

    `at_key` says the key itself is wrong (unknown), not its value."""

    path: tuple[str, ...]
    message: str
    hint: str = ""
    at_key: bool = False


class SettingsError(ValueError):
    """Settings that cannot be used; `problems` lists each one."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = list(problems)
        super().__init__("; ".join(p.message + (f" (hint: {p.hint})" if p.hint else "")
                                   for p in self.problems))


def is_finite_number(value: Any) -> bool:
    """An int or float (not a bool) that is finite as a float: NaN, +-inf and integers too large for
    a float (10**400) are not."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


@dataclass(frozen=True)
class NumberRule:
    """A real number within bounds (None: unbounded); `optional` also accepts None."""

    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    optional: bool = False

    def describe(self) -> str:
        limits = ((">", self.gt), (">=", self.ge), ("<", self.lt), ("<=", self.le))
        bounds = [f"{op} {b:g}" for op, b in limits if b is not None]
        return "a number" + (" " + " and ".join(bounds) if bounds else "")

    def check(self, value: Any) -> str | None:
        """None if `value` is allowed, else what it must be."""
        if value is None and self.optional:
            return None
        ok = is_finite_number(value)
        if ok:
            ok = ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
                  and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))
        if ok:
            return None
        return f"must be {self.describe()}" + (" or null" if self.optional else "")


@dataclass(frozen=True)
class FlagRule:
    """true or false."""

    def check(self, value: Any) -> str | None:
        return None if isinstance(value, bool) else "must be true or false"


@dataclass(frozen=True)
class NameRule:
    """A name (string); which names are valid is checked by the owner's `check()`."""

    def check(self, value: Any) -> str | None:
        return None if isinstance(value, str) else "must be a name"


def number(default: float | None, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None, optional: bool = False, doc: str = "") -> Any:
    """A numeric setting with its default and bounds (`optional`: None is allowed too)."""
    rule = NumberRule(gt, ge, lt, le, optional)
    return field(default=default, metadata={"rule": rule, "doc": doc})


def flag(default: bool, *, doc: str = "") -> Any:
    """A boolean setting."""
    return field(default=default, metadata={"rule": FlagRule(), "doc": doc})


def name(default: str, *, doc: str = "") -> Any:
    """A setting that names a registered thing (a mode, a law)."""
    return field(default=default, metadata={"rule": NameRule(), "doc": doc})


def did_you_mean(word: str, options: Iterable[str]) -> str:
    """A hint naming the closest option, or listing them all."""
    options = sorted(options)
    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else "expected one of: " + ", ".join(options)


def _short(value: Any) -> str:
    """A value as a message quotes it, at most 60 characters."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f"an integer of {len(str(abs(value))) if value.bit_length() < 10000 else 'many'} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _dotted(prefix: str, path: tuple[str, ...]) -> str:
    return ".".join((prefix, *path)) if prefix else ".".join(path)


class Settings:
    """Base of a settings dataclass: fields declared with `number`/`flag`/`name`, checked on creation."""

    PREFIX: ClassVar[str] = ""
    """How errors of a directly built instance name its fields (`controller` for the host)."""

    def __post_init__(self) -> None:
        problems = self.problems((), self.PREFIX)
        if problems:
            raise SettingsError(problems)

    @classmethod
    def settings_fields(cls) -> dict[str, dataclasses.Field]:
        """The fields a mapping may set (those declared with a rule)."""
        return {f.name: f for f in dataclasses.fields(cls) if "rule" in f.metadata}

    def problems(self, path: tuple[str, ...] = (), prefix: str = "") -> list[Problem]:
        """Every field that breaks its rule, then `check()`; messages name `prefix.path.field`."""
        values = {key: getattr(self, key) for key in self.settings_fields()}
        found = check_values(type(self), values, path, prefix)[1]
        if not found:
            found = [Problem((*path, key), message.replace("{name}", _dotted(prefix, (*path, key))), hint)
                     for key, message, hint in self.check()]
        return found

    def check(self) -> list[tuple[str, str, str]]:
        """Relations between fields: (field, message, hint) for each one broken; "{name}" in the
        message stands for the field's dotted name. Override."""
        return []

    @classmethod
    def parse(cls, mapping: Mapping[str, Any], path: tuple[str, ...] = (),
              prefix: str = "controller") -> tuple[Settings, list[Problem]]:
        """Build from a YAML mapping at key path `path`: (settings, problems). With problems, the
        settings are built from the good values only (the defaults where a value is bad)."""
        fields = cls.settings_fields()
        problems = [Problem((*path, str(key)), f"unknown setting '{_dotted(prefix, (*path, str(key)))}'",
                            did_you_mean(str(key), fields), at_key=True)
                    for key in mapping if key not in fields]
        good, found = check_values(cls, mapping, path, prefix)
        settings, broken = build(cls, good, path, prefix)
        return settings, problems + found + broken


def check_values(cls: type[Settings], mapping: Mapping[str, Any], path: tuple[str, ...],
                 prefix: str) -> tuple[dict[str, Any], list[Problem]]:
    """The values of `mapping` for `cls`'s fields that keep their rules, and a problem for each other."""
    good, problems = {}, []
    for key, f in cls.settings_fields().items():
        if key not in mapping:
            continue
        wrong = f.metadata["rule"].check(mapping[key])
        if wrong:
            message = f"{_dotted(prefix, (*path, key))} {wrong}, got {_short(mapping[key])}"
            problems.append(Problem((*path, key), message, default_hint(f)))
        else:
            good[key] = mapping[key]
    return good, problems


def build(cls: type[Settings], values: dict[str, Any], path: tuple[str, ...],
          prefix: str) -> tuple[Settings, list[Problem]]:
    """`cls(**values)`; if a relation between fields (`check()`) is broken, the defaults and the
    problems located at `path`."""
    try:
        return cls(**values), []
    except SettingsError:
        draft = cls.__new__(cls)  # the same values, unchecked, to locate what check() rejects
        for f in dataclasses.fields(cls):
            if f.name in values:
                value = values[f.name]
            else:
                value = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
            object.__setattr__(draft, f.name, value)
        return cls(), draft.problems(path, prefix)


def default_hint(f: dataclasses.Field) -> str:
    """The hint for a bad value: the field's default."""
    if f.default is None:
        return f"remove `{f.name}` to keep the default"
    if f.default is dataclasses.MISSING:
        return ""
    return f"e.g. {f.name}: {f.default} (the default)"


@dataclass(frozen=True)
class NoSettings(Settings):
    """A part without settings."""
