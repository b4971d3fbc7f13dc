"""The shipped stroke model: a Table 1 DMP learned from the recorded stroke, generalised to strokes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skills.layup.plate import Stroke
from skills.layup.stroke_model import StrokeModel
from skills.learning.io import load_model

MODEL = Path(__file__).resolve().parents[2] / "skills" / "layup" / "models" / "stroke.npz"


@pytest.fixture(scope="module")
def model():
    return StrokeModel(load_model(str(MODEL), expected_type="dmp"))


def test_the_model_has_the_paper_parameters(model):
    p = model.dmp.params
    assert (p.n_basis, p.alpha_z, p.beta_z, p.tau_s) == (100, 80.0, 20.0, 1.0)
    assert list(model.dmp.scaled) == [True, False, False]  # u scaled by (g - y0); v, w keep their shape
    assert 0.001 < model.press_depth_m < 0.005 and model.hover_m > 0.005


@pytest.mark.parametrize("start,goal", [((0.0, 0.1), (0.26, 0.1)), ((0.2, -0.05), (-0.05, -0.05))])
def test_a_stroke_rollout_reaches_its_goal_and_keeps_the_press(model, start, goal):
    stroke = Stroke(np.array(start), np.array(goal))
    roll = model.rollout(stroke, dt_s=0.01)
    assert np.allclose(roll.uvw_m[-1, :2], goal, atol=1e-3)
    assert roll.uvw_m[:, 2].min() == pytest.approx(-model.press_depth_m, abs=2e-4)
    assert np.abs(roll.velocity_m_s[-1]).max() < 0.01  # ends at rest
    assert model.duration_s(stroke) == pytest.approx(
        model.dmp.duration_s * 0.25 / model.demonstrated_length_m, rel=0.05
    )
