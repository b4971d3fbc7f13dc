"""Where numba keeps the project's compiled code: a folder named by the sources it was compiled from.

numba's cache (`cache=True`) checks only the source file of the function it loads, not the files of
the compiled functions that function calls (a documented limitation): after an update that changes a
kernel in one module, a cached caller in another module would go on running the kernel's old code.
So every module with compiled code is listed here (`COMPILED_MODULES`; a test checks that the list
is complete) and numba's cache folder is named by a digest of their sources: an update compiles
anew, an unchanged checkout loads from the cache. `skills` (and `sim`) set it up on import, before
any kernel is compiled. A `NUMBA_CACHE_DIR` the user set is left as it is. Folders of other digests
are removed once they are a day old (a process of an older version may still be using one).
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
"""The folder that holds the project's packages."""

COMPILED_MODULES = (
    "sim/backend.py",
    "sim/tasks/cutting/hook_kernels.py",
    "sim/tasks/cutting/strips.py",
    "skills/control/damping.py",
    "skills/control/daqp_c.py",
    "skills/control/dynamics.py",
    "skills/control/energy_tank.py",
    "skills/control/kernels.py",
    "skills/control/kinematics.py",
    "skills/control/law_steps.py",
    "skills/control/qp_kernels.py",
    "skills/control/rigid_body.py",
    "skills/control/stiffness_mapping.py",
    "skills/cutting/profile.py",
    "skills/learning/dtw.py",
    "skills/learning/small_eigh.py",
    "skills/learning/spd_gmm.py",
    "skills/learning/spd_kernels.py",
)
"""Every module (path under ROOT) that compiles code with numba or defines code compiled into others."""

STALE_AFTER_S = 86400.0
"""A cache folder of other sources is removed when it is older than this."""


def source_digest(root: Path = ROOT) -> str:
    """Digest of the compiled modules' sources (a missing one counts as missing)."""
    digest = hashlib.blake2b(digest_size=8)
    for name in COMPILED_MODULES:
        digest.update(name.encode())
        try:
            digest.update((root / name).read_bytes())
        except OSError:
            digest.update(b"\0missing")
    return digest.hexdigest()


def cache_folder(root: Path = ROOT) -> Path:
    """The cache folder of these sources."""
    return root / "skills" / "__pycache__" / f"numba-{source_digest(root)}"


def use_cache_folder(root: Path = ROOT) -> Path | None:
    """Point numba's cache at `cache_folder` (None, and nothing changed, where the user chose one)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    folder = cache_folder(root)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)  # read when numba is imported; worker processes inherit it
    numba = sys.modules.get("numba")
    if numba is not None:  # already imported: its configuration is read when a function is compiled
        numba.config.CACHE_DIR = str(folder)
    _remove_stale(folder)
    return folder


def _remove_stale(current: Path) -> None:
    now = time.time()
    try:
        stale = [p for p in current.parent.glob("numba-*")
                 if p != current and now - p.stat().st_mtime > STALE_AFTER_S]
        if stale:
            import shutil

            for other in stale:
                shutil.rmtree(other, ignore_errors=True)
    except OSError:  # a read-only installation: numba then caches elsewhere
        pass
