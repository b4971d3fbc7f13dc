"""The cache of compiled code (`skills.compiled_cache`): every module with numba code is part of the
digest that names the cache folder, a change to any of them names another folder, and importing the
project points numba at it unless the user chose a folder."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from skills.compiled_cache import COMPILED_MODULES, ROOT, cache_folder, source_digest

_COMPILES = re.compile(r"^\s*(from numba\b|import numba\b)|^\s*@(kernels\.)?jit\b|=\s*jit\(", re.M)


def test_every_module_with_compiled_code_is_listed():
    found = {str(path.relative_to(ROOT)) for package in ("executive", "perception", "sim", "skills")
             for path in (ROOT / package).rglob("*.py") if _COMPILES.search(path.read_text(encoding="utf-8"))}
    assert found == set(COMPILED_MODULES)


def test_a_changed_kernel_names_another_folder(tmp_path):
    for name in COMPILED_MODULES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    assert source_digest(tmp_path) == source_digest(ROOT)
    with open(tmp_path / "skills/control/damping.py", "a", encoding="utf-8") as handle:
        handle.write("\n# changed\n")
    assert source_digest(tmp_path) != source_digest(ROOT)
    assert cache_folder(tmp_path).name != cache_folder(ROOT).name


def _cache_dir_after_import(env: dict[str, str]) -> str:
    code = "import sim, os, numba; print(os.environ.get('NUMBA_CACHE_DIR')); print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert out[0] == out[1]
    return out[0]


def test_importing_the_project_points_numba_at_the_folder(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    assert _cache_dir_after_import(env) == str(cache_folder())
    chosen = str(tmp_path / "mine")
    assert _cache_dir_after_import({**env, "NUMBA_CACHE_DIR": chosen}) == chosen
    assert Path(cache_folder()).name.startswith("numba-")
