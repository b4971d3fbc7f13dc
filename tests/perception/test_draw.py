"""The annotated detection image: a box colour that contrasts with the object, and the cutting
direction drawn through the cut point."""

from __future__ import annotations

import numpy as np

from perception.boxes import OrientedBox
from perception.detection.draw import PALETTE, annotate, contrasting_colour
from perception.detection.result import Detection


def _detection(colour_box=(40.0, 30.0, 30.0, 8.0)) -> Detection:
    x, y, w, h = colour_box
    return Detection("carrot", 0.9, OrientedBox(x, y, w, h, 0.0), cutting_points_robot_m=np.zeros((3, 3)),
                     cutting_direction=np.array([0.0, 1.0, 0.0]))


def test_the_box_colour_is_the_palette_colour_farthest_from_the_object():
    image = np.zeros((60, 80, 3), np.uint8)
    image[26:34, 25:55] = (255, 120, 0)  # an orange carrot
    colour = contrasting_colour(image, _detection())
    distances = [np.linalg.norm(np.subtract(c, (255, 120, 0))) for c in PALETTE]
    assert colour == PALETTE[int(np.argmax(distances))] and colour != (255, 230, 0)


def test_the_cutting_direction_is_drawn_where_the_projection_puts_it():
    image = np.zeros((60, 80, 3), np.uint8)

    def project(points):  # robot y (m) -> image rows 36-56 of column 75, below the box and its label
        return np.c_[np.full(len(points), 75.0), 46.0 + 250.0 * points[:, 1]]

    drawn = annotate(image, [_detection()], project)
    assert drawn[38:54, 74:77].any(axis=2).sum() > 12
    assert not annotate(image, [_detection()])[38:54, 74:77].any()  # without a projection: no arrow
