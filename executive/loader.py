"""Loading a tree file: top-level fields, includes, per-object parameter files, and whole-tree checks.

`load_tree(path, object_name)` returns a `TreeDoc` or raises one `ValidationError` listing every
problem found (YAML syntax, unknown types/fields/parameters, wrong types and ranges, strategies that
a decision names but nobody defines, missing includes/object files, duplicate names, blackboard keys
that are read but never written).
"""

from __future__ import annotations

import gc
import os
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executive.blackboard import Ref
from executive.blackboard import plain_copy as _plain
from executive.errors import Location, Problem, Problems, ValidationError, did_you_mean, shorten
from executive.language import NodeSpec, TreeParser
from executive.parameters import is_number as _is_number
from executive.parameters import show as _show
from executive.source import SourceMap, load_yaml_file, report_unknown_keys
from executive.subtrees import Subtree, instantiate, parse_subtrees

MAX_TICK_HZ = 1000.0
"""The tree ticks at most once per control step (the controller runs at 1 kHz)."""

TOP_LEVEL_FIELDS = {
    "name": "tree name (defaults to the file name)",
    "description": "free text",
    "scene": "simulation scene preset (`hybridtree nodes` lists them)",
    "tick_hz": "tree tick rate in Hz on the run clock (default 100)",
    "max_time_s": "run time limit in s of simulated time (default 60)",
    "controller": "controller settings: {mode: NAME, ...}; `--mode` overrides the mode",
    "inputs": "blackboard keys provided from outside the tree (e.g. by perception or by a test)",
    "blackboard": "initial blackboard values",
    "params": "tree parameters with defaults; object files override them; read as params.NAME",
    "subtrees": "named subtrees with declared arguments, used as nodes: `use: {tree: NAME, args: {...}}`",
    "root": "the root node",
}
OBJECT_FIELDS = {
    "description": "free text",
    "kind": "the kind of object the scene places (default: the file's name); the file names the variant",
    "params": "overrides of the tree's params",
    "blackboard": "initial blackboard values for this object (e.g. its class and size)",
    "strategy_order": "per strategy_selector name, a ranked list that replaces its decision",
}


@dataclass
class TreeDoc:
    """A loaded, validated tree file (and object file, if any)."""

    file: str
    name: str
    root: NodeSpec
    scene: str | None = None
    tick_hz: float = 100.0
    max_time_s: float = 60.0
    controller: dict[str, Any] = field(default_factory=dict)
    inputs: list[str] = field(default_factory=list)
    blackboard: dict[str, Any] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)
    object_name: str | None = None
    object_overrides: bool = False
    """The object file sets params, blackboard values or a strategy order (it changes the run)."""
    """The run's object: the object file's name (a variant, e.g. carrot_long)."""
    object_kind: str | None = None
    """What the scene places for it (the object file's `kind:`, default its name, e.g. carrot)."""
    object_kind_loc: Location | None = field(default=None, repr=False)
    strategy_order: dict[str, list[str]] = field(default_factory=dict)
    mode_location: Location | None = None
    """Where the tree's `controller.mode` is written (None: no mode given)."""
    max_strategy_attempts: int | None = None
    """Run option: every strategy_selector tries at most this many ranked strategies (None: all);
    1 turns the fallback off (a controller comparison compares one strategy across modes)."""

    def nodes(self) -> list[NodeSpec]:
        return list(self.root.walk())

    @property
    def scene_object(self) -> str | None:
        """The object the scene places (`object_kind`, else `object_name`)."""
        return self.object_kind or self.object_name


def controller_modes() -> tuple[str, ...]:
    """The registered controller modes (skills.control.modes), built-ins first."""
    from skills.control.modes import mode_names

    return tuple(mode_names())


def scene_names() -> tuple[str, ...]:
    """Known simulation scenes (sim.session.scene_names())."""
    from sim.session import scene_names as names

    return tuple(names())


def scene_run_objects(scene: str) -> tuple[str, ...] | None:
    """The objects (`--object NAME`) scene `scene` can place (sim.session.scene_run_objects), or None
    if it places none. A scene preset that cannot be read raises ValueError saying why."""
    from sim.session import scene_run_objects as names

    return names(scene)


def stored_models() -> list[str]:
    """The model store's models, as skills load them ("cutting/saw_position", ...)."""
    from skills.model_store import model_store

    return model_store().names()


def object_file(tree_file: str, object_name: str) -> str:
    """`--object NAME` -> objects/NAME.yaml next to the tree (a path ending in .yaml is used as given)."""
    if object_name.endswith((".yaml", ".yml")):
        return object_name
    return os.path.join(os.path.dirname(tree_file), "objects", f"{object_name}.yaml")


class _Loader:
    mode_location: Location | None = None

    def __init__(self, problems: Problems) -> None:
        self.problems = problems
        self.stack: list[str] = []
        self.extra_inputs: list[str] = []
        self.extra_blackboard: dict[str, Any] = {}
        self.extra_params: dict[str, Any] = {}
        self.sources: dict[str, Location] = {}
        """Where each initial blackboard value and parameter (dotted key, `params.NAME`) was set."""
        self.subtrees: dict[str, dict[str, Subtree]] = {}
        """The subtrees each tree file defines, by file."""
        self.uses: list[tuple[str, str]] = []
        """The subtrees (file, name) being instantiated, outermost first (for cycles)."""

    def parser(self) -> TreeParser:
        return TreeParser(self.problems, resolve_include=self.include, stored_models=stored_models,
                          resolve_use=self.use)

    def define_subtrees(self, data: SourceMap, path: str) -> None:
        if "subtrees" in data:
            self.subtrees[path] = parse_subtrees(data["subtrees"], data.where("subtrees"), self.problems)

    def use(self, fields: dict, loc: Location, name: str) -> NodeSpec | None:
        """An instance of the subtree `fields["tree"]` defined in the file of `loc`."""
        tree = fields["tree"]
        tree_loc = fields.where("tree") if isinstance(fields, SourceMap) and "tree" in fields else loc
        defined = self.subtrees.get(loc.file, {})
        if tree not in defined:
            self.problems.add(tree_loc, f"no subtree named '{tree}' in this file",
                              did_you_mean(tree, defined) if defined
                              else "define it under `subtrees:` at the top of the file")
            return None
        key = (loc.file, tree)
        if key in self.uses:
            chain = " -> ".join([n for _, n in self.uses[self.uses.index(key):]] + [tree])
            self.problems.add(tree_loc, f"subtree cycle: {chain}",
                              "a subtree cannot use itself, directly or not")
            return None
        args_loc = fields.where("args") if isinstance(fields, SourceMap) and "args" in fields else loc
        subtree = defined[tree]
        instance = instantiate(subtree, fields.get("args"), args_loc, loc, self.problems)
        if instance is None:
            return None
        self.uses.append(key)
        try:
            node = self.parser().child(instance, getattr(instance, "loc", subtree.root_loc))
        finally:
            self.uses.pop()
        if name:
            node.name = name
            node.explicit_name = True
        return node

    def include(self, file: str, loc: Location, name: str) -> NodeSpec | None:
        path = os.path.normpath(os.path.join(os.path.dirname(loc.file), file))
        if path in self.stack:
            chain = " -> ".join([*self.stack, path])
            self.problems.add(loc, f"include cycle: {chain}", "a file cannot include itself, directly or not")
            return None
        before = len(self.problems.items)
        data = load_yaml_file(path, self.problems, loc)
        if data is None:
            if len(self.problems.items) == before:
                self.problems.add(loc, f"included file {shorten(path)} is empty",
                                  "an included file holds a node, or a tree with `root:`")
            return None
        self.stack.append(path)
        try:
            if isinstance(data, dict) and "root" in data:
                header = self.header(data, path)
                self.define_subtrees(data, path)
                self.extra_inputs += header.get("inputs", [])
                for key, value in header.get("blackboard", {}).items():
                    self.extra_blackboard.setdefault(key, value)
                for key, value in header.get("params", {}).items():
                    self.extra_params.setdefault(key, value)
                node = self.parser().node(data["root"], data.where("root"))
            else:
                node = self.parser().node(data, Location(path))
        finally:
            self.stack.pop()
        if node is not None and name:
            node.name = name
            node.explicit_name = True
        return node

    def header(self, data: SourceMap, path: str) -> dict[str, Any]:
        """Check the top-level fields of a tree file; returns the plain values."""
        out: dict[str, Any] = {}
        report_unknown_keys(data, TOP_LEVEL_FIELDS, data.loc, self.problems, what="top-level field")
        for key in ("name", "description", "scene"):
            if key in data and not isinstance(data[key], str):
                self.problems.add(data.where(key), f"'{key}' must be text, got {_show(data[key])}")
            elif key in data:
                out[key] = data[key]
        for key, low in (("tick_hz", 0.0), ("max_time_s", 0.0)):
            if key in data:
                value = data[key]
                if not _is_number(value) or value <= low:
                    self.problems.add(
                        data.where(key),
                        f"'{key}' must be a positive number, got {_show(value)}",
                        "e.g. tick_hz: 100" if key == "tick_hz" else "e.g. max_time_s: 30",
                    )
                elif key == "tick_hz" and value > MAX_TICK_HZ:
                    self.problems.add(
                        data.where(key),
                        f"tick_hz = {value} exceeds the {MAX_TICK_HZ:g} Hz control rate",
                        "the tree ticks at most once per control step",
                    )
                else:
                    out[key] = float(value)
        tick_hz, max_time_s = out.get("tick_hz", 100.0), out.get("max_time_s", 60.0)
        if ("tick_hz" in out or "max_time_s" in out) and tick_hz * max_time_s < 1.0:
            key = "tick_hz" if "tick_hz" in out else "max_time_s"
            self.problems.add(
                data.where(key),
                f"tick_hz = {tick_hz:g} Hz does not tick even once in max_time_s = {max_time_s:g} s",
                f"tick_hz must be at least 1 / max_time_s = {1.0 / max_time_s:g} Hz",
            )
        if "inputs" in data:
            inputs = data["inputs"]
            if not isinstance(inputs, list) or not all(
                isinstance(k, str) and re.match(r"^\w+$", k) for k in inputs
            ):
                self.problems.add(
                    data.where("inputs"),
                    f"'inputs' must be a list of key names, got {_show(inputs)}",
                    "e.g. inputs: [target]",
                )
            else:
                out["inputs"] = list(inputs)
        for key in ("blackboard", "params", "controller"):
            if key in data:
                if not isinstance(data[key], dict):
                    self.problems.add(data.where(key), f"'{key}' must be a mapping, got {_show(data[key])}")
                else:
                    out[key] = _plain(data[key])
                    if key != "controller":  # the first file to set a value wins, as for the values
                        prefix = "params." if key == "params" else ""
                        for name in data[key]:
                            _note_source(self.sources, prefix + str(name), data[key], name)
        if "controller" in out:
            self.check_controller(data["controller"])
            if isinstance(data["controller"], SourceMap) and "mode" in data["controller"]:
                self.mode_location = data["controller"].where("mode")
        if "scene" in out:
            known = scene_names()
            if out["scene"] not in known:
                self.problems.add(
                    data.where("scene"), f"unknown scene '{out['scene']}'", did_you_mean(out["scene"], known)
                )
            else:
                self.check_scene(out["scene"], data.where("scene"))
        return out

    def check_scene(self, scene: str, where: Location) -> None:
        """The scene preset's file is plausible (`sim.scene.scene_problems`), each problem at its value."""
        from sim.scene import scene_problems

        path, found = scene_problems(scene)
        for key_path, message in found:
            self.problems.add(located_in_file(str(path), key_path), f"scene '{scene}': {message} "
                              f"(the tree's scene at {where})", "fix the scene preset")

    def check_controller(self, controller: SourceMap) -> None:
        """Check the `controller:` mapping with skills.control's own settings classes; each problem is
        reported at its own key or value (nested mappings included)."""
        from skills.control.config import check_controller_mapping

        for problem in check_controller_mapping(_plain(controller)):
            self.problems.add(_setting_location(controller, problem.path, problem.at_key), problem.message,
                              problem.hint)


def _setting_location(controller: SourceMap, path: tuple[str, ...], at_key: bool) -> Location:
    """Where the setting at key path `path` (("hic", "stiffness_N_m")) is written; `at_key`: its key."""
    if not path:
        return controller.loc
    node = controller
    for key in path[:-1]:
        child = node.get(key)
        if not isinstance(child, SourceMap):
            return node.where(key)
        node = child
    return node.where_key(path[-1]) if at_key else node.where(path[-1])


@contextmanager
def _without_cycle_collection() -> Iterator[None]:
    """Python's cycle collector paused: loading makes tens of thousands of objects that all stay
    alive, and the collector would traverse them again and again (up to half of the loading time)
    without finding garbage; whatever cycles loading leaves are collected once it runs again.

    That first pass after `gc.enable` (4-6 ms of a 2000-node load) is kept: moving the new objects
    to the oldest generation without it (`gc.freeze` then `gc.unfreeze`) would leave the cycles
    that loading makes (parsers referring to each other, `ast.literal_eval`'s closures) to a full
    collection, which a loop of loads never starts, so they would pile up."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def load_tree(path: str | os.PathLike, object_name: str | None = None) -> TreeDoc:
    """Load and validate a tree file (and `objects/<object_name>.yaml`); raises ValidationError."""
    with _without_cycle_collection():
        return _load_tree(str(path), object_name)


def _load_tree(path: str, object_name: str | None) -> TreeDoc:
    problems = Problems()
    loader = _Loader(problems)
    data = load_yaml_file(path, problems)
    if data is None:
        problems.raise_if_any()
        problems.add(Location(path), "the file is empty", "a tree file needs at least `root:`")
        problems.raise_if_any()
    if not isinstance(data, SourceMap):
        problems.add(
            Location(path),
            f"a tree file is a mapping with `root:` and settings, got {_show(data)}",
            "start with `name: ...` and `root:`",
        )
        problems.raise_if_any()
    header = loader.header(data, path)
    loader.define_subtrees(data, path)
    loader.stack.append(os.path.normpath(path))
    if "root" not in data:
        problems.add(data.loc, "the tree has no `root:` node", "add `root:` with the top node")
        root = NodeSpec("invalid", "root", data.loc, valid=False)
    else:
        root = loader.parser().child(data["root"], data.where("root"))
    name = header.get("name") or Path(path).stem
    doc = TreeDoc(
        file=path,
        name=name,
        root=root,
        scene=header.get("scene"),
        tick_hz=header.get("tick_hz", 100.0),
        max_time_s=header.get("max_time_s", 60.0),
        controller=header.get("controller", {}),
        inputs=header.get("inputs", []) + loader.extra_inputs,
        blackboard={**loader.extra_blackboard, **header.get("blackboard", {})},
        params={**loader.extra_params, **header.get("params", {})},
    )
    if object_name is not None:
        _merge_object(doc, object_name, data, problems, loader.sources)
        _check_object_kind(doc, object_name, problems)
    nodes = _assign_paths(root)  # one walk of the tree for the paths and all the checks
    _check_keys(doc, nodes, problems)
    _check_numbers(doc, nodes, problems, loader.sources)
    _check_skill_values(doc, nodes, problems)
    doc.mode_location = loader.mode_location
    if "mode" in doc.controller and not problems:
        for problem in mode_problems(doc):
            problems.add(problem.loc, problem.message, problem.hint)
    problems.raise_if_any()
    return doc


def mode_problems(doc: TreeDoc, mode: str | None = None, option: str = "") -> list[Problem]:
    """What the law of controller mode `mode` (default: the tree's) needs from the tree's skills and
    does not get (`ControlLaw.requires` against `Skill.reference_fields`), located at the tree's
    `controller.mode`; `option` names where an overriding mode came from (e.g. "--mode")."""
    from skills.control.config import ControllerConfig
    from skills.control.registry import law_class, mode_names

    mode = mode or doc.controller.get("mode")
    if mode not in mode_names():
        return []
    try:
        law = ControllerConfig.from_mapping({**doc.controller, "mode": mode}).mode_law
    except ValueError:
        return []
    provided = {f for node in doc.root.walk() if node.skill is not None for f in node.skill.reference_fields}
    loc = doc.mode_location or Location(doc.file)
    where = f" (from {option})" if option else ""
    return [Problem(loc, f"controller mode '{mode}'{where} runs law '{law}', which needs skills that give "
                    f"{field} in their references, and no skill of this tree does",
                    f"use a skill that gives {field} (e.g. scalpel_cut) or choose another mode")
            for field in law_class(law).requires if field not in provided]


def _note_source(
    sources: dict[str, Location], name: str, mapping: SourceMap, key: Any, override: bool = False
) -> None:
    """Remember where the value of dotted key `name` (`mapping[key]`) and its nested fields were set;
    `override` replaces an earlier source of the key and its fields, else the first source is kept."""
    if override:
        for other in [k for k in sources if k == name or k.startswith(name + ".")]:
            del sources[other]
    sources.setdefault(name, mapping.where(key))
    value = mapping[key]
    if isinstance(value, SourceMap):
        for sub in value:
            _note_source(sources, f"{name}.{sub}", value, sub, override)


def _merge_object(
    doc: TreeDoc, object_name: str, tree_data: SourceMap, problems: Problems, sources: dict[str, Location]
) -> None:
    file = object_file(doc.file, object_name)
    if "\0" not in file and not os.path.lexists(file):
        folder = os.path.dirname(file)
        known = (
            sorted(Path(f).stem for f in os.listdir(folder) if f.endswith(".yaml"))
            if os.path.isdir(folder)
            else []
        )
        problems.add(
            Location(doc.file, 1, 1),
            f"object file not found for --object {object_name}: {file}",
            did_you_mean(object_name, known) if known else f"create {file} (it may be empty)",
        )
        return
    before = len(problems.items)
    data = load_yaml_file(file, problems)
    if data is None and len(problems.items) > before:
        return
    doc.object_name = Path(file).stem
    if data is None:  # an empty object file: the object exists and changes nothing
        return
    if not isinstance(data, SourceMap):
        problems.add(
            Location(file),
            f"an object file is a mapping (params, blackboard, strategy_order), got {_show(data)}",
        )
        return
    report_unknown_keys(data, OBJECT_FIELDS, data.loc, problems, what="object-file field")
    doc.object_overrides = any(key in data for key in ("params", "blackboard", "strategy_order"))
    if "kind" in data:
        kind = data["kind"]
        if isinstance(kind, str) and re.match(r"^[\w\-]+$", kind):
            doc.object_kind = kind
            doc.object_kind_loc = data.where("kind")
        else:
            problems.add(data.where("kind"), f"'kind' must be the name of an object kind, got {_show(kind)}",
                         "e.g. kind: carrot")
    params = data.get("params", {})
    if isinstance(params, SourceMap):
        for key, value in params.items():
            if key not in doc.params:
                problems.add(
                    params.where_key(key),
                    f"object parameter '{key}' is not declared in the tree's params",
                    did_you_mean(key, doc.params)
                    if doc.params
                    else "declare it with a default under `params:` in the tree",
                )
            else:
                doc.params[key] = _plain(value)
                _note_source(sources, f"params.{key}", params, key, override=True)
    elif "params" in data:
        problems.add(data.where("params"), "'params' must be a mapping")
    blackboard = data.get("blackboard", {})
    if isinstance(blackboard, dict):
        doc.blackboard.update(_plain(blackboard))
        for key in blackboard if isinstance(blackboard, SourceMap) else ():
            _note_source(sources, str(key), blackboard, key, override=True)
    else:
        problems.add(data.where("blackboard"), "'blackboard' must be a mapping")
    order = data.get("strategy_order", SourceMap())
    if "strategy_order" not in data:
        return
    if not isinstance(order, SourceMap):
        problems.add(data.where("strategy_order"), "'strategy_order' must map selector names to ranked lists")
        return
    selectors: dict[str, list[NodeSpec]] = {}
    for node in doc.root.walk():
        if node.type == "strategy_selector":
            selectors.setdefault(node.name, []).append(node)
    unparsed = _unparsed_texts(doc.nodes())
    for selector_name, ranked in order.items():
        where = order.where(selector_name)
        if selector_name not in selectors and selector_name in unparsed:
            continue  # perhaps the name of a node that could not be parsed (reported there)
        if selector_name not in selectors:
            problems.add(
                order.where_key(selector_name),
                f"no strategy_selector named '{selector_name}'",
                did_you_mean(selector_name, selectors) if selectors else "the tree has no strategy_selector",
            )
            continue
        if len(selectors[selector_name]) > 1:
            lines = ", ".join(str(n.loc.line) for n in selectors[selector_name])
            problems.add(
                order.where_key(selector_name),
                f"{len(selectors[selector_name])} strategy_selectors are named '{selector_name}' "
                f"(tree lines {lines}), so the order is ambiguous",
                "give each strategy_selector its own `name:` in the tree",
            )
            continue
        ranked = [ranked] if isinstance(ranked, str) else ranked
        if "strategies" not in selectors[selector_name][0].values:
            continue  # a selector whose strategies had problems (reported there)
        defined = selectors[selector_name][0].values["strategies"]
        if not isinstance(ranked, list) or not ranked or not all(isinstance(s, str) for s in ranked):
            problems.add(where, f"strategy order must be a list of strategy names, got {_show(ranked)}")
            continue
        for i, strategy in enumerate(ranked):
            at = ranked.where(i) if hasattr(ranked, "where") else where
            if strategy not in defined:
                problems.add(at, f"strategy '{strategy}' is not defined in selector '{selector_name}'",
                             did_you_mean(strategy, defined))
            elif strategy in ranked[:i]:
                problems.add(at, f"strategy '{strategy}' is ranked twice for selector '{selector_name}'",
                             "list each strategy once")
        doc.strategy_order[selector_name] = list(ranked)


def _check_object_kind(doc: TreeDoc, object_name: str, problems: Problems) -> None:
    """The scene can place the run's object (the object file's `kind:`, else its name)."""
    if not (doc.scene and doc.object_name and doc.scene in scene_names()):
        return
    try:
        known = scene_run_objects(doc.scene)
    except ValueError as exc:
        problems.add(Location(doc.file), f"scene '{doc.scene}' cannot be read: {exc}",
                     "fix the scene preset, or choose another scene")
        return
    if known is None:
        if not doc.object_overrides:  # the object would change nothing: the run could not be about it
            problems.add(
                Location(doc.file),
                f"--object {object_name}: scene '{doc.scene}' places no object and the object file sets "
                "no params, blackboard values or strategy order",
                "leave out --object for this tree, or use a tree whose scene places objects",
            )
        return
    if doc.scene_object not in known:
        if doc.object_kind is not None:
            problems.add(doc.object_kind_loc or Location(object_file(doc.file, object_name)),
                         f"scene '{doc.scene}' cannot place objects of kind '{doc.object_kind}'",
                         did_you_mean(doc.object_kind, known))
            return
        problems.add(
            Location(object_file(doc.file, object_name)),
            f"scene '{doc.scene}' cannot place object '{doc.object_name}': the object file's name is "
            "taken as the kind of object to place, and the scene knows no such kind",
            f"objects of scene {doc.scene}: {', '.join(known)}; for a variant under a new name, "
            "add `kind: KIND` to the object file",
        )


def _unparsed_texts(nodes: list[NodeSpec]) -> set[str]:
    """Every text in the YAML of the nodes that could not be parsed (keys they may write or names)."""
    return {text for node in nodes for text in node.unparsed_texts}


def _assign_paths(root: NodeSpec) -> list[NodeSpec]:
    """Each node's path (`sequence/selector/approach`); returns the nodes in the order of
    `TreeDoc.nodes` (parents before their children, in order)."""
    root.path = root.name
    nodes = []
    stack = [root]
    while stack:
        node = stack.pop()
        nodes.append(node)
        children = node.children
        if children:
            prefix = node.path + "/"
            for child in children:
                child.path = prefix + child.name
            stack.extend(reversed(children))
    return nodes


def _check_numbers(doc: TreeDoc, nodes: list[NodeSpec], problems: Problems,
                   sources: dict[str, Location]) -> None:
    """Keys that must hold numbers and whose value is known before the run (params, initial blackboard).

    A wrong value is reported where it was set (the tree's or object file's line), naming where it
    is read; without a known source, at each place it is read."""
    from executive.blackboard import Blackboard

    known = Blackboard({**doc.blackboard, "params": doc.params})
    numbers: dict[str, bool | None] = {}
    """Per key read as a number: None if its value is not known before the run, else whether it is one."""
    uses: dict[str, list[Location]] = {}
    bounded: dict[tuple[str, Any], list[Location]] = {}
    checked: dict[tuple[str, str], list[Location]] = {}
    for node in nodes:
        for read in node.number_reads:  # (key, location[, the parameter whose bounds it keeps])
            key = read[0]
            number = numbers.get(key, numbers)
            if number is numbers:  # not seen yet
                number = numbers[key] = _is_number(known.get(key)) if known.exists(key) else None
            if number is None:
                continue
            if not number:
                uses.setdefault(key, []).append(read[1])
            elif len(read) > 2 and read[2] is not None:
                bounded.setdefault((key, read[2]), []).append(read[1])
        for key, loc, param in node.checked_reads:
            wrong = param.check(known.get(key)) if known.exists(key) else None
            if wrong:
                checked.setdefault((key, wrong), []).append(loc)
    for (key, param), locs in bounded.items():
        _check_bounds(key, known.get(key), locs, param, problems, sources)
    for (key, wrong), locs in checked.items():
        problems.add(sources.get(key, locs[0]), f"'{key}': {wrong} (it is read at {_places(locs)})",
                     f"fix the value of '{key}'")
    for key, locs in uses.items():
        value = known.get(key)
        if key in sources:
            problems.add(
                sources[key],
                f"'{key}' must be a number, got {_show(value)} (it is read as a number at {_places(locs)})",
                "write a plain number",
            )
            continue
        source = "tree/object params" if key.startswith("params.") else "initial blackboard"
        for loc in locs:
            problems.add(
                loc,
                f"'{key}' must be a number here, but the {source} give {_show(value)}",
                "set it to a number in the tree's params/blackboard or the object file",
            )


def _check_bounds(
    key: str, value: Any, locs: list[Location], param: Any, problems: Problems, sources: dict[str, Location]
) -> None:
    """A known value read for a bounded number parameter keeps the parameter's bounds; reported where
    the value is set (tree or object file), naming where it is read."""
    unit = f" {param.unit}" if param.unit else ""
    if param.min is not None and value < param.min:
        bound = f"below the minimum {param.min:g}{unit}"
    elif param.max is not None and value > param.max:
        bound = f"above the maximum {param.max:g}{unit}"
    else:
        return
    problems.add(
        sources.get(key, locs[0]),
        f"'{key}' = {_show(value)}{unit} is {bound} of parameter '{param.name}' that reads it at "
        f"{_places(locs)}",
        f"set it within [{'-inf' if param.min is None else f'{param.min:g}'}, "
        f"{'inf' if param.max is None else f'{param.max:g}'}]{unit}",
    )


def _places(locs: list[Location]) -> str:
    """`cutting.yaml lines 40, 52 and 64`: short text for a few locations, by file."""
    by_file: dict[str, list[str]] = {}
    for loc in locs:
        lines = by_file.setdefault(os.path.basename(loc.file), [])
        if str(loc.line) not in lines:
            lines.append(str(loc.line))
    parts = []
    for file, lines in by_file.items():
        numbers = lines[0] if len(lines) == 1 else ", ".join(lines[:-1]) + " and " + lines[-1]
        parts.append(f"{file} line{'s' if len(lines) > 1 else ''} {numbers}")
    return "; ".join(parts)


def _record_fields(
    doc: TreeDoc, nodes: list[NodeSpec], unparsed: set[str]
) -> dict[str, tuple[set[str], set[str]]]:
    """Blackboard keys whose first-level fields are known before the run, with their fields and the
    types of the nodes that write them: every node writing the whole key declares its record's fields
    (`Skill.record_fields`), and the key is neither an input nor an initial value. Writes of a field
    (`set: {key: target.note}`) add that field; other keys are not checked. `nodes`: the tree's
    nodes, `unparsed`: their `_unparsed_texts`."""
    records: dict[str, tuple[set[str], set[str]]] = {}
    unknown = set(doc.inputs) | set(doc.blackboard) | unparsed
    for node in nodes:
        for key in node.writes:
            head, _, rest = key.partition(".")
            fields, writers = records.setdefault(head, (set(), set()))
            if rest:
                fields.add(rest.split(".")[0])
            elif key in node.record_fields:
                fields.update(node.record_fields[key])
                writers.add(node.type)
            else:
                unknown.add(head)
    return {head: record for head, record in records.items() if record[1] and head not in unknown}


def _check_skill_values(doc: TreeDoc, nodes: list[NodeSpec], problems: Problems) -> None:
    """Each skill's own checks of its parameter values (`Skill.check`: files, known classes, ...)."""
    for node in nodes:
        if node.skill is None or not node.valid:
            continue
        known = {k: v for k, v in node.values.items() if not isinstance(v, Ref)}
        for problem in node.skill.check(known, doc.params, doc.scene):
            where = node.param_locs.get(problem.param, node.loc)
            if problem.file:
                problems.add(
                    located_in_file(problem.file, problem.key_path),
                    f"{problem.message} (read by parameter '{problem.param}' of '{node.type}' at {where})",
                    problem.hint,
                )
                continue
            problems.add(
                where,
                f"parameter '{problem.param}' of '{node.type}': {problem.message}",
                problem.hint,
            )


def located_in_file(file: str, key_path: tuple[Any, ...]) -> Location:
    """Where the value at `key_path` is written in YAML file `file` (read with the located reader);
    the deepest key found, or the file's start."""
    data = load_yaml_file(file, Problems())
    loc = getattr(data, "loc", Location(file))
    for key in key_path:
        if isinstance(data, SourceMap) and key in data:
            loc = data.where(key)
            data = data[key]
        elif isinstance(data, list) and isinstance(key, int) and 0 <= key < len(data):
            loc = data.where(key)
            data = data[key]
        else:
            break
    return loc


def _check_keys(doc: TreeDoc, nodes: list[NodeSpec], problems: Problems) -> None:
    """Every blackboard key read somewhere must be written by a node, set initially, or be an input;
    a field of a record whose fields are declared must be one of them."""
    written = set(doc.inputs) | set(doc.blackboard) | {"params"}
    unparsed = _unparsed_texts(nodes)
    for node in nodes:
        if node.writes:
            written.update(key.split(".")[0] for key in node.writes)
    records = _record_fields(doc, nodes, unparsed)
    found: dict[str, tuple[str, str] | None] = {}
    """The problem of each key read so far (the same wherever it is read), or None."""
    for node in nodes:
        for key, loc in node.reads:
            problem = found.get(key, found)
            if problem is found:  # not seen yet
                problem = found[key] = _read_problem(key, doc, written, unparsed, records)
            if problem is not None:
                problems.add(loc, *problem)


def _read_problem(key: str, doc: TreeDoc, written: set[str], unparsed: set[str],
                  records: dict[str, tuple[set[str], set[str]]]) -> tuple[str, str] | None:
    """(message, hint) of a read of blackboard key `key` that no writer, record or parameter gives
    (`_check_keys`), or None."""
    head, _, rest = key.partition(".")
    if head in records and rest and rest.split(".")[0] not in records[head][0]:
        fields, writers = records[head]
        name = rest.split(".")[0]
        return (f"blackboard key '{key}' is read here, but the record '{head}' written by "
                f"{' and '.join(sorted(writers))} has no field '{name}'", did_you_mean(name, fields))
    if head == "params":
        param = rest.split(".")[0]
        if param not in doc.params:
            return (f"'{key}' reads tree parameter '{param}', which is not declared",
                    did_you_mean(param, doc.params) if doc.params else "declare it under `params:`")
        return None
    if head not in written and head not in unparsed:
        close = did_you_mean(head, written - {"params"})
        hint = (
            close
            if close.startswith("did you mean")
            else (
                "written keys: " + ", ".join(sorted(written - {"params"})) if len(written) > 1 else ""
            )
        )
        hint = (
            hint + "; or " if hint else ""
        ) + f"list '{head}' under `inputs:` if it comes from outside"
        return f"blackboard key '{key}' is read here but no node writes it", hint
    return None

__all__ = ["TreeDoc", "ValidationError", "load_tree", "object_file"]
