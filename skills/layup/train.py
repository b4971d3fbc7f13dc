"""`hybridtree train layup`: fit the stroke DMP from the recorded teleoperated strokes."""

from __future__ import annotations

import argparse
from pathlib import Path

DESCRIPTION = (
    "Fit the layup stroke model (a DMP, paper 001 Table 1: N = 100, alpha_z = 80, beta_z = 20, "
    "tau_s = 1) from the demonstrations in skills/layup/demonstrations (task layup) and write "
    "skills/layup/models/stroke.npz."
)
HERE = Path(__file__).resolve().parent


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--demos", default=str(HERE / "demonstrations"), help="folder of demonstrations")
    parser.add_argument("--out", default=str(HERE / "models" / "stroke.npz"), help="model file to write")


def run(args: argparse.Namespace) -> int:
    from skills.layup.training import fit_stroke
    from skills.learning.demonstration import load_demonstration
    from skills.learning.io import save_model

    folder = Path(args.demos)
    paths = sorted(p for p in folder.glob("*.npz") if not p.name.endswith(".inputs.npz"))  # not the inputs
    loaded = [(p, load_demonstration(p)) for p in paths]
    loaded = [(p, d) for p, d in loaded if d.meta.get("task") == "layup"]
    paths, demos = [p for p, _ in loaded], [d for _, d in loaded]
    if not demos:
        print(
            f"error: no layup demonstrations in {folder} (record one with hybridtree teleop ... --record DIR "
            "--task layup)"
        )
        return 1
    dmp, rms = fit_stroke(demos, [str(p) for p in paths])
    save_model(dmp, args.out)
    print(
        f"stroke DMP from {len(demos)} demonstration(s): {dmp.duration_s:.2f} s, length "
        f"{abs(dmp.goal[0] - dmp.y0[0]) * 1e3:.1f} mm, hover {dmp.y0[2] * 1e3:.1f} mm; rollout RMS "
        f"{rms * 1e3:.3f} mm; wrote {args.out}"
    )
    return 0
