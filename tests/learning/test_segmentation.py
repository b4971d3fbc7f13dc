"""Segmentation (paper 003 Alg. 1) on synthetic whole-task demonstrations with a known answer."""

from __future__ import annotations

import numpy as np
import pytest
from grating_synthetic import demonstration, demonstrations

from skills.learning.segmentation import (
    Criteria,
    DemoData,
    SegmentationError,
    SegmentationParams,
    adaptive_windows,
    criteria,
    refine_point,
    segment,
    stiffness_modulation,
)


def _data(demos):
    return [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}, str(i))
            for i, d in enumerate(demos)]


@pytest.fixture(scope="module")
def demos():
    return demonstrations()


@pytest.fixture(scope="module")
def result(demos):
    return segment(_data(demos))


def test_three_states_with_their_frames_and_variables(result):
    assert [s.frame for s in result.states] == ["grater", "grater", "bowl"]
    assert [s.variables for s in result.states] == [
        ("position", "position", "position"),
        ("position", "position", "force"),  # force on the grater's normal (its z axis)
        ("position", "position", "position"),
    ]
    assert result.states[1].force_axes == (2,)


def test_state_spans_follow_the_demonstrated_phases(demos, result):
    """The grating state starts within 1.5 s of the first contact and the bowl state within 1.5 s
    of the end of the last pass, in every demonstration; the spans tile each demonstration."""
    for i, demo in enumerate(demos):
        _, contact, carry = demo.meta["phase_starts"]
        spans = [s.spans[i] for s in result.states]
        assert spans[0][0] == 0 and spans[-1][1] == demo.n_samples
        assert all(a[1] == b[0] for a, b in zip(spans[:-1], spans[1:], strict=True))
        assert abs(spans[1][0] - contact) < 150, (i, spans, contact)
        assert abs(spans[2][0] - carry) < 150, (i, spans, carry)


def test_lambda_is_low_on_the_force_axis_while_grating(result):
    grate = result.states[1]
    assert grate.lambda_profile.shape == (grate.stop - grate.start, 3)
    assert 0.0 <= result.lambda_profile.min() and result.lambda_profile.max() <= 1.0
    mean = grate.lambda_profile.mean(axis=0)
    assert mean[2] < 0.3 and mean[0] > 0.4 and mean[1] > 0.4


def test_a_paused_demonstration_adds_no_state(demos):
    regular = segment(_data(demos[:-1]))
    assert demos[-1].meta["paused"] and not any(d.meta["paused"] for d in demos[:-1])
    with_pause = segment(_data(demos))
    constraints = [(s.frame, s.variables) for s in regular.states]
    assert [(s.frame, s.variables) for s in with_pause.states] == constraints
    # the pause (2.5 s in the middle of the reach) lies inside the paused demonstration's first state
    reach_span = with_pause.states[0].spans[-1]
    assert reach_span[1] >= demos[-1].meta["phase_starts"][1] - 150


def test_a_single_demonstration_is_refused():
    with pytest.raises(SegmentationError, match="at least 2"):
        segment(_data([demonstration(0, 0)]))


def test_frames_missing_from_a_demonstration_are_named():
    a, b = _data([demonstration(0, 0), demonstration(1, 1)])
    b.frames = {"grater": b.frames["grater"]}
    with pytest.raises(SegmentationError, match="bowl"):
        segment([a, b])


def test_criterion_normalised_and_positive_where_the_demonstrations_agree():
    """Two variables on one axis: a ramp repeated identically (Var_win high, Var_trial 0) and a
    constant that differs between trials (Var_win 0, Var_trial high)."""
    T, N = 600, 4
    t = np.arange(T) / T
    signals = np.zeros((1, 2, N, T, 3))
    signals[0, 0, :, :, 0] = t  # position x: the same ramp in every trial
    signals[0, 1, :, :, 0] = np.arange(N)[:, None]  # force x: a different constant per trial
    c = criteria(signals, ("base",), 100)
    assert isinstance(c, Criteria)
    assert np.all(c.C >= -1 - 1e-12) and np.all(c.C <= 1 + 1e-12)
    assert c.C[0, 0, 0, 200:400].min() > 0.9  # consistent change: criterion near 1
    assert c.C[0, 1, 0].max() < -0.9  # differing constants: criterion near -1
    lam = stiffness_modulation(c, np.zeros(T, dtype=int))
    assert lam[200:400, 0].min() > 0.9


def test_adaptive_windows_open_where_the_variance_steps():
    T = 1000
    var_trial = np.zeros((1, 2, 3, T))
    var_trial[0, 0, 0, 400:] = 1.0
    crit = Criteria(100, ("base",), -var_trial, np.zeros_like(var_trial), var_trial)
    starts = adaptive_windows(crit, epsilon=0.25, min_samples=50)
    assert starts[0] == 0 and 400 in starts
    assert len(starts) == 2
    fixed = segment(_data(demonstrations(1, 3, paused=False)), SegmentationParams(adaptive=True))
    assert [s.frame for s in fixed.states][-1] == "bowl"


def test_refine_point_finds_the_vote_change():
    votes = np.r_[np.zeros(130), np.ones(170)]
    assert refine_point(1 - votes, votes, 0, 300) == 130


def test_segmenting_is_fast(demos):
    import time

    t0 = time.perf_counter()
    segment(_data(demos))
    assert time.perf_counter() - t0 < 10.0
