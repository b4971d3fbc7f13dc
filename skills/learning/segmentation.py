"""Segmentation of whole-task demonstrations into states (paper 003, Sec. III-A, Alg. 1).

Input: N demonstrations of the same task, each with the tool position x (base frame), the force F
the environment exerts on the tool (base frame) and the task frames of the objects (rotation
columns = frame axes in the base frame). Output: states psi_s, each with its time span in every
demonstration, its reference frame, its variable of interest per axis of that frame (position or
force) and its stiffness modulation profile lambda.

Steps and the choices made where the paper leaves room:

1. Alignment: every demonstration is warped onto a reference one (the demonstration of median
   length) by DTW (`skills.learning.dtw`) on features that are the same whatever the object layout:
   the position and force expressed in every object frame, each column standardised. The warp is
   computed on every `dtw_step`-th sample and interpolated to the recording rate. A demonstration
   that pauses (the person stops to rearrange) has its pause matched to a single reference sample,
   so the pause vanishes from the aligned data and cannot create a state (no extra state is kept).
2. Criterion (Eq. 3-5) per variable l (position, force), axis d and candidate frame o (the robot
   base and every object frame): C = Var_win - Var_trial, with Var_win(t) the mean over the
   demonstrations of the variance of the aligned signal in the window of `w` samples centred on t,
   and Var_trial(t) the variance across demonstrations at t, averaged over the same window (so the
   two are measured on the same support). Normalisation: both variances of a variable are divided
   by one scale, the largest value either reaches over time, axes and frames for that variable, so
   Var_win, Var_trial are in [0, 1] and C in [-1, 1]; positions and forces (different units) become
   comparable while the frames and axes of one variable keep their relative sizes.
3. Reference frame (w = `frame_window`, 200): at each t and axis the frame of the largest criterion
   over both variables votes; each window of w samples takes the frame with most votes (over its
   samples and the three axes).
4. Variable of interest (w = `variable_window`, 300): criteria recomputed with this window; at each t
   and axis of the frame chosen at t, position or force votes by the larger criterion; each window
   takes the majority per axis.
5. Segmentation points psi_s (Alg. 1): the window starts where the frame or any axis' variable of
   interest changes, plus the end; each point is moved to the sample where the per-sample votes
   change. A variable-of-interest change closer than `min_state_samples` to another one is
   dropped; a sliver shorter than a third of it joins a neighbour; a state's variables are the
   majority of the votes of its samples whose window lies inside it; neighbouring states with the
   same constraints merge.
5b. Reaching states (position of interest on every axis) are attractor-based (Sec. III-B): such a
   state takes the candidate frame in which the demonstrations' positions at its end agree best
   (the attractor's frame; the window votes can favour the frame of the start of a short reach),
   and one that ends farther apart than it starts (no attractor) joins the next reaching state.
6. Lambda (Eq. 6): Delta_d = C(x_d) - C(F_d) lies in [-2, 2]; lambda_d = (1 + Delta_d / Delta_max) / 2
   with Delta_max the largest |Delta| over the task (all axes), so lambda is in [0, 1]: 1 where
   position matters most, 0 where force matters most, 1/2 where they weigh the same. Computed
   with the variable window, in the frame of the state.

Adaptive window (Sec. III-A4, `adaptive=True`): instead of fixed windows, a window closes where
epsilon = |var_tw - var_ts| (var_ts: the instantaneous across-trial variance, summed over
normalised variables and axes; var_tw: its mean since the window opened) exceeds
`adaptive_epsilon`, once the window has at least `adaptive_min_samples` samples.

numpy only (plus `skills.learning.dtw`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from skills.learning.dtw import dtw

VARIABLES = ("position", "force")
"""The variables compared (L = 2): index 0 position, 1 force."""

BASE_FRAME = "base"
"""The robot base frame's name among the candidate frames."""


class SegmentationError(ValueError):
    """The demonstrations cannot be segmented; the message says what and how to fix it."""


@dataclass(frozen=True)
class SegmentationParams:
    """frame_window: samples per reference-frame window (paper: 200 at 100 Hz);
    variable_window: samples per variable-of-interest window (paper: 300);
    min_state_samples: a variable-of-interest change closer than this to another segmentation
    point is dropped; dtw_step: the warp is computed on every dtw_step-th sample;
    adaptive: windows from epsilon = |var_tw - var_ts| instead of fixed sizes; adaptive_epsilon:
    the change of epsilon (normalised variance units) that opens a new window;
    adaptive_min_samples: the shortest adaptive window; activity: a variable changes where its
    normalised Var_win exceeds this (only then may it decide a frame or be of interest);
    significance: the window-normalised force criterion an axis needs for force to be of interest."""

    frame_window: int = 200
    variable_window: int = 300
    min_state_samples: int = 300
    dtw_step: int = 4
    adaptive: bool = False
    adaptive_epsilon: float = 0.25
    adaptive_min_samples: int = 100
    activity: float = 0.01
    significance: float = 0.1

    def __post_init__(self):
        for name in ("frame_window", "variable_window", "dtw_step", "adaptive_min_samples"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"{name} must be a positive integer; got {value!r}")
        if self.min_state_samples < 0:
            raise ValueError(f"min_state_samples must be >= 0; got {self.min_state_samples}")
        if not self.adaptive_epsilon > 0:
            raise ValueError(f"adaptive_epsilon must be positive; got {self.adaptive_epsilon}")


@dataclass
class DemoData:
    """What segmentation reads of one demonstration: x (T, 3) m and F (T, 3) N in the base frame,
    frames name -> (R 3x3, d 3), and a name for messages."""

    x: np.ndarray
    F: np.ndarray
    frames: Mapping[str, tuple[np.ndarray, np.ndarray]]
    name: str = "demonstration"


@dataclass
class Criteria:
    """Criteria of one window size: arrays (n_frames, 2 variables, 3 axes, T) on the aligned timeline."""

    window: int
    frames: tuple[str, ...]
    C: np.ndarray
    var_win: np.ndarray
    var_trial: np.ndarray


@dataclass
class SegmentedState:
    """One state psi_s: its aligned time span [start, stop), its span in each demonstration (own
    samples, [start, stop)), its reference frame, the variable of interest on each frame axis and
    lambda (stop - start, 3) on the aligned timeline."""

    index: int
    start: int
    stop: int
    frame: str
    variables: tuple[str, str, str]
    spans: list[tuple[int, int]]
    lambda_profile: np.ndarray

    @property
    def force_axes(self) -> tuple[int, ...]:
        return tuple(d for d, v in enumerate(self.variables) if v == "force")


@dataclass
class Segmentation:
    """The result: states in order, the segmentation points (aligned sample of each state's start,
    then the end), the criteria of both windows, the frame and variables chosen per aligned sample,
    lambda per aligned sample (in the frame chosen there), and the warp: index_map[i, k] is the
    sample of demonstration i matched to aligned sample k."""

    states: list[SegmentedState]
    points: list[int]
    frames: tuple[str, ...]
    frame_criteria: Criteria
    variable_criteria: Criteria
    frame_index: np.ndarray
    variable_index: np.ndarray
    lambda_profile: np.ndarray
    index_map: np.ndarray
    reference: int
    windows: dict[str, list[int]] = field(default_factory=dict)

    @property
    def n_aligned(self) -> int:
        return int(self.index_map.shape[1])


# ----- frames -------------------------------------------------------------------------------------
def candidate_frames(demos: Sequence[DemoData]) -> tuple[str, ...]:
    """The robot base plus the object frames every demonstration has (in the first one's order)."""
    if not demos:
        raise SegmentationError("no demonstrations to segment")
    names = [n for n in demos[0].frames if all(n in d.frames for d in demos)]
    missing = sorted({n for d in demos for n in d.frames} - set(names))
    if missing:
        raise SegmentationError(f"frames {missing} are not in every demonstration; record the same "
                                f"objects in each or drop those demonstrations")
    if BASE_FRAME in names:
        raise SegmentationError(f"an object frame is named {BASE_FRAME!r}, the robot base's name; rename it")
    return (BASE_FRAME, *names)


def in_frame(demo: DemoData, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """Position and force of a demonstration expressed in `frame` (R^T (x - d), R^T F)."""
    if frame == BASE_FRAME:
        return demo.x, demo.F
    R, d = (np.asarray(a, float) for a in demo.frames[frame])
    return (demo.x - d) @ R, demo.F @ R


def _check(demos: Sequence[DemoData], params: SegmentationParams) -> None:
    if len(demos) < 2:
        raise SegmentationError(f"segmentation compares demonstrations: give at least 2, got {len(demos)}")
    for demo in demos:
        x, F = np.asarray(demo.x), np.asarray(demo.F)
        if x.ndim != 2 or x.shape[1] != 3 or F.shape != x.shape:
            raise SegmentationError(f"{demo.name}: x and F must both be (T, 3); got {x.shape} and {F.shape}")
        if not (np.isfinite(x).all() and np.isfinite(F).all()):
            raise SegmentationError(f"{demo.name}: x or F holds NaN or inf")
        shortest = 2 * max(params.frame_window, params.variable_window)
        if x.shape[0] < shortest:
            raise SegmentationError(f"{demo.name}: {x.shape[0]} samples, fewer than two windows "
                                    f"({shortest}); record longer or use smaller windows")


# ----- alignment ----------------------------------------------------------------------------------
def alignment_features(demos: Sequence[DemoData], frames: Sequence[str]) -> list[np.ndarray]:
    """Per demonstration (T, 6 x n_object_frames): position and force in each object frame, each
    column standardised over all demonstrations (the base frame is left out: its positions differ
    between object layouts, the object frames' do not)."""
    objects = [f for f in frames if f != BASE_FRAME] or [BASE_FRAME]
    feats = [np.hstack([np.hstack(in_frame(d, f)) for f in objects]) for d in demos]
    stacked = np.vstack(feats)
    mean, std = stacked.mean(0), stacked.std(0)
    std = np.where(std > 1e-12, std, 1.0)
    return [(f - mean) / std for f in feats]


def align(demos: Sequence[DemoData], frames: Sequence[str], step: int = 4) -> tuple[np.ndarray, int]:
    """DTW warp of every demonstration onto the median-length one: (index_map (N, T_ref), reference).
    index_map[i, k] is the (real-valued) sample of demonstration i matched to reference sample k."""
    feats = alignment_features(demos, frames)
    lengths = np.array([len(f) for f in feats])
    ref = int(np.argsort(lengths)[len(lengths) // 2])
    T = lengths[ref]
    coarse_ref = feats[ref][::step]
    k_coarse = np.arange(len(coarse_ref)) * step
    index_map = np.empty((len(demos), T))
    for i, f in enumerate(feats):
        if i == ref:
            index_map[i] = np.arange(T)
            continue
        path, _ = dtw(coarse_ref, f[::step])
        p = np.asarray(path)
        counts = np.bincount(p[:, 0], minlength=len(coarse_ref))
        matched = np.bincount(p[:, 0], weights=p[:, 1], minlength=len(coarse_ref)) / counts * step
        index_map[i] = np.clip(np.interp(np.arange(T), k_coarse, matched), 0, lengths[i] - 1)
    return index_map, ref


def warp(signal: np.ndarray, index: np.ndarray) -> np.ndarray:
    """signal (T_i, k) sampled at real-valued indices (linear interpolation)."""
    lo = np.floor(index).astype(int)
    hi = np.minimum(lo + 1, len(signal) - 1)
    a = (index - lo)[:, None]
    return (1 - a) * signal[lo] + a * signal[hi]


def aligned_signals(demos: Sequence[DemoData], frames: Sequence[str], index_map: np.ndarray) -> np.ndarray:
    """(n_frames, 2, N, T, 3): position and force of every demonstration in every frame, aligned."""
    out = np.empty((len(frames), 2, len(demos), index_map.shape[1], 3))
    for o, frame in enumerate(frames):
        for i, demo in enumerate(demos):
            x, F = in_frame(demo, frame)
            out[o, 0, i] = warp(np.asarray(x, float), index_map[i])
            out[o, 1, i] = warp(np.asarray(F, float), index_map[i])
    return out


# ----- criterion ----------------------------------------------------------------------------------
def _window_mean(a: np.ndarray, w: int) -> np.ndarray:
    """Mean over the window of w samples centred on each sample (shrunk at the ends), last axis."""
    T = a.shape[-1]
    c = np.concatenate([np.zeros(a.shape[:-1] + (1,)), np.cumsum(a, axis=-1)], axis=-1)
    t = np.arange(T)
    lo = np.clip(t - w // 2, 0, T)
    hi = np.clip(t - w // 2 + w, 0, T)
    return (c[..., hi] - c[..., lo]) / (hi - lo)


def criteria(signals: np.ndarray, frames: Sequence[str], window: int) -> Criteria:
    """Eq. 3-5 with the normalisation of the module docstring, for aligned signals
    (n_frames, 2, N, T, 3)."""
    s = np.moveaxis(signals, -1, 2)  # (n_frames, 2, 3, N, T)
    mean_w = _window_mean(s, window)
    var_win = (_window_mean(s**2, window) - mean_w**2).clip(min=0).mean(axis=3)
    var_trial = _window_mean(s.var(axis=3), window)
    for lv in range(2):
        var_win[:, lv] /= max(var_win[:, lv].max(), 1e-300)
        var_trial[:, lv] /= max(var_trial[:, lv].max(), 1e-300)
    return Criteria(window, tuple(frames), var_win - var_trial, var_win, var_trial)


# ----- windows and votes --------------------------------------------------------------------------
def fixed_windows(T: int, w: int) -> list[int]:
    """Window starts 0, w, 2w, ... (the last window absorbs a remainder shorter than w / 2)."""
    starts = list(range(0, T, w))
    if len(starts) > 1 and T - starts[-1] < w // 2:
        starts.pop()
    return starts


def adaptive_windows(crit: Criteria, epsilon: float, min_samples: int) -> list[int]:
    """Window starts where epsilon = |var_tw - var_ts| exceeds `epsilon` (Sec. III-A4): var_ts is the
    instantaneous across-trial variance (normalised, summed over variables, axes and frames),
    var_tw its running mean since the window opened."""
    var_ts = crit.var_trial.sum(axis=(0, 1, 2))
    starts, t0, total = [0], 0, 0.0
    for t, v in enumerate(var_ts):
        n = t - t0
        if n >= min_samples and abs(total / n - v) > epsilon:
            starts.append(t)
            t0, total = t, 0.0
        total += v
    return starts


def _majority(values: np.ndarray, n: int) -> int:
    return int(np.argmax(np.bincount(values.ravel(), minlength=n)))


def _fill(values: np.ndarray, starts: Sequence[int], T: int, default) -> np.ndarray:
    """Windows that got no vote (marked -1) take the previous window's value (the first ones the
    next voted window's, or `default` when no window voted)."""
    bounds = list(zip(starts, [*starts[1:], T], strict=True))
    voted = [values[a] for a, _ in bounds if not np.any(values[a] < 0)]
    last = voted[0] if voted else default
    for a, b in bounds:
        if np.any(values[a] < 0):
            values[a:b] = last
        else:
            last = values[a].copy() if np.ndim(values[a]) else values[a]
    return values


def vote_frames(crit: Criteria, starts: Sequence[int],
                activity: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Frame index per aligned sample, and each sample's vote (-1: none).

    Each sample votes for the frame with the largest criterion summed over the axes and the
    variables that change there (normalised Var_win summed over the axes above `activity`), if that
    sum is positive (the variables change within the demonstrations and do so consistently across
    them: both parts of the paper's postulate). Summed over the axes, Var_win is the same in every
    frame (the trace of a covariance does not change with a rotation), so the vote goes to the
    frame in which the demonstrations agree best. Each window takes the frame with most votes; a
    window without votes keeps the previous one's."""
    T = crit.C.shape[-1]
    active = crit.var_win.sum(axis=2) > activity  # (n_frames, 2, T)
    score = np.where(active, crit.C.sum(axis=2), 0.0).sum(axis=1)  # (n_frames, T)
    best = score.argmax(axis=0)
    significant = (score.max(axis=0) > 0) & active.any(axis=(0, 1))
    out = np.full(T, -1, dtype=int)
    for a, b in zip(starts, [*starts[1:], T], strict=True):
        votes = best[a:b][significant[a:b]]
        if votes.size:
            out[a:b] = _majority(votes, len(crit.frames))
    return _fill(out, starts, T, 0), np.where(significant, best, -1)


def vote_variables(crit: Criteria, frame_index: np.ndarray, starts: Sequence[int],
                   activity: float = 0.01, significance: float = 0.1,
                   floor: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """Variable of interest per aligned sample and axis (T, 3): 0 position, 1 force; and each
    sample's vote (T, 3).

    In each window and in the frame chosen at each sample, each variable's criterion is divided by
    its largest (positive) value over the window's samples and axes (at least `floor` times its
    largest value over the task, so that a variable that barely changes in the window, e.g. sensor
    noise, is not blown up), so that the comparison asks on which
    axes each variable's significant change happens (position and force have different units and
    sizes). A sample votes, per axis, for the variable that changes there (normalised Var_win above
    `activity`) with the larger window-normalised criterion, if that exceeds `significance`; samples
    where neither is significant abstain (-1). The window takes the majority of the votes per axis;
    position wins ties and windows without votes: a pose to hold is a position constraint."""
    T = crit.C.shape[-1]
    t = np.arange(T)
    C = crit.C[frame_index, :, :, t]  # (T, 2, 3)
    active = crit.var_win[frame_index, :, :, t] > activity
    largest = np.where(active, C, 0.0).max(axis=(0, 2))[None, :, None]  # (1, 2, 1)
    out = np.empty((T, 3), dtype=int)
    votes = np.empty((T, 3), dtype=int)
    for a, b in zip(starts, [*starts[1:], T], strict=True):
        c = np.where(active[a:b], C[a:b], 0.0)
        # the largest (positive) criterion in the window, at least `floor` of the task's largest
        scale = np.maximum(c.max(axis=(0, 2), keepdims=True), floor * largest)
        c = c / np.where(scale > 0, scale, 1.0)
        g = np.where(active[a:b], C[a:b], 0.0)  # the task-normalised criteria
        force = (g[:, 1] > significance) & (g[:, 1] > g[:, 0]) & (c[:, 1] > c[:, 0])
        position = ~force & ((c[:, 0] > significance) | (g[:, 0] > significance))
        votes[a:b] = np.where(force, 1, np.where(position, 0, -1))
        out[a:b] = (force.sum(axis=0) > position.sum(axis=0)).astype(int)
    return out, votes


def stiffness_modulation(crit: Criteria, frame_index: np.ndarray) -> np.ndarray:
    """Lambda (Eq. 6) per aligned sample (T, 3) in the frame chosen there, normalised to [0, 1]."""
    t = np.arange(crit.C.shape[-1])
    delta = crit.C[frame_index, 0, :, t] - crit.C[frame_index, 1, :, t]  # (T, 3)
    scale = max(float(np.abs(delta).max()), 1e-12)
    return 0.5 * (1.0 + delta / scale)


def segmentation_points(frame_index: np.ndarray, variable_index: np.ndarray, min_gap: int) -> list[int]:
    """Starts of the states: where the frame changes, and where a variable of interest changes
    unless that is within `min_gap` of the start, the end or another kept change of the variables
    of interest; then the end."""
    T = len(frame_index)
    frame_pts = [0] + [t for t in range(1, T) if frame_index[t] != frame_index[t - 1]]
    var_pts = [t for t in range(1, T) if (variable_index[t] != variable_index[t - 1]).any()]
    kept: list[int] = []
    for t in var_pts:
        if t >= min_gap and T - t >= min_gap and all(abs(t - p) >= min_gap for p in kept):
            kept.append(t)
    return sorted(set(frame_pts) | set(kept)) + [T]


def _absorb_short(states: list[SegmentedState], min_samples: int) -> list[SegmentedState]:
    """A state shorter than `min_samples` (a sliver between nearby changes of frame and variables,
    a third of `min_state_samples`) joins the
    neighbour with the same variables of interest, else the one with the same frame, else the
    previous one, taking that neighbour's constraints."""
    states = list(states)
    while len(states) > 1:
        short = [k for k, s in enumerate(states) if s.stop - s.start < min_samples]
        if not short:
            break
        k = min(short, key=lambda k: states[k].stop - states[k].start)
        s = states[k]
        neighbours = [j for j in (k - 1, k + 1) if 0 <= j < len(states)]
        j = next((j for j in neighbours if states[j].variables == s.variables),
                 next((j for j in neighbours if states[j].frame == s.frame), neighbours[0]))
        other = states[j]
        other.start, other.stop = min(other.start, s.start), max(other.stop, s.stop)
        del states[k]
    return states


def _reaches_merged(states: list[SegmentedState], ends: dict[int, float],
                    starts: dict[int, float]) -> list[SegmentedState]:
    """A position-only state whose demonstrations end farther apart (in its frame) than they start
    ends at no attractor: it is the first part of the next position-only state's reach, whose
    frame (the attractor's) it takes."""
    out: list[SegmentedState] = []
    for s in states:
        if out and all(v == "position" for v in out[-1].variables) and out[-1].variables == s.variables \
                and ends[id(out[-1])] > starts[id(out[-1])]:
            out[-1].stop = s.stop
            out[-1].frame = s.frame
            ends[id(out[-1])] = ends[id(s)]
            continue
        out.append(s)
    return out


def _merge_equal(states: list[SegmentedState]) -> list[SegmentedState]:
    """Neighbouring states with the same frame and variables of interest become one."""
    out: list[SegmentedState] = []
    for s in states:
        if out and out[-1].frame == s.frame and out[-1].variables == s.variables:
            out[-1].stop = s.stop
        else:
            out.append(s)
    return out


def refine_point(before: np.ndarray, after: np.ndarray, lo: int, hi: int) -> int:
    """The sample in [lo, hi] that best splits per-sample agreements: `before[t]` (sample t agrees
    with the earlier state) and `after[t]` (with the later one) counted on either side."""
    if hi <= lo:
        return lo
    b = np.concatenate([[0], np.cumsum(before[lo:hi])])
    a = np.concatenate([[0], np.cumsum(after[lo:hi][::-1])])[::-1]
    return lo + int(np.argmax(b + a))


def _refine(points: list[int], frame_votes: np.ndarray, variable_votes: np.ndarray,
            frame_index: np.ndarray, variable_index: np.ndarray, half: int) -> list[int]:
    """Move each interior point from its window boundary to the sample, within `half` of it and
    between its neighbours, where the per-sample votes change (the windows only say in which
    window a change happens)."""
    out = list(points)
    for k in range(1, len(points) - 1):
        p = points[k]
        before_f, after_f = frame_index[p - 1], frame_index[p]
        if before_f != after_f:
            before, after = frame_votes == before_f, frame_votes == after_f
        else:
            axes = variable_index[p - 1] != variable_index[p]
            before = (variable_votes[:, axes] == variable_index[p - 1, axes]).all(axis=1)
            after = (variable_votes[:, axes] == variable_index[p, axes]).all(axis=1)
        lo = max(out[k - 1] + 1, p - half)
        hi = min(points[k + 1] - 1, p + half)
        out[k] = refine_point(before.astype(int), after.astype(int), lo, hi)
    return out


def segment(demos: Sequence[DemoData], params: SegmentationParams | None = None) -> Segmentation:
    """Alg. 1: align, compute the criteria, extract frames, variables of interest, lambda, states."""
    params = params or SegmentationParams()
    _check(demos, params)
    frames = candidate_frames(demos)
    index_map, ref = align(demos, frames, params.dtw_step)
    signals = aligned_signals(demos, frames, index_map)
    T = index_map.shape[1]
    crit_f = criteria(signals, frames, params.frame_window)
    crit_v = criteria(signals, frames, params.variable_window)
    if params.adaptive:
        frame_starts = adaptive_windows(crit_f, params.adaptive_epsilon, params.adaptive_min_samples)
        variable_starts = adaptive_windows(crit_v, params.adaptive_epsilon, params.adaptive_min_samples)
    else:
        frame_starts = fixed_windows(T, params.frame_window)
        variable_starts = fixed_windows(T, params.variable_window)
    frame_index, frame_votes = vote_frames(crit_f, frame_starts, params.activity)
    variable_index, variable_votes = vote_variables(crit_v, frame_index, variable_starts,
                                                    params.activity, params.significance)
    lam = stiffness_modulation(crit_v, frame_index)
    points = segmentation_points(frame_index, variable_index, params.min_state_samples)
    points = _refine(points, frame_votes, variable_votes, frame_index, variable_index,
                     max(params.frame_window, params.variable_window) // 2)
    states: list[SegmentedState] = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        frame = _majority(frame_index[a:b], len(frames))
        edge = min(params.variable_window // 2, (b - a) // 3)  # windows straddling a boundary mix states
        votes = variable_votes[a + edge:b - edge]
        voi = tuple(VARIABLES[int((votes[:, d] == 1).sum() > (votes[:, d] == 0).sum())] for d in range(3))
        states.append(SegmentedState(len(states), a, b, frames[frame], voi, [], np.empty((0, 3))))
    states = _merge_equal(_absorb_short(states, params.min_state_samples // 3))
    for st in states:  # a reaching state is expressed in its attractor's frame
        if all(v == "position" for v in st.variables):
            ends = [float(signals[o, 0, :, st.stop - 1].var(axis=0).sum()) for o in range(len(frames))]
            st.frame = frames[int(np.argmin(ends))]
    states = _merge_equal(states)
    spread = {}
    for s in states:
        o = frames.index(s.frame)
        spread[id(s), 0] = float(np.sqrt(signals[o, 0, :, s.start].var(axis=0).sum()))
        spread[id(s), 1] = float(np.sqrt(signals[o, 0, :, s.stop - 1].var(axis=0).sum()))
    states = _merge_equal(_reaches_merged(states, {id(s): spread[id(s), 1] for s in states},
                                          {id(s): spread[id(s), 0] for s in states}))
    for k, s in enumerate(states):
        s.index = k
    for s in states:
        s.lambda_profile = lam[s.start:s.stop].copy()
        s.spans = [(int(round(index_map[i, s.start])),
                    int(round(index_map[i, s.stop - 1])) + 1) for i in range(len(demos))]
    for s, nxt in zip(states[:-1], states[1:], strict=True):  # spans tile each demonstration
        s.spans = [(a, nb) for (a, _), (nb, _) in zip(s.spans, nxt.spans, strict=True)]
    for i, demo in enumerate(demos):
        states[0].spans[i] = (0, states[0].spans[i][1])
        states[-1].spans[i] = (states[-1].spans[i][0], len(demo.x))
    return Segmentation(states, [s.start for s in states] + [T], frames, crit_f, crit_v, frame_index,
                        variable_index, lam, index_map, ref,
                        {"frame": list(frame_starts), "variable": list(variable_starts)})
