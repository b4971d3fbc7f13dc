"""Task frames located at run time, and the replay of a recorded demonstration's segment in them.

A located frame is the blackboard record the `locate` skill writes: {rotation: 3x3 (columns = the
frame's axes in the base frame), translation: 3 (m)}. Learned state models are expressed in such a
frame, so a skill maps them into the base frame with the frame located at run time.

Replay (the baselines `pos` and `imp`, whose controller mode replays a demonstration): a skill
follows the samples [start, stop) of a recorded demonstration (`TASK/NAME`: the task's
`demonstrations/NAME.npz`), expressed in the state's frame as recorded and mapped into the frame
located at run time, at the recorded timing.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from skills.control.rotations import rotation_from_wxyz
from skills.learning.demonstration import load_demonstration


def frame_from_record(value: Any, what: str) -> tuple[np.ndarray, np.ndarray]:
    """(R, d) from a located-frame record; ValueError saying what is wrong otherwise."""
    if isinstance(value, Mapping) and "rotation" in value and "translation" in value:
        R = np.asarray(value["rotation"], dtype=float)
        d = np.asarray(value["translation"], dtype=float).reshape(-1)
    else:
        raise ValueError(f"{what}: expected a located frame {{rotation: 3x3, translation: 3}}, got {value!r}")
    if R.shape != (3, 3) or d.shape != (3,) or not (np.isfinite(R).all() and np.isfinite(d).all()):
        raise ValueError(f"{what}: the frame needs a finite 3x3 rotation and 3 numbers, "
                         f"got {R.shape}, {d.shape}")
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-4 or np.linalg.det(R) < 0:
        raise ValueError(f"{what}: the frame's rotation is not a proper rotation matrix")
    return R, d


def replays_demonstration(ctx: Any) -> bool:
    """True when the run's controller mode replays a recorded demonstration (pos, imp)."""
    controller = ctx.controller
    return controller is not None and bool(getattr(controller, "replays_demonstration", False))


def demonstration_path(name: str) -> Path:
    """The file of demonstration TASK/NAME: the task package's demonstrations/NAME.npz."""
    from skills.tasks import get_task

    if name.count("/") != 1:
        raise ValueError(f"demonstration names are TASK/NAME, got {name!r}")
    task, stem = name.split("/")
    models_dir = get_task(task).models_dir
    if models_dir is None:
        raise ValueError(f"task {task!r} keeps no models or demonstrations")
    return Path(models_dir).parent / "demonstrations" / f"{stem}.npz"


class SegmentReplay:
    """The samples [start, stop) of a demonstration, in `frame` as recorded, mapped into a located
    frame (R, d): `pose(elapsed_s)` gives position, rotation and velocity in the base frame."""

    def __init__(self, name: str, samples: tuple[int, int], frame: str,
                 located: tuple[np.ndarray, np.ndarray]):
        demo = load_demonstration(demonstration_path(name))
        a, b = int(samples[0]), int(samples[1])
        if not 0 <= a < b <= demo.n_samples:
            raise ValueError(f"demonstration {name}: samples [{a}, {b}) outside its {demo.n_samples} samples")
        if frame not in demo.frames:
            raise ValueError(f"demonstration {name} has no frame {frame!r} (it has {sorted(demo.frames)})")
        rec = demo.frames[frame]
        R, d = located
        M = R @ rec.rotation.T  # recorded base -> located base, rotation part
        self.t = demo.t[a:b] - demo.t[a]
        self.x = (demo.x[a:b] - rec.translation) @ M.T + d
        q = demo.q[a:b] if demo.q is not None else np.tile([0.0, 1.0, 0.0, 0.0], (b - a, 1))
        self.R = np.array([M @ rotation_from_wxyz(qi) for qi in q])
        self.v = np.gradient(self.x, self.t, axis=0) if b - a > 1 else np.zeros_like(self.x)
        self.F = None if demo.F is None else demo.F[a:b] @ M.T

    @property
    def duration_s(self) -> float:
        return float(self.t[-1])

    def index(self, elapsed_s: float) -> int:
        return int(min(np.searchsorted(self.t, elapsed_s), len(self.t) - 1))

    def pose(self, elapsed_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        i = self.index(elapsed_s)
        return self.x[i], self.R[i], self.v[i] if elapsed_s < self.duration_s else np.zeros(3)
