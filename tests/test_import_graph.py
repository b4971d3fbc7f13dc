"""The import rules of DESIGN.md, checked over the project's packages by reading their imports (ast).

- skills.learning imports nothing of the project;
- skills.control imports at most skills.learning;
- skill leaves (skills.*) never import sim or mujoco;
- nothing outside sim imports mujoco;
- sim never imports executive or the skill leaves (it may read the task registry);
- nothing imports executive except executive itself (and tests);
- the executive imports no task package by name (it finds them through `skills.tasks`);
- task packages (skills/TASK, sim/tasks/TASK) do not import each other's;
- no import cycles between modules (imports at module level).

Benchmarks (`executive.bench.*`) measure against references in the same process, so, like tests,
they may import mujoco to time the bare `mj_step` baseline; every other rule applies to them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("executive", "skills", "perception", "sim")
PROJECT = set(PACKAGES)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, module: str | None = None, top_level: bool = False) -> list[tuple[str, int]]:
    """(imported name, line) of every import in `path` (only module-level statements if `top_level`)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    module = module or _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in (tree.body if top_level else ast.walk(tree)):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            found.append((target, node.lineno))
            found += [(f"{target}.{alias.name}", node.lineno) for alias in node.names]
    return found


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


SKILL_SUPPORT = ("skills.base", "skills.learning", "skills.control", "skills.tasks")


def _task_packages() -> dict[str, tuple[str, ...]]:
    """Each registered task's packages (skills side, simulation side)."""
    from skills.tasks import TASKS

    return {e.name: tuple(p for p in (e.package, e.sim_package) if p) for e in TASKS}


def _task_of(module: str) -> str | None:
    return next((task for task, packages in _task_packages().items()
                 if any(_within(module, p) for p in packages)), None)


def violations_of(module: str, imported: str) -> str | None:
    """Why `module` may not import `imported` (None if allowed)."""
    top = imported.split(".")[0]
    if top == "mujoco" and not (_within(module, "sim") or _within(module, "executive.bench")):
        return "only sim/ may import mujoco"
    if top not in PROJECT:
        return None
    if _within(imported, "executive") and not _within(module, "executive"):
        return "nothing outside executive imports executive"
    imported_task = _task_of(imported)
    if imported_task is not None and _within(module, "executive"):
        return "the executive imports no task package by name (use the registry, skills.tasks)"
    if imported_task is not None and _task_of(module) not in (None, imported_task):
        return "task packages do not import each other (move what two tasks share to a shared package)"
    if _within(module, "skills.learning") and not _within(imported, "skills.learning"):
        return "skills.learning imports nothing of the project"
    if _within(module, "skills.control") and not any(
        _within(imported, p) for p in ("skills.control", "skills.learning")
    ):
        return "skills.control imports at most skills.learning"
    if _within(module, "skills") and _within(imported, "sim"):
        return "skills never import sim"
    if _within(module, "sim"):
        if _within(imported, "executive"):
            return "sim never imports executive"
        if (
            _within(imported, "skills")
            and imported != "skills"
            and not any(_within(imported, p) for p in SKILL_SUPPORT)
        ):
            return "sim never imports skill leaves"
    return None


def _files():
    for package in PACKAGES:
        yield from sorted((ROOT / package).rglob("*.py"))


def test_project_imports_follow_the_design_rules():
    problems = []
    for path in _files():
        module = _module_name(path)
        for imported, line in _imports(path):
            why = violations_of(module, imported)
            if why:
                problems.append(f"{path.relative_to(ROOT)}:{line}: imports {imported}: {why}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("module", "imported", "allowed"),
    [
        ("skills.learning.gmr", "skills.control.reference", False),
        ("skills.learning.gmr", "skills.learning.spd", True),
        ("skills.control.law", "skills.learning.gmr", True),
        ("skills.control.law", "perception.camera", False),
        ("skills.motion.approach", "sim.session", False),
        ("skills.motion.approach", "mujoco", False),
        ("perception.detect", "mujoco", False),
        ("sim.session", "mujoco", True),
        ("sim.session", "skills.control.backend", True),
        ("sim.session", "skills.motion.approach", False),
        ("sim.session", "executive.runner", False),
        ("skills.base", "executive.loader", False),
        ("executive.cli", "sim.session", True),
        ("executive.bench.control", "mujoco", True),
        ("executive.runner", "mujoco", False),
        ("executive.compare", "skills.cutting.metrics", False),
        ("executive.compare", "skills.tasks", True),
        ("sim.scene", "skills.tasks", True),
        ("skills.motion.approach", "skills.cutting.frames", True),
        ("sim.tasks.cutting.model", "skills.cutting.profile", False),
    ],
)
def test_rule_checker_itself(module, imported, allowed):
    assert (violations_of(module, imported) is None) is allowed


def test_relative_imports_are_resolved(tmp_path):
    source = tmp_path / "model.py"
    source.write_text("from ..scene import build\nfrom . import tools\nimport mujoco\n")
    found = {name for name, _ in _imports(source, "sim.tasks.cutting.model")}
    assert {"sim.tasks.scene", "sim.tasks.scene.build", "sim.tasks.cutting", "sim.tasks.cutting.tools",
            "mujoco"} <= found
    assert violations_of("executive.cli", "mujoco") == "only sim/ may import mujoco"


def test_a_task_package_importing_another_is_refused(monkeypatch):
    from skills.tasks import TASKS, TaskEntry

    grating = TaskEntry("grating", "skills.grating", "sim.tasks.grating")
    monkeypatch.setattr("skills.tasks.TASKS", [*TASKS, grating])
    assert "do not import each other" in violations_of("skills.grating.grate", "skills.cutting.frames")
    assert "do not import each other" in violations_of("sim.tasks.grating.model", "sim.tasks.cutting.model")
    assert violations_of("skills.grating.grate", "skills.grating.model") is None


def test_no_import_cycles_between_modules():
    modules = {_module_name(p): p for p in _files()}
    graph = {m: {n for n, _ in _imports(p, top_level=True) if n in modules and n != m}
             for m, p in modules.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)
