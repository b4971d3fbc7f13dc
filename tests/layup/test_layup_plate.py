"""Plate frame from four vertices and the tiling of strokes (paper 001 section 5.4-5.6)."""

from __future__ import annotations

import numpy as np
import pytest

from skills.layup.plate import Plate, TilingParams

INCLINED = [[0.36, -0.14, 0.38], [0.37, 0.01, 0.42], [0.50, 0.0, 0.42], [0.50, -0.18, 0.38]]
BIG = [[0.34, -0.17, 0.30], [0.34, 0.10, 0.30], [0.60, 0.10, 0.30], [0.60, -0.17, 0.30]]


def test_the_inclined_plate_frame_is_proper_and_normal_to_the_vertices():
    plate = Plate.from_vertices(INCLINED)
    R = plate.rotation
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    n = R[:, 2]
    assert n[2] > 0 and abs(n[1]) > 0.2  # rises towards +y (0.38 m -> 0.42 m)
    residual = np.abs((np.array(INCLINED) - plate.origin_m) @ n)
    assert residual.max() < 3e-3  # the four points are nearly coplanar
    T = plate.tool_rotation
    assert np.allclose(T[:, 2], -n) and np.linalg.det(T) == pytest.approx(1.0)


@pytest.mark.parametrize("overlap", [0.0, 0.2, 0.5])
def test_strokes_cover_the_plate_across_with_the_overlap(overlap):
    plate = Plate.from_vertices(BIG)
    w = 0.04
    strokes = plate.strokes(TilingParams(roller_width_m=w, overlap=overlap))
    v = np.array([s.start_uv_m[1] for s in strokes])
    outline = plate.outline_uv_m
    assert v[0] - w / 2 == pytest.approx(outline[:, 1].min()) and v[-1] + w / 2 == pytest.approx(
        outline[:, 1].max()
    )
    assert np.all(np.diff(v) <= w * (1 - overlap) + 1e-12)
    for k, s in enumerate(strokes):  # forward and back, each across the whole plate
        direction = np.sign(s.goal_uv_m[0] - s.start_uv_m[0])
        assert direction == (1 if k % 2 == 0 else -1)
        assert s.length_m == pytest.approx(0.26)


def test_a_skewed_outline_gives_each_lane_the_outline_extent():
    plate = Plate.from_vertices(INCLINED)
    strokes = plate.strokes(TilingParams())
    assert len(strokes) == 6
    lo = plate.outline_uv_m[:, 0].min()
    assert min(min(s.start_uv_m[0], s.goal_uv_m[0]) for s in strokes) == pytest.approx(lo, abs=1e-9)


def test_bad_vertices_say_what_to_give():
    with pytest.raises(ValueError, match="four"):
        Plate.from_vertices([[0, 0, 0]] * 3)
