"""State models (paper 003 Table I) fitted to synthetic segmented demonstrations."""

from __future__ import annotations

import numpy as np
import pytest
from grating_synthetic import BOTTOM_X, TOP_X, demonstrations

from skills.learning.io import load_model, save_model
from skills.learning.segmentation import DemoData, segment
from skills.learning.state_models import CoupledDS, FrameGMR, Stroke, fit_state_models, mean_rotation


@pytest.fixture(scope="module")
def fitted():
    demos = demonstrations()
    data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}) for d in demos]
    return fit_state_models(data, [d.q for d in demos], segment(data), 0.01)


def test_kinds_follow_the_variables_of_interest(fitted):
    assert [m.kind for m in fitted] == ["reach", "contact", "reach"]
    assert isinstance(fitted[0].models["ds"], CoupledDS)
    assert {type(v) for v in fitted[1].models.values()} == {Stroke, FrameGMR}


def test_reach_attractor_in_the_frame_and_stable_from_afar(fitted):
    ds = fitted[2].models["ds"]
    np.testing.assert_allclose(ds.attractor, [0.0, 0.0, 0.12], atol=2e-3)  # 12 cm above the bowl
    x = ds.attractor + np.array([0.3, -0.2, 0.25])
    for _ in range(3000):
        x = x + 0.01 * ds.velocity(x)
    assert np.linalg.norm(x - ds.attractor) < 1e-3
    R = ds.rotation(ds.attractor)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)


def test_stroke_and_force_learned_along_the_pass(fitted):
    stroke, force = fitted[1].models["stroke"], fitted[1].models["force"]
    assert stroke.force_axes == (2,) and stroke.pass_axis == 0 and stroke.passes == 5
    assert abs(stroke.top[0] - TOP_X) < 0.01 and abs(stroke.bottom[0] - BOTTOM_X) < 0.01
    middle = force.predict_one([0.0, 0.0, 0.1])[0]
    assert 12.0 < middle < 20.0  # the demonstrated 12 N + 4 N bump, times 0.8-1.2
    assert force.predict_one([TOP_X, 0.0, 0.1])[0] < middle
    lam = fitted[1].models["lambda"].predict_one([0.0, 0.0, 0.1])
    assert lam[2] < 0.3 and lam[0] > 0.3


def test_models_round_trip_through_files(fitted, tmp_path):
    for m in fitted:
        for name, model in m.models.items():
            back = load_model(save_model(model, tmp_path / f"{m.state.index}_{name}"), model.model_type)
            assert type(back) is type(model)
    ds = fitted[0].models["ds"]
    back = load_model(save_model(ds, tmp_path / "ds"))
    x = ds.attractor + 0.1
    np.testing.assert_allclose(back.velocity(x), ds.velocity(x))
    np.testing.assert_allclose(back.rotation(x), ds.rotation(x))


def test_mean_rotation_of_identical_rotations_is_that_rotation():
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(mean_rotation(np.array([R, R])), R, atol=1e-12)
