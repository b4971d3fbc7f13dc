"""The run's blackboard: a plain key-value store that skills, conditions and the trace share.

Keys are names ("target"); dotted reads ("target.cut_point") return a field of a dict or an attribute
of an object stored at "target"; dotted writes set a field of a stored dict (making the dicts on the
way). Plain containers (dicts and lists) are stored as copies, so that a later dotted write changes
only this blackboard, never the value it came from (a tree's YAML, a skill's record, an earlier run).
Every `set` is remembered until the trace collects it, so the trace shows exactly which keys changed
on which tick.
"""

from __future__ import annotations

from typing import Any

from skills.params import KEY_PATTERN, Ref, resolve

__all__ = ["KEY_PATTERN", "Blackboard", "Ref", "plain_copy", "read_path", "resolve"]

_MISSING = object()


def plain_copy(value: Any) -> Any:
    """A copy of the containers in `value` as plain dicts and lists (also stripping the loader's
    location-keeping subclasses); other values are shared as they are."""
    if isinstance(value, dict):
        return {k: plain_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain_copy(v) for v in value]
    return value


def read_path(value: Any, fields: list[str], default: Any = None) -> Any:
    """Follow dotted `fields` into dicts (by key) or objects (by attribute)."""
    for field in fields:
        if isinstance(value, dict):
            if field not in value:
                return default
            value = value[field]
        else:
            value = getattr(value, field, _MISSING)
            if value is _MISSING:
                return default
    return value


class Blackboard:
    """Key-value store with dotted reads and a change log for the trace."""

    def __init__(self, initial: dict[str, Any] | None = None) -> None:
        self._data: dict[str, Any] = {}
        self._changed: dict[str, Any] = {}
        for key, value in (initial or {}).items():
            self.set(key, value)

    def get(self, key: str, default: Any = None) -> Any:
        """Value at `key`; dotted keys read fields ("target.cut_point"); `default` if absent."""
        if key in self._data:
            return self._data[key]
        head, _, rest = key.partition(".")
        if not rest or head not in self._data:
            return default
        return read_path(self._data[head], rest.split("."), default)

    def exists(self, key: str) -> bool:
        return self.get(key, _MISSING) is not _MISSING

    def set(self, key: str, value: Any) -> None:
        """Store `value` at `key`; a dotted key sets a field of the dict stored at its first name
        (made, with the dicts on the way, where missing). ValueError if a name on the way holds
        something other than a dict."""
        value = plain_copy(value)
        head, _, rest = key.partition(".")
        if not rest:
            self._data[key] = value
            self._changed[key] = value
            return
        path = [head, *rest.split(".")]
        container = self._data
        for depth, name in enumerate(path[:-1], start=1):
            inner = container.setdefault(name, {})
            if not isinstance(inner, dict):
                raise ValueError(f"cannot set {key}: {'.'.join(path[:depth])} holds {inner!r} "
                                 f"({type(inner).__name__}), not a mapping")
            container = inner
        container[path[-1]] = value
        self._changed[head] = self._data[head]

    def keys(self) -> list[str]:
        return list(self._data)

    def as_dict(self) -> dict[str, Any]:
        return dict(self._data)

    def take_changes(self) -> dict[str, Any]:
        """Keys set since the last call, with their current values (for the trace)."""
        changed, self._changed = self._changed, {}
        return changed

    def __contains__(self, key: str) -> bool:
        return self.exists(key)

    def __repr__(self) -> str:
        return f"Blackboard({sorted(self._data)})"
