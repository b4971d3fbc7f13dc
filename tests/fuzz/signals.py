"""Signal trials: runs into one output folder stopped by SIGTERM, SIGINT or kill -9 at random times.

After every trial the output folder holds either the previous output or a complete new one (marker,
report.json, trace.jsonl, timeseries.npz; never a half-written folder, never none); a run stopped by
SIGTERM or SIGINT leaves no hidden temporary of its own, one killed by kill -9 leaves its temporary
until the next run into the same place that gets as far as its output folder, and after the final
run none is left.

    python -m tests.fuzz.signals [--term 20] [--int 20] [--kill 5] [--seed 13]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TREE = """name: trial
scene: table
max_time_s: 5
controller: {mode: cartesian}
root: {sequence: [{wait: 0.5}, succeed]}
"""
COMPLETE = {".hybridtree-output", "report.json", "trace.jsonl", "timeseries.npz"}


@dataclass
class Trials:
    """What the trials found: per signal, how often the previous or a new output was in place."""

    results: dict[str, dict[str, int]] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    def count(self, kind: str, what: str) -> None:
        self.results.setdefault(kind, {}).setdefault(what, 0)
        self.results[kind][what] += 1


def _run(tree: Path, out: Path, seed: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "run", str(tree), "--out", str(out), "--seed", str(seed),
         "--quiet"], cwd=str(tree.parent), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True)


def _state(out: Path) -> tuple[str, str | None]:
    """("complete", the report's seed) / ("missing", None) / ("partial", what is there)."""
    if not out.is_dir():
        return "missing", None
    names = {p.name for p in out.iterdir()}
    if not COMPLETE <= names:
        return "partial", ", ".join(sorted(names))
    return "complete", str(json.loads((out / "report.json").read_text())["seed"])


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(".out."))


def trials(term: int, interrupt: int, kill: int, seed: int, log=print) -> Trials:
    rng = random.Random(seed)
    found = Trials()
    with tempfile.TemporaryDirectory(prefix="hybridtree-signals-") as tmp:
        parent = Path(tmp)
        tree = parent / "trial.yaml"
        tree.write_text(TREE)
        out = parent / "out"
        durations = []
        for _ in range(2):  # the faster of two clean runs: signals should land while a run runs
            start = time.monotonic()
            _run(tree, out, 0).communicate(timeout=300)
            durations.append(time.monotonic() - start)
        duration = min(durations)
        if _state(out) != ("complete", "0"):
            found.problems.append(f"the first run did not write a complete output: {_state(out)}")
            return found
        log(f"a clean run takes {duration:.1f} s")
        plan = ["SIGTERM"] * term + ["SIGINT"] * interrupt + ["SIGKILL"] * kill
        leftovers: list[str] = []
        rng.shuffle(plan)
        for number, kind in enumerate(plan, start=1):
            previous = _state(out)
            proc = _run(tree, out, number)
            delay = rng.uniform(0.0, duration)
            time.sleep(delay)
            proc.send_signal(getattr(signal, kind))
            _, err = proc.communicate(timeout=300)
            state = _state(out)
            expected_rc = {"SIGTERM": (143, 0), "SIGINT": (130, 0), "SIGKILL": (-9, 0)}[kind]
            if state[0] != "complete":
                found.problems.append(f"trial {number} ({kind} at {delay:.2f} s): output {state}")
            elif state == previous:
                found.count(kind, "previous")
            elif state[1] == str(number):
                found.count(kind, "new")
            else:
                found.problems.append(f"trial {number}: unexpected output {state}")
            if proc.returncode not in expected_rc:
                found.problems.append(f"trial {number} ({kind} at {delay:.2f} s): exit {proc.returncode}: "
                                      f"{err.strip()[-300:]}")
            if kind != "SIGKILL" and proc.returncode != 0 and len(err.strip().splitlines()) != 1:
                found.problems.append(f"trial {number} ({kind}): not one line on stderr: {err[-300:]}")
            own = [name for name in _hidden(parent) if f"-{proc.pid}-" in name]
            if kind != "SIGKILL" and own:
                found.problems.append(f"trial {number} ({kind}): left its hidden temporaries: {own}")
            if kind == "SIGKILL":
                leftovers.extend(own)
            elif proc.returncode == 0:  # a run that wrote its output must have removed them
                survivors = [name for name in leftovers if (parent / name).exists()]
                if survivors:
                    found.problems.append(f"trial {number}: temporaries of killed runs survive: {survivors}")
                leftovers.clear()
            log(f"trial {number:2d}: {kind} at {delay:.2f} s -> exit {proc.returncode}, output {state}, "
                f"hidden {_hidden(parent)}")
        last = _run(tree, out, 999)
        last.communicate(timeout=300)
        if _state(out) != ("complete", "999") or _hidden(parent):
            found.problems.append(f"the final run: output {_state(out)}, hidden {_hidden(parent)}")
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.fuzz.signals", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--term", type=int, default=20)
    parser.add_argument("--int", type=int, default=20, dest="interrupt")
    parser.add_argument("--kill", type=int, default=5)
    parser.add_argument("--seed", type=int, default=13)
    args = parser.parse_args(argv)
    found = trials(args.term, args.interrupt, args.kill, args.seed)
    print(f"results: {found.results}")
    for problem in found.problems:
        print(f"problem: {problem}")
    print("OK" if not found.problems else f"{len(found.problems)} problems")
    return 0 if not found.problems else 1


if __name__ == "__main__":
    sys.exit(main())
