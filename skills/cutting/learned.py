"""What slice and saw share: a cutting skill whose profile comes from a learned model of its style."""

from __future__ import annotations

import numpy as np

from skills.base import Param
from skills.cutting.profile import CuttingProfile, reproduce
from skills.cutting.skill import CuttingSkill, camera_rotation, load_cutting_model
from skills.cutting.training import MODEL_PARTS


class LearnedCut(CuttingSkill):
    """A cutting skill whose profile comes from a learned cutting model of its style."""

    def make_profile(self, start_m: np.ndarray, end_m: np.ndarray, R_cut: np.ndarray) -> CuttingProfile:
        model = load_cutting_model(self.ctx, self.p.get("model", "auto"), self.p["target"], self.style)
        R_camera = camera_rotation(self.ctx, self.p.get("calibration", ""))
        return reproduce(model, start_m, end_m, R_cut, R_camera)


MODEL_PARAM = Param("model", "model", default="auto", choices=("auto",), parts=MODEL_PARTS,
                    part_types=("tpgmm", "tp_spd_gmm"),
                    doc="cutting model TASK/NAME (files NAME_position.npz, NAME_stiffness.npz); "
                        "auto: by the detected class and this style")
