"""The task-oriented decision tree (TO-DT) of a strategy selector: features in, ranked strategies out.

YAML forms (nested freely):
    [saw, chop]                                     a leaf: strategies in rank order (or one name)
    {on: KEY, cases: {VALUE: NODE, ...}, default: NODE}     categorical test on a blackboard feature
    {on: KEY, threshold: X, below: NODE, above: NODE, default: NODE}
                                                    numeric test: value < X goes `below`, else `above`
`default` is taken when the feature is missing (or, for cases, matches no case); without a default a
missing feature yields no strategy, and the selector fails saying why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from executive.blackboard import Ref, resolve
from executive.errors import Location, Problems
from executive.parameters import is_number as _is_number
from executive.parameters import show as _show
from executive.source import SourceMap, location_of, report_unknown_keys
from skills.params import is_key


def parse_key(value: Any, loc: Location, problems: Problems, what: str = "key") -> str | None:
    """A blackboard key name (None, reported, otherwise)."""
    if not is_key(value):
        problems.add(loc, f"{what} must be a blackboard key such as 'target.width_m', got {_show(value)}",
                     "keys are names separated by dots")
        return None
    return value


def parse_number(value: Any, loc: Location, problems: Problems, what: str) -> float | Ref | None:
    """A number, or a blackboard reference string (None, reported, otherwise)."""
    if _is_number(value):
        return float(value)
    if is_key(value):
        return Ref(value)
    problems.add(loc, f"{what} must be a number or a blackboard key, got {_show(value)}",
                 "e.g. 60 or params.force_limit_N")
    return None

@dataclass
class Ranking:
    """A leaf of the decision tree: strategy names, best first."""

    strategies: list[str]
    loc: Location
    name_locs: list[Location] = field(default_factory=list)


@dataclass
class CategoricalTest:
    key: str
    cases: dict[Any, Any]
    default: Any
    loc: Location


@dataclass
class NumericTest:
    key: str
    threshold: float | Ref
    below: Any
    above: Any
    default: Any
    loc: Location


DecisionNode = Ranking | CategoricalTest | NumericTest


def parse_decision(data: Any, loc: Location, problems: Problems) -> DecisionNode | None:
    """Parse one decision node (recursively); problems are collected, None on error."""
    loc = location_of(data, loc)
    if isinstance(data, str):
        return Ranking([data], loc, [loc])
    if isinstance(data, list):
        names, locs = [], []
        for i, item in enumerate(data):
            item_loc = data.where(i) if hasattr(data, "where") else loc
            if not isinstance(item, str):
                problems.add(
                    item_loc,
                    f"a ranked strategy list holds strategy names, got {_show(item)}",
                    "write e.g. [fast, careful]",
                )
                return None
            if item in names:
                problems.add(item_loc, f"strategy '{item}' is ranked twice", "list each strategy once")
            names.append(item)
            locs.append(item_loc)
        if not names:
            problems.add(loc, "empty strategy ranking", "list at least one strategy")
            return None
        return Ranking(names, loc, locs)
    if not isinstance(data, dict):
        problems.add(
            loc,
            f"a decision is a strategy list or a test mapping, got {_show(data)}",
            "write [fast, careful] or {on: target.class, cases: {...}}",
        )
        return None
    allowed = ("on", "cases", "default", "threshold", "below", "above")
    report_unknown_keys(data, allowed, loc, problems, context=" in a decision test")
    if "on" not in data:
        problems.add(
            loc,
            "a decision test needs 'on: KEY' naming the blackboard feature it tests",
            "e.g. on: target.class",
        )
        return None
    where = data.where if isinstance(data, SourceMap) else (lambda _k: loc)
    key = parse_key(data["on"], where("on"), problems, "'on'")
    default = parse_decision(data["default"], where("default"), problems) if "default" in data else None
    if "cases" in data:
        if "threshold" in data or "below" in data or "above" in data:
            problems.add(
                loc,
                "a decision test uses either cases (categorical) or threshold/below/above (numeric)",
                "split it into two nested tests",
            )
        cases_data = data["cases"]
        if not isinstance(cases_data, dict) or not cases_data:
            problems.add(
                where("cases"),
                f"cases must map feature values to decisions, got {_show(cases_data)}",
                "e.g. cases: {small: [fast, careful], large: careful}",
            )
            return None
        cases = {
            value: parse_decision(
                sub, cases_data.where(value) if isinstance(cases_data, SourceMap) else loc, problems
            )
            for value, sub in cases_data.items()
        }
        if key is None or any(v is None for v in cases.values()):
            return None
        return CategoricalTest(key, cases, default, loc)
    if "threshold" in data:
        threshold = parse_number(data["threshold"], where("threshold"), problems, "threshold")
        branches = {}
        for side in ("below", "above"):
            if side not in data:
                problems.add(
                    loc,
                    f"a numeric decision test needs '{side}'",
                    "give both below (value < threshold) and above",
                )
                branches[side] = None
            else:
                branches[side] = parse_decision(data[side], where(side), problems)
        if key is None or threshold is None or None in branches.values():
            return None
        return NumericTest(key, threshold, branches["below"], branches["above"], default, loc)
    problems.add(
        loc,
        "a decision test needs 'cases' (categorical) or 'threshold' with below/above (numeric)",
        "e.g. {on: target.width_m, threshold: 0.04, below: fast, above: careful}",
    )
    return None


def rankings(node: DecisionNode | None) -> list[Ranking]:
    """Every leaf of the decision tree (to check the strategies they name exist)."""
    if node is None:
        return []
    if isinstance(node, Ranking):
        return [node]
    if isinstance(node, CategoricalTest):
        return [r for sub in (*node.cases.values(), node.default) for r in rankings(sub)]
    return [r for sub in (node.below, node.above, node.default) for r in rankings(sub)]


def feature_reads(node: DecisionNode | None) -> list[tuple[str, Location]]:
    """Blackboard keys the decision tree reads (for the writer check)."""
    if node is None or isinstance(node, Ranking):
        return []
    reads = [(node.key, node.loc)]
    if isinstance(node, NumericTest) and isinstance(node.threshold, Ref):
        reads.append((node.threshold.key, node.loc))
    subs = node.cases.values() if isinstance(node, CategoricalTest) else (node.below, node.above)
    return reads + [r for sub in (*subs, node.default) for r in feature_reads(sub)]


def decide(node: DecisionNode | None, blackboard: Any) -> tuple[list[str], list[str]]:
    """Walk the tree on the blackboard's features: (ranked strategies, reasons for each step)."""
    reasons: list[str] = []
    while node is not None and not isinstance(node, Ranking):
        value = blackboard.get(node.key)
        if isinstance(node, CategoricalTest):
            hashable = not isinstance(value, dict | list)
            if hashable and value in node.cases:
                reasons.append(f"{node.key} = {value!r}: case {value!r}")
                node = node.cases[value]
            else:
                what = "missing" if value is None else f"{value!r} matches no case"
                reasons.append(f"{node.key} {what}: " + ("default" if node.default else "no default"))
                node = node.default
        else:
            threshold = resolve(node.threshold, blackboard)
            if not _is_number(value) or not _is_number(threshold):
                reasons.append(
                    f"{node.key} = {value!r} is not a number (threshold {threshold!r}): "
                    + ("default" if node.default else "no default")
                )
                node = node.default
            elif value < threshold:
                reasons.append(f"{node.key} = {value:g} < {threshold:g}: below")
                node = node.below
            else:
                reasons.append(f"{node.key} = {value:g} >= {threshold:g}: above")
                node = node.above
    if node is None:
        return [], reasons
    return list(node.strategies), reasons
