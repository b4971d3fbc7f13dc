"""Test doubles for the sweep executors: a run function that needs no simulator (importable by
worker processes, which receive it by reference)."""

from __future__ import annotations

import json
import os
import time


def fake_run(doc, mode, seed, out_dir, *, max_time_s=None, tick_hz=None):
    """A deterministic report from the job alone, written like a run folder; sleeps a little so that
    workers finish out of order."""
    time.sleep(0.05 * ((seed * 7 + len(mode)) % 3))
    os.makedirs(out_dir, exist_ok=True)
    report = {"status": "SUCCESS", "reason": "", "strategy": None, "sim_time_s": 1.0 + seed,
              "wall_time_s": 0.0, "attempts": [], "pid": os.getpid(),
              "metrics": {"force_mean_N": float(seed) + len(mode), "force_max_N": 2.0 * seed,
                          "energy_J": 1.0, "torque_rms_Nm": [1.0] * 7, "torque_rate_rms_Nm_s": 1.0,
                          "joint_acc_rms": 1.0, "tracking_rms_m": 0.0, "task": {"object": doc.object_name}}}
    with open(os.path.join(out_dir, "report.json"), "w", encoding="utf-8") as handle:
        json.dump(report, handle)
    return report
