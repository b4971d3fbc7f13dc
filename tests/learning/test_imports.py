"""skills.learning imports only the standard library, numpy, scipy, numba (optional compiler of two inner
loops, with numpy fallbacks) and itself."""

import ast
import sys
from pathlib import Path

import skills.learning

ALLOWED = {"numpy", "scipy", "numba", "__future__"}


def test_learning_imports_nothing_else_of_the_project():
    root = Path(skills.learning.__file__).parent
    bad = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            for name in names:
                top = name.split(".")[0]
                ok = (top in ALLOWED or top in sys.stdlib_module_names
                      or name == "skills.learning" or name.startswith("skills.learning."))
                if not ok:
                    bad.append(f"{path.name}: {name}")
    assert bad == []
