"""Mutations of the shipped trees, and one check per mutated tree (see the package doc).

A case is a tree text written next to copies of the trees' object files and parts. It passes when
`load_tree` accepts it (and `build_tree` builds it) or raises a `ValidationError` whose every problem
has a location inside a file (line and column >= 1); anything else is a failure: another exception
(a traceback), a case that takes longer than the time limit (a hang), or, over a run, peak memory
above the limit.
"""

from __future__ import annotations

import random
import resource
import shutil
import signal
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED_TREES = [ROOT / "trees" / "cutting.yaml", ROOT / "trees" / "reach.yaml",
              *sorted((ROOT / "tests" / "trees").glob("*.yaml"))]
OBJECTS = [None, "carrot", "potato", "fragile"]

NASTY_SCALARS = [
    ".inf", "-.inf", ".nan", "-1", "0", "1e309", "1.0e+9", "18446744073709551616", "9" * 400,
    "-" + "9" * 5000, "1e-300", "!!bool maybe", "!!int x", "!!float nan", "!!binary aGVsbG8=",
    "!!timestamp 2001-12-14", "!!python/object:os.system ls", "!custom 1", "!!str", "~", "null",
    "''", '"\\0"', '"a\\0b.yaml"', "/dev/zero", "/dev/urandom", "/proc/self/mem", ".", "..",
    "x" * 5000, "[]", "{}", "[[[[[[[[[[1]]]]]]]]]]", "{a: {b: {c: {d: 1}}}}", "*undefined",
    "&a [*a]", "yes", "no", "on", "=", "<<", "2001-12-14", "0x1F", "0o17", "1_000", "1:20",
    "!!seq {a: 1}", "!!map [1]", "!!set {a, b}", "!!omap [a: 1]", "\"\\uD800\"", "\t", "%YAML 1.1",
]
NASTY_LINES = [
    "include: /dev/zero", "include: empty.yaml", "include: folder", "include: 'a\\0b.yaml'",
    "root: !!seq {a: 1}", "root: !!map [succeed]", "tick_hz: 0.01", "max_time_s: 1e-300",
    "controller: {mode: aic, torque_rate_limit_Nm_s: 1.0e+9}",
    "controller: {mode: hic, hic: {stiffness_N_m: .inf}}",
    "controller: {mode: hic, damping_ratio: 1.0e-6}", "params: {force_limit_N: -1}",
    "params: {force_limit_N: 1.0e+6}", "blackboard: {workspace: {min: [.nan, 0, 0], max: [1, 1, 1]}}",
    "---", "...", "? [a, b]\n: 1", "&x a: *x", "<<: *nothing",
]


def laughs(levels: int) -> str:
    """A 'billion laughs' blackboard: each level holds 9 aliases of the one before."""
    lines = ['  l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels + 1):
        lines.append(f"  l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return "blackboard:\n" + "\n".join(lines) + "\n"


def _replace_scalar(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    candidates = [i for i, line in enumerate(lines) if ":" in line and not line.lstrip().startswith("#")]
    if not candidates:
        return text
    i = rng.choice(candidates)
    head, _, _ = lines[i].partition(":")
    lines[i] = f"{head}: {rng.choice(NASTY_SCALARS)}"
    return "\n".join(lines) + "\n"


def _replace_number(text: str, rng: random.Random) -> str:
    import re

    numbers = list(re.finditer(r"(?<![\w.])-?\d+(\.\d+)?(?![\w.])", text))
    if not numbers:
        return text
    m = rng.choice(numbers)
    return text[:m.start()] + rng.choice(NASTY_SCALARS[:12]) + text[m.end():]


def _insert_line(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    lines.insert(rng.randrange(len(lines) + 1), rng.choice(NASTY_LINES))
    return "\n".join(lines) + "\n"


def _delete_lines(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    start = rng.randrange(len(lines))
    del lines[start:start + rng.randint(1, 3)]
    return "\n".join(lines) + "\n"


def _duplicate_line(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    i = rng.randrange(len(lines))
    lines.insert(i, lines[i])
    return "\n".join(lines) + "\n"


def _flip_bytes(text: str, rng: random.Random) -> str:
    data = bytearray(text.encode("utf-8"))
    for _ in range(rng.randint(1, 4)):
        data[rng.randrange(len(data))] = rng.randrange(256)
    return data.decode("utf-8", errors="surrogateescape").encode("utf-8", "replace").decode("utf-8")


def _swap_characters(text: str, rng: random.Random) -> str:
    chars = list(text)
    for _ in range(rng.randint(1, 5)):
        i = rng.randrange(len(chars))
        chars[i] = rng.choice("{}[]:,-&*!|>'\"#\t\n %@`")
    return "".join(chars)


def _indent(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    i = rng.randrange(len(lines))
    lines[i] = " " * rng.choice([1, 2, 3, 4, 8]) + lines[i] if rng.random() < 0.5 else lines[i].lstrip()
    return "\n".join(lines) + "\n"


def _laughs(text: str, rng: random.Random) -> str:
    return laughs(rng.randint(3, 9)) + "\n".join(
        line for line in text.splitlines() if not line.startswith("blackboard:")) + "\n"


def _deep(text: str, rng: random.Random) -> str:
    depth = rng.choice([50, 150, 400, 2000])
    kind = rng.random()
    if kind < 0.5:
        root = "[" * depth + "succeed" + "]" * depth
    else:
        root = "{inverter: " * depth + "succeed" + "}" * depth
    return f"name: deep\nroot: {root}\n"


def _long_key(text: str, rng: random.Random) -> str:
    return text + "x" * rng.choice([100, 2000, 200_000]) + ": 1\n"


MUTATIONS: list[Callable[[str, random.Random], str]] = [
    _replace_scalar, _replace_scalar, _replace_number, _replace_number, _insert_line, _insert_line,
    _delete_lines, _duplicate_line, _flip_bytes, _swap_characters, _indent, _laughs, _deep, _long_key,
]


def mutate(text: str, rng: random.Random) -> str:
    """`text` after one to three random mutations."""
    for _ in range(rng.randint(1, 3)):
        text = rng.choice(MUTATIONS)(text, rng)
    return text


def cases(count: int, seed: int) -> Iterator[tuple[int, str, str | None]]:
    """`count` mutated trees (index, text, object name), reproducible from `seed`."""
    rng = random.Random(seed)
    texts = [path.read_text() for path in SEED_TREES]
    for index in range(count):
        yield index, mutate(rng.choice(texts), rng), rng.choice(OBJECTS)


def workspace() -> Path:
    """A folder with the trees' object files and parts, an empty file, a folder and a FIFO."""
    import os

    folder = Path(tempfile.mkdtemp(prefix="hybridtree-fuzz-"))
    shutil.copytree(ROOT / "trees" / "objects", folder / "objects")
    for extra in (ROOT / "tests" / "trees" / "objects").glob("*.yaml"):
        shutil.copy(extra, folder / "objects" / extra.name)
    shutil.copytree(ROOT / "tests" / "trees" / "parts", folder / "parts")
    (folder / "empty.yaml").write_text("")
    (folder / "folder").mkdir()
    os.mkfifo(folder / "fifo.yaml")
    return folder


class _Hang(Exception):
    pass


def _alarm(signum, frame) -> None:
    raise _Hang()


@dataclass
class Outcome:
    """What one case gave: "valid", "located" (a ValidationError, every problem located), or a
    failure: "traceback", "unlocated", "hang"."""

    kind: str
    seconds: float
    detail: str = ""


def check(text: str, object_name: str | None, folder: Path, time_limit_s: float = 10.0) -> Outcome:
    """Validate (and, if valid, build) one tree text written into `folder`."""
    from executive.builder import build_tree
    from executive.clock import ManualClock
    from executive.errors import ValidationError
    from executive.loader import load_tree

    path = folder / "case.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, time_limit_s)
    start = time.perf_counter()
    try:
        doc = load_tree(path, object_name)
        build_tree(doc, clock=ManualClock(), robot=None, camera=None, models=None)
        return Outcome("valid", time.perf_counter() - start)
    except ValidationError as exc:
        bad = [p for p in exc.problems if p.loc.line < 1 or p.loc.col < 1 or not p.loc.file]
        if not exc.problems or bad:
            return Outcome("unlocated", time.perf_counter() - start, str(exc)[:500])
        return Outcome("located", time.perf_counter() - start)
    except _Hang:
        return Outcome("hang", time.perf_counter() - start)
    except Exception:  # noqa: BLE001 (what the fuzzer looks for)
        return Outcome("traceback", time.perf_counter() - start, traceback.format_exc()[-1500:])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@dataclass
class Summary:
    """Counts of a run, the slowest case and the peak memory."""

    counts: dict[str, int] = field(default_factory=dict)
    failures: list[tuple[int, Outcome, str]] = field(default_factory=list)
    slowest_s: float = 0.0
    peak_memory_mb: float = 0.0
    wall_s: float = 0.0

    @property
    def failed(self) -> int:
        return sum(n for kind, n in self.counts.items() if kind not in ("valid", "located"))


def run(count: int, seed: int, time_limit_s: float = 10.0,
        progress: Callable[[int, Summary], None] | None = None) -> Summary:
    """Check `count` cases from `seed`; the summary of what they gave."""
    folder = workspace()
    summary = Summary()
    start = time.perf_counter()
    try:
        for index, text, object_name in cases(count, seed):
            outcome = check(text, object_name, folder, time_limit_s)
            summary.counts[outcome.kind] = summary.counts.get(outcome.kind, 0) + 1
            summary.slowest_s = max(summary.slowest_s, outcome.seconds)
            if outcome.kind not in ("valid", "located"):
                summary.failures.append((index, outcome, text))
            if progress is not None and (index + 1) % 500 == 0:
                progress(index + 1, summary)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    summary.wall_s = time.perf_counter() - start
    summary.peak_memory_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return summary
