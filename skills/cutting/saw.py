"""The `saw` skill: cut with short back-and-forth strokes, reproduced from sawing demonstrations.

Same machinery as `slice` (skills.cutting.learned.LearnedCut, skills.cutting.skill) with the sawing models:
model "auto" is cutting/<class>_saw, else the pooled cutting/saw.
"""

from __future__ import annotations

from skills.base import register_skill
from skills.cutting.learned import MODEL_PARAM, LearnedCut
from skills.cutting.skill import COMMON_PARAMS


@register_skill
class Saw(LearnedCut):
    name = "saw"
    style = "saw"
    doc = "Saw through the detected object: learned position (TP-GMR) and stiffness (SPD-GMR) profiles."
    params = (MODEL_PARAM, *COMMON_PARAMS)
