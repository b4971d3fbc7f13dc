"""Save and load trained models: one `.npz` file per model with a JSON header.

The header (stored as UTF-8 bytes under the key `header`, so loading never needs pickle) holds the
file format name and version, the model type, its dimensions and hyper-parameters, and the SHA-256
hash of the training data. `load_model` refuses a file of another format version or, when
`expected_type` is given, of another model type, with an error that says what was found.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from pathlib import Path

import numpy as np

FORMAT_NAME = "hybridtree-model"
FORMAT_VERSION = 1
_HEADER_KEY = "header"

# model_type -> "module:Class"; each class has `model_type`, `to_arrays()` and `from_arrays()`.
MODEL_TYPES = {
    "gmm": "skills.learning.gmm:GMM",
    "gmr": "skills.learning.gmr:GMR",
    "tpgmm": "skills.learning.tpgmm:TPGMM",
    "spd_gmm": "skills.learning.spd_gmm:ManifoldGMM",
    "tp_spd_gmm": "skills.learning.tp_spd_gmm:TPSPDGMM",
    "dmp": "skills.learning.dmp:DMP",
    "lpv_ds": "skills.learning.stable_ds:LPVDS",
    "coupled_ds": "skills.learning.state_models:CoupledDS",
    "frame_gmr": "skills.learning.state_models:FrameGMR",
    "stroke": "skills.learning.state_models:Stroke",
}


def data_hash(*arrays) -> str:
    """SHA-256 over the shapes and float64 bytes of the training arrays (order matters)."""
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=float))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _model_class(model_type: str):
    try:
        module, name = MODEL_TYPES[model_type].split(":")
    except KeyError:
        raise ValueError(f"unknown model type {model_type!r}; known types: {sorted(MODEL_TYPES)}") from None
    return getattr(importlib.import_module(module), name)


def save_model(model, path) -> Path:
    """Write `model` to `path` (.npz is appended if missing) and return the path written."""
    model_type = getattr(model, "model_type", None)
    if model_type not in MODEL_TYPES:
        raise ValueError(f"cannot save {type(model).__name__}: not a known model type {sorted(MODEL_TYPES)}")
    params, arrays = model.to_arrays()
    header = {
        "format": FORMAT_NAME,
        "format_version": FORMAT_VERSION,
        "model_type": model_type,
        "parameters": params,
        "training_data_sha256": getattr(model, "training_data_hash", None),
    }
    if _HEADER_KEY in arrays:
        raise ValueError(f"array name {_HEADER_KEY!r} is reserved for the file header")
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    blob = np.frombuffer(json.dumps(header, sort_keys=True).encode("utf-8"), dtype=np.uint8)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **{_HEADER_KEY: blob}, **{k: np.asarray(v) for k, v in arrays.items()})
    tmp.replace(path)
    return path


def read_header(path) -> dict:
    """The JSON header of a model file (raises ValueError if it is not one)."""
    with np.load(path, allow_pickle=False) as f:
        return _header(f, path)


def _header(f, path) -> dict:
    if _HEADER_KEY not in f.files:
        raise ValueError(f"{path}: not a {FORMAT_NAME} file (no '{_HEADER_KEY}' entry)")
    try:
        header = json.loads(f[_HEADER_KEY].tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: unreadable model header ({e})") from None
    if header.get("format") != FORMAT_NAME:
        raise ValueError(f"{path}: not a {FORMAT_NAME} file (format {header.get('format')!r})")
    return header


def load_model(path, expected_type: str | None = None):
    """Load a model saved by `save_model`; `expected_type` (e.g. "gmr") guards against mix-ups."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"model file {path} does not exist")
    with np.load(path, allow_pickle=False) as f:
        header = _header(f, path)
        version = header.get("format_version")
        if version != FORMAT_VERSION:
            raise ValueError(
                f"{path}: model file format version {version} is not supported (this version reads "
                f"{FORMAT_VERSION}); retrain the model or convert the file"
            )
        model_type = header.get("model_type")
        if expected_type is not None and model_type != expected_type:
            raise ValueError(
                f"{path}: holds a {model_type!r} model, but a {expected_type!r} model was expected"
            )
        arrays = {k: f[k] for k in f.files if k != _HEADER_KEY}
    model = _model_class(model_type).from_arrays(header["parameters"], arrays)
    model.training_data_hash = header.get("training_data_sha256")
    return model
