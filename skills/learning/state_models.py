"""The models of segmented states (paper 003 Sec. III-B, Table I), learned in each state's frame.

- `CoupledDS` (reaching, position the variable of interest on every axis): a time-invariant,
  globally stable position DS x_dot = f(x) (`stable_ds.LPVDS`) with its attractor at the mean of
  the demonstrations' positions at the state's end, plus the orientation coupled to it. Coupling
  (documented simplification of the paper's CDS): the orientation is a GMR function of the
  position DS's progress, gamma(x) = |x - x*| (the distance left to the attractor), giving the
  rotation vector from the attractor's orientation; at the attractor it is the attractor's
  orientation, so position and orientation arrive together and a pushed position drags the
  orientation along, as in the CDS.
- `FrameGMR` (force F = f(x) on the force axes, lambda = f(x) on every axis): a GMR with its
  input the position along the state's pass axis (the position axis of interest that moves most,
  as the paper chooses for the grating force) and named output axes of the state's frame.
- `Stroke` (a contact state's repeated passes): the two attractors of a pass (its start, "top",
  and its end, "bottom", mean over the demonstrated passes), the pass and return durations, the
  lift between passes and the demonstrated number of passes. The position on the non-force axes
  follows the stroke; the force axes are force-controlled.

`fit_state_models` fits them all from demonstrations and a `segmentation.Segmentation`.
numpy/scipy only.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.io import data_hash
from skills.learning.segmentation import DemoData, Segmentation, SegmentedState, in_frame
from skills.learning.stable_ds import LPVDS, LPVDSParams

CONTACT_FRACTION = 0.3
"""A sample is in contact when the force on the force axes exceeds this fraction of the state's
90th-percentile force."""


def _nest(prefix: str, header: dict, arrays: dict) -> tuple[dict, dict]:
    return header, {f"{prefix}{k}": v for k, v in arrays.items()}


def _unnest(prefix: str, arrays: dict) -> dict:
    return {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}


class CoupledDS:
    """Position DS (LPV-DS, in the frame's coordinates) with the orientation coupled to its
    progress: R(x) = R* exp([r(|x - x*|)]), r from a GMR (None: the attractor's orientation)."""

    model_type = "coupled_ds"

    def __init__(self, ds: LPVDS, attractor_rotation, orientation: GMR | None = None,
                 frame: str = "base"):
        self.ds = ds
        self.attractor_rotation = np.asarray(attractor_rotation, float)
        self.orientation_gmr = orientation
        self.frame = frame
        self.training_data_hash: str | None = ds.training_data_hash

    @property
    def attractor(self) -> np.ndarray:
        return self.ds.attractor

    def velocity(self, x) -> np.ndarray:
        """f(x) (m/s, frame coordinates) at one position (3,)."""
        return self.ds._velocity(np.asarray(x, float).reshape(1, -1))[0]

    def rotation(self, x) -> np.ndarray:
        """Desired tool rotation (3x3, in the frame) at position x (frame coordinates)."""
        if self.orientation_gmr is None:
            return self.attractor_rotation.copy()
        d = float(np.linalg.norm(np.asarray(x, float) - self.attractor))
        r = self.orientation_gmr.predict_one(np.array([d]))
        return self.attractor_rotation @ Rotation.from_rotvec(r).as_matrix()

    def to_arrays(self):
        ds_header, ds_arrays = self.ds.to_arrays()
        header = {"frame": self.frame, "ds": ds_header, "orientation": None}
        arrays = {f"ds_{k}": v for k, v in ds_arrays.items()}
        arrays["attractor_rotation"] = self.attractor_rotation
        if self.orientation_gmr is not None:
            g_header, g_arrays = self.orientation_gmr.to_arrays()
            header["orientation"] = g_header
            arrays.update({f"ori_{k}": v for k, v in g_arrays.items()})
        return header, arrays

    @classmethod
    def from_arrays(cls, header, arrays):
        ds = LPVDS.from_arrays(header["ds"], _unnest("ds_", arrays))
        ori = None
        if header.get("orientation") is not None:
            ori = GMR.from_arrays(header["orientation"], _unnest("ori_", arrays))
        return cls(ds, arrays["attractor_rotation"], ori, header.get("frame", "base"))


class FrameGMR:
    """y = E[y | x_in]: inputs are positions on `input_axes` of the state's frame, outputs the
    quantity `output` ("force" N, or "lambda") on `output_axes` of that frame."""

    model_type = "frame_gmr"

    def __init__(self, gmr: GMR, input_axes, output_axes, output: str, frame: str = "base",
                 clip: tuple[float, float] | None = None):
        self.gmr = gmr
        self.input_axes = tuple(int(a) for a in input_axes)
        self.output_axes = tuple(int(a) for a in output_axes)
        self.output = output
        self.frame = frame
        self.clip = None if clip is None else (float(clip[0]), float(clip[1]))
        self.training_data_hash = gmr.training_data_hash

    def predict_one(self, x_frame) -> np.ndarray:
        """Outputs (len(output_axes),) at a position (3,) in the frame's coordinates."""
        x = np.asarray(x_frame, float)[list(self.input_axes)]
        y = self.gmr.predict_one(x)
        return y if self.clip is None else np.clip(y, *self.clip)

    def to_arrays(self):
        header, arrays = self.gmr.to_arrays()
        return {"gmr": header, "input_axes": list(self.input_axes), "output_axes": list(self.output_axes),
                "output": self.output, "frame": self.frame,
                "clip": None if self.clip is None else list(self.clip)}, arrays

    @classmethod
    def from_arrays(cls, header, arrays):
        return cls(GMR.from_arrays(header["gmr"], arrays), header["input_axes"], header["output_axes"],
                   header["output"], header.get("frame", "base"), header.get("clip"))


@dataclass
class Stroke:
    """A contact state's passes, in its frame: from `top` to `bottom` in `stroke_duration_s`, lift
    by `lift_m` along the force axes, back to the top in `return_duration_s`; `passes` per
    demonstration; `contact_force_N` the median force in contact on the force axes; `rotation`
    the mean tool orientation in contact (3x3, in the frame)."""

    top: np.ndarray
    bottom: np.ndarray
    stroke_duration_s: float
    return_duration_s: float
    lift_m: float
    passes: int
    force_axes: tuple[int, ...]
    pass_axis: int
    contact_force_N: float
    frame: str = "base"
    rotation: np.ndarray | None = None
    training_data_hash: str | None = None

    model_type = "stroke"

    def to_arrays(self):
        header = {"stroke_duration_s": self.stroke_duration_s, "return_duration_s": self.return_duration_s,
                  "lift_m": self.lift_m, "passes": self.passes, "force_axes": list(self.force_axes),
                  "pass_axis": self.pass_axis, "contact_force_N": self.contact_force_N,
                  "frame": self.frame}
        arrays = {"top": np.asarray(self.top, float), "bottom": np.asarray(self.bottom, float)}
        if self.rotation is not None:
            arrays["rotation"] = np.asarray(self.rotation, float)
        return header, arrays

    @classmethod
    def from_arrays(cls, header, arrays):
        return cls(arrays["top"], arrays["bottom"], float(header["stroke_duration_s"]),
                   float(header["return_duration_s"]), float(header["lift_m"]), int(header["passes"]),
                   tuple(header["force_axes"]), int(header["pass_axis"]), float(header["contact_force_N"]),
                   header.get("frame", "base"), arrays.get("rotation"))


@dataclass
class StateModels:
    """What one state is played from: `kind` "reach" (no force axis) or "contact"; the models
    (`reach`: CoupledDS; `contact`: Stroke, force FrameGMR, lambda FrameGMR) and the lambda the
    state's stiffness is scaled by on average (per frame axis)."""

    state: SegmentedState
    kind: str
    models: dict
    lambda_mean: np.ndarray


# ----- fitting ------------------------------------------------------------------------------------
def _rotations(demo_q: np.ndarray | None, n: int) -> np.ndarray:
    if demo_q is None:
        return np.tile(np.eye(3), (n, 1, 1))
    q = np.asarray(demo_q, float)
    return Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()


def mean_rotation(Rs: np.ndarray) -> np.ndarray:
    """Chordal mean of rotations (N, 3, 3): the proper rotation nearest their arithmetic mean."""
    U, _, Vt = np.linalg.svd(np.mean(Rs, axis=0))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def fit_coupled_ds(positions: Sequence[np.ndarray], rotations: Sequence[np.ndarray], dt_s: float,
                   frame: str, n_components: int = 4, step: int = 5, seed: int = 0,
                   margin: float = 1.0) -> CoupledDS:
    """The reaching model from per-demonstration positions (T_i, 3) and rotations (T_i, 3, 3) in the
    frame; the attractor is the mean final position (the paper's avg_N x(t_s)). margin: the
    guaranteed contraction rate as a fraction of the demonstrated one (`LPVDSParams.margin`); 1.0
    because people slow down long before they arrive: on the simulated grating reaches a margin of
    0.3 arrives (within 5 mm) after 3.3 demonstration durations, 1.0 after 2.3, for a velocity RMSE
    of 0.13 instead of 0.10 m/s."""
    pos = [np.asarray(p, float)[::step] for p in positions]
    vel = [np.gradient(p, dt_s * step, axis=0) for p in pos]
    attractor = np.mean([p[-1] for p in pos], axis=0)
    K = max(1, min(n_components, sum(len(p) for p in pos) // 20))
    ds = LPVDS.fit(pos, vel, attractor, LPVDSParams(n_components=K, margin=margin, seed=seed))
    R_star = mean_rotation(np.array([np.asarray(r)[-1] for r in rotations]))
    d, rv = [], []
    for p, Rs in zip(pos, rotations, strict=True):
        Rs = np.asarray(Rs)[::step]
        d.append(np.linalg.norm(p - attractor, axis=1))
        rv.append(Rotation.from_matrix(np.einsum("ji,njk->nik", R_star, Rs)).as_rotvec())
    X = np.column_stack([np.concatenate(d), np.vstack(rv)])
    ori = None
    if np.abs(X[:, 1:]).max() > 1e-3:  # the orientation changes during the reach
        ori = GMR(GMM.fit(X, EMParams(min(3, len(X) // 10 or 1), seed=seed)), [0])
    model = CoupledDS(ds, R_star, ori, frame)
    model.training_data_hash = data_hash(np.vstack(pos))
    return model


def fit_frame_gmr(inputs: np.ndarray, outputs: np.ndarray, input_axes, output_axes, output: str,
                  frame: str, n_components: int = 5, seed: int = 0,
                  clip: tuple[float, float] | None = None) -> FrameGMR:
    X = np.column_stack([inputs, outputs])
    K = max(1, min(n_components, len(X) // 20))
    gmm = GMM.fit(X, EMParams(K, seed=seed))
    n_in = np.atleast_2d(inputs.T).shape[0] if inputs.ndim > 1 else 1
    return FrameGMR(GMR(gmm, list(range(n_in))), input_axes, output_axes, output, frame, clip)


def _intervals(mask: np.ndarray, min_len: int) -> list[tuple[int, int]]:
    edges = np.diff(np.r_[0, mask.astype(int), 0])
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True) if b - a >= min_len]


def fit_state_models(demos: Sequence[DemoData], rotations: Sequence[np.ndarray | None],
                     seg: Segmentation, dt_s: float, seed: int = 0) -> list[StateModels]:
    """Fit each state's models (Table I) from the demonstrations' samples in its spans.

    rotations: per demonstration its tool orientations as quaternions w x y z (T, 4), or None."""
    out = []
    for state in seg.states:
        frame = state.frame
        pos, rots, forces = [], [], []
        for i, demo in enumerate(demos):
            a, b = state.spans[i]
            x, F = in_frame(demo, frame)
            R_all = _rotations(rotations[i], len(demo.x))
            R_frame = np.eye(3) if frame == "base" else np.asarray(demo.frames[frame][0], float)
            pos.append(np.asarray(x, float)[a:b])
            forces.append(np.asarray(F, float)[a:b])
            rots.append(np.einsum("ji,njk->nik", R_frame, R_all[a:b]))
        lam_mean = state.lambda_profile.mean(axis=0)
        if not state.force_axes:
            ds = fit_coupled_ds(pos, rots, dt_s, frame, seed=seed)
            out.append(StateModels(state, "reach", {"ds": ds}, lam_mean))
            continue
        out.append(_fit_contact(state, pos, forces, rots, dt_s, seed, lam_mean, seg))
    return out


def _fit_contact(state, pos, forces, rots, dt_s, seed, lam_mean, seg) -> StateModels:
    frame, force_axes = state.frame, state.force_axes
    position_axes = [d for d in range(3) if d not in force_axes]
    P, Fs = np.vstack(pos), np.vstack(forces)
    f_normal = Fs[:, force_axes].sum(axis=1) if len(force_axes) > 1 else Fs[:, force_axes[0]]
    sign = 1.0 if np.median(f_normal[np.abs(f_normal) > np.percentile(np.abs(f_normal), 50)]) >= 0 else -1.0
    level = CONTACT_FRACTION * np.percentile(sign * f_normal, 90)
    pass_axis = position_axes[int(np.argmax(P[:, position_axes].var(axis=0)))] if position_axes else 0
    tops, bottoms, strokes, returns, lifts, counts, contact = [], [], [], [], [], [], []
    xs, fs, in_contact = [], [], []
    for p, F, Rs in zip(pos, forces, rots, strict=True):
        fn = sign * (F[:, force_axes].sum(axis=1))
        passes = _intervals(fn > level, int(0.3 / dt_s))
        counts.append(len(passes))
        for k, (a, b) in enumerate(passes):
            tops.append(p[a])
            bottoms.append(p[b - 1])
            strokes.append((b - a) * dt_s)
            contact.append(np.median(fn[a:b]))
            xs.append(p[a:b, pass_axis])
            in_contact.append(Rs[a:b])
            fs.append(F[a:b][:, force_axes])
            if k + 1 < len(passes):
                nxt = passes[k + 1][0]
                returns.append((nxt - b) * dt_s)
                lift = (p[b:nxt, force_axes] - p[b - 1, force_axes]) * sign
                lifts.append(float(lift.max()) if lift.size else 0.0)
    if not tops:
        raise ValueError(f"state {state.index} ({frame}): force is of interest but no pass in contact was "
                         f"found (force above {level:.2f} N for 0.3 s); check the demonstrations' forces")
    stroke = Stroke(np.mean(tops, axis=0), np.mean(bottoms, axis=0), float(np.median(strokes)),
                    float(np.median(returns)) if returns else 1.0,
                    float(np.median(lifts)) if lifts else 0.01, int(np.median(counts)), tuple(force_axes),
                    int(pass_axis), float(np.median(contact)), frame, mean_rotation(np.vstack(in_contact)))
    stroke.training_data_hash = data_hash(P)
    X_in, F_out = np.concatenate(xs), np.vstack(fs)
    force = fit_frame_gmr(X_in, F_out, [pass_axis], force_axes, "force", frame, seed=seed)
    # lambda along the pass: the aligned lambda profile against the aligned pass coordinate
    t0, t1 = state.start, state.stop
    ref = seg.reference
    k = np.arange(t0, t1)
    s_ref = np.asarray(pos[ref], float)[:, pass_axis]
    idx = np.clip(np.round(seg.index_map[ref, k]).astype(int) - state.spans[ref][0], 0, len(s_ref) - 1)
    lam = fit_frame_gmr(s_ref[idx], state.lambda_profile, [pass_axis], [0, 1, 2], "lambda", frame,
                        n_components=3, seed=seed, clip=(0.0, 1.0))
    return StateModels(state, "contact", {"stroke": stroke, "force": force, "lambda": lam}, lam_mean)


def describe(models: StateModels) -> str:
    """One line for logs and YAML comments."""
    s = models.state
    return json.dumps({"frame": s.frame, "variables": list(s.variables), "kind": models.kind,
                       "lambda_mean": [round(float(v), 2) for v in models.lambda_mean]})
