"""Demonstrations -> segmented states -> state models -> an editable fsm tree (paper 003 Sec. III).

`segment_folder` reads a folder of demonstrations of one task, segments them
(`skills.learning.segmentation`), fits each state's models (`skills.learning.state_models`) and
writes, through the task's `FsmRecipe` (which skill plays each state kind, what comes before and
after the fsm, the tree parameters), the tree YAML with comments naming each state's frame,
variables of interest and models, and the model files into the task's models folder. Everything
is written to temporary files first and moved into place only once the tree validates; on any
error nothing is left changed.
"""

from __future__ import annotations

import os
import tempfile
import textwrap
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from skills.fsm_recipe import FsmRecipe
from skills.learning.demonstration import Demonstration, load_demonstrations
from skills.learning.io import save_model
from skills.learning.segmentation import DemoData, Segmentation, SegmentationParams, segment
from skills.learning.state_models import StateModels, fit_state_models
from skills.tasks import Task, get_task

AXES = "xyz"


class SegmentError(ValueError):
    """The demonstrations cannot be turned into a tree; the message says what and how to fix it."""


@dataclass
class SegmentResult:
    """What `segment_folder` produced: the task, the segmentation, the state models, the state
    names, the tree text and the model files (store name -> model)."""

    task: Task
    recipe: FsmRecipe
    demos: list[Demonstration]
    names: list[str]
    segmentation: Segmentation
    states: list[StateModels]
    state_names: list[str]
    tree_text: str
    models: dict[str, Any]


def _task_of(demos: list[Demonstration], folder: Path) -> tuple[Task, FsmRecipe]:
    tasks = sorted({d.meta["task"] for d in demos})
    if len(tasks) != 1:
        raise SegmentError(f"{folder}: demonstrations of several tasks {tasks}; segment one task at a time")
    try:
        task = get_task(tasks[0])
    except KeyError as exc:
        raise SegmentError(f"{folder}: {exc.args[0]}") from None
    if task.segmentation is None:
        raise SegmentError(f"task {task.name!r} declares no segmentation recipe (Task.segmentation)")
    return task, import_module(task.segmentation).RECIPE


def _substitute(value: Any, table: dict[str, str]) -> Any:
    if isinstance(value, str):
        for placeholder, text in table.items():
            value = value.replace(placeholder, text)
        return value
    if isinstance(value, dict):
        return {k: _substitute(v, table) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_substitute(v, table) for v in value]
    return value


def _flow(value: Any) -> str:
    """One-line YAML (flow style) of a plain value (`on` unquoted, as the tree language reads it)."""
    text = yaml.safe_dump([value], default_flow_style=True, width=10_000, sort_keys=False).strip()
    return text[1:-1].replace("'on':", "on:")


def _comment(text: str, pad: str) -> list[str]:
    """`text` as comment lines of at most 110 characters, indented by `pad`."""
    return [f"{pad}# {line}" for line in textwrap.wrap(text, 108 - len(pad))]


def _state_names(states: list[StateModels], recipe: FsmRecipe) -> list[str]:
    names: list[str] = []
    for m in states:
        base = f"reach_{m.state.frame}" if m.kind == "reach" else recipe.skills[m.kind]
        name, k = base, 2
        while name in names:
            name, k = f"{base}_{k}", k + 1
        names.append(name)
    return names


def _num(value: float, digits: int = 3) -> float:
    return float(round(float(value), digits))


def tree_text(task: Task, recipe: FsmRecipe, seg: Segmentation, states: list[StateModels],
              names: list[str], demo_names: list[str], source: str) -> str:
    """The tree YAML, with comments, that runs the segmented states as an fsm."""
    ref = seg.reference
    failure = "failed"
    lines = [f"# {line}" if line else "#" for line in recipe.header.splitlines()]
    lines += _comment(f"Source: {len(demo_names)} demonstrations in {source}; {len(states)} states found "
                      f"(segmentation points at aligned samples {seg.points}).", "")
    lines += [f"name: {recipe.tree_name}", f"scene: {recipe.scene}", "tick_hz: 100",
              f"controller: {{mode: {recipe.mode}}}"]
    if recipe.params:
        lines.append("params:")
        for key, p in recipe.params.items():
            lines += _comment(p.comment, "  ") if p.comment else []
            lines.append(f"  {key}: {_flow(p.value)}")
    lines += ["root:", "  sequence:", "    children:"]
    objects = [f for f in seg.frames if f != "base"]
    for node in recipe.prelude:
        for frame in objects:
            lines.append(f"      - {_flow(_substitute(node, {'$frame': frame}))}")
    if recipe.record is not None:
        lines.append(f"      - {_flow({'set': {'key': recipe.record[0], 'value': recipe.record[1]}})}")
    indent = "      - "
    if recipe.abort_if:
        lines += [f"{indent}monitor:", f"          abort_if: {_flow(list(recipe.abort_if))}",
                  "          child:", "            fsm:"]
        pad = " " * 14
    else:
        lines.append(f"{indent}fsm:")
        pad = " " * 10
    lines += [f"{pad}name: {recipe.tree_name}", f"{pad}initial: {names[0]}", f"{pad}states:"]
    after = [*names[1:], recipe.finale[0] if recipe.finale else "done"]
    for m, name, nxt in zip(states, names, after, strict=True):
        s = m.state
        voi = ", ".join(f"{AXES[d]} {v}" for d, v in enumerate(s.variables))
        model_name = f"{task.name}/{name}"
        files = ([f"{model_name} (coupled_ds: stable DS to the attractor "
                  f"{[_num(v) for v in m.models['ds'].attractor]} m in {s.frame}, orientation coupled)"]
                 if m.kind == "reach" else
                 [f"{model_name}_stroke (passes top -> bottom)", f"{model_name}_force (force GMR F = f(x) on "
                  f"{''.join(AXES[d] for d in s.force_axes)})", f"{model_name}_lambda (lambda GMR)"])
        a, b = s.spans[ref]
        lines += _comment(f"state {s.index + 1}: frame {s.frame}; variables of interest: {voi}; lambda mean "
                          f"{[_num(v, 2) for v in m.lambda_mean]}; models: " + "; ".join(files), pad + "  ")
        fields: dict[str, Any] = {"model": model_name, "frame": s.frame, "variables": list(s.variables),
                                  "stiffness_N_m": recipe.stiffness_N_m.get(m.kind, 1000.0)}
        if m.kind == "contact":
            fields.update(recipe.contact_fields)
        fields.update(demonstration=f"{task.name}/{demo_names[ref]}", samples=[int(a), int(b)])
        lines.append(f"{pad}  {name}:")
        lines.append(f"{pad}    do: {_flow({recipe.skills[m.kind]: fields})}")
        lines.append(f"{pad}    transitions:")
        table = {"$next": nxt, "$self": name}
        transitions = ([_substitute(dict(t), table) for t in recipe.contact_transitions]
                       if m.kind == "contact" else [])
        if m.kind == "reach":
            lines.append(f"{pad}      - {_flow({'on': 'success', 'to': nxt})}    # attractor reached")
        for t in transitions:
            lines.append(f"{pad}      - {_flow(t)}")
        if m.kind != "reach" and not any(t.get("on") == "success" and "if" not in t for t in transitions):
            lines.append(f"{pad}      - {_flow({'on': 'success', 'to': nxt})}")
        lines.append(f"{pad}      - {_flow({'on': 'failure', 'to': failure})}")
    if recipe.finale:
        fname, node = recipe.finale
        lines += [f"{pad}  {fname}:", f"{pad}    do: {_flow(dict(node))}", f"{pad}    transitions:",
                  f"{pad}      - {_flow({'on': 'success', 'to': 'done'})}",
                  f"{pad}      - {_flow({'on': 'failure', 'to': failure})}"]
    lines += [f"{pad}  done: {{final: success}}", f"{pad}  {failure}: {{final: failure}}"]
    return "\n".join(lines) + "\n"


def segment_folder(folder: str | os.PathLike, params: SegmentationParams | None = None) -> SegmentResult:
    """Segment the demonstrations in `folder` and build the tree text and models (nothing written)."""
    folder = Path(folder)
    demos = load_demonstrations(folder)
    if len(demos) < 2:
        raise SegmentError(f"{folder}: {len(demos)} demonstration(s) found; segmentation needs at least 2")
    paths = sorted(folder.rglob("*.npz"))
    names = [p.relative_to(folder).with_suffix("").as_posix() for p in paths]
    task, recipe = _task_of(demos, folder)
    for d, n in zip(demos, names, strict=True):
        if d.F is None:
            raise SegmentError(f"{folder / n}.npz: no force 'F'; segmentation compares position and force")
    data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}, n)
            for d, n in zip(demos, names, strict=True)]
    dt = float(np.median(np.concatenate([np.diff(d.t) for d in demos])))
    seg = segment(data, params)
    states = fit_state_models(data, [d.q for d in demos], seg, dt)
    for m in states:
        if m.kind not in recipe.skills:
            raise SegmentError(f"state {m.state.index + 1} is a {m.kind!r} state but task {task.name!r} "
                               f"names no skill for it (FsmRecipe.skills: {sorted(recipe.skills)})")
    state_names = _state_names(states, recipe)
    models: dict[str, Any] = {}
    for m, name in zip(states, state_names, strict=True):
        if m.kind == "reach":
            models[f"{task.name}/{name}"] = m.models["ds"]
        else:
            for part in ("stroke", "force", "lambda"):
                models[f"{task.name}/{name}_{part}"] = m.models[part]
    relative = os.path.relpath(folder)
    source = Path(folder.name if relative.startswith("..") else relative)
    text = tree_text(task, recipe, seg, states, state_names, names, source.as_posix())
    return SegmentResult(task, recipe, demos, names, seg, states, state_names, text, models)


def write_result(result: SegmentResult, out: str | os.PathLike, validate=None,
                 models_dir: str | os.PathLike | None = None) -> list[Path]:
    """Write the model files into `models_dir` (default: the task's models folder) and the tree to
    `out`, all or nothing: new files are written next to their targets first, previous files are
    kept aside until `validate(tree_path)` (raising on a problem) accepted the new tree. Returns the
    paths written."""
    out = Path(out)
    models_dir = result.task.models_dir if models_dir is None else Path(models_dir)
    if models_dir is None:
        raise SegmentError(f"task {result.task.name!r} has no models folder (Task.models_dir)")
    models_dir.mkdir(parents=True, exist_ok=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    staged: list[tuple[Path, Path]] = []  # (temporary, target)
    try:
        for name, model in result.models.items():
            target = models_dir / f"{name.split('/')[1]}.npz"
            tmp = save_model(model, target.with_name(f".{target.stem}.new.npz"))
            staged.append((tmp, target))
        fd, tmp_tree = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".yaml", dir=out.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(result.tree_text)
        staged.append((Path(tmp_tree), out))
    except BaseException:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        raise
    kept: list[tuple[Path, Path]] = []  # (backup, target)
    try:
        for tmp, target in staged[:-1]:
            if target.exists():
                backup = target.with_name(f".{target.stem}.old.npz")
                os.replace(target, backup)
                kept.append((backup, target))
            os.replace(tmp, target)
        if validate is not None:
            validate(staged[-1][0])
        os.replace(*staged[-1])
    except BaseException:
        for tmp, target in staged[:-1]:
            if not tmp.exists():
                target.unlink(missing_ok=True)
        for backup, target in kept:
            os.replace(backup, target)
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        raise
    for backup, _ in kept:
        backup.unlink(missing_ok=True)
    return [target for _, target in staged]
