"""An object frame as the `locate` skill writes it to the blackboard: {rotation: 3x3, translation: 3}."""

from __future__ import annotations

from typing import Any

import numpy as np


def frame_from_record(record: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(R, d) of a frame record: R's columns are the frame's axes in the base frame, d its origin.
    ValueError naming `where` when the record is not a frame."""
    try:
        R = np.asarray(record["rotation"], dtype=float).reshape(3, 3)
        d = np.asarray(record["translation"], dtype=float).reshape(3)
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{where}: expected a frame {{rotation: 3x3, translation: 3}} (written by "
                         f"`locate`), got {record!r:.80}") from exc
    if not (np.isfinite(R).all() and np.isfinite(d).all()) or not np.allclose(R.T @ R, np.eye(3), atol=1e-5):
        raise ValueError(f"{where}: the frame's rotation is not a rotation matrix")
    return R, d
