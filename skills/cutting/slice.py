"""The `slice` skill: cut with long draws along the blade, reproduced from slicing demonstrations.

Position by TP-GMR (frames: start point = the tool when the skill starts, end point = the detected
cutting point on the board) and stiffness by SPD-GMR in the camera frame rotated to the robot frame
(paper 000 Eq. 15-21); playback, cut-through recognition and stall detection as in
`skills.cutting.skill`. Model "auto": cutting/<class>_slice, else the pooled cutting/slice.
"""

from __future__ import annotations

from skills.base import register_skill
from skills.cutting.learned import MODEL_PARAM, LearnedCut
from skills.cutting.skill import COMMON_PARAMS


@register_skill
class Slice(LearnedCut):
    name = "slice"
    style = "slice"
    doc = "Slice through the detected object: learned position (TP-GMR) and stiffness (SPD-GMR) profiles."
    params = (MODEL_PARAM, *COMMON_PARAMS)
