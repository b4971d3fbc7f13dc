"""Model files: round trip, refusal of other types and versions."""

import json

import numpy as np
import pytest

from skills.learning.gmm import GMM, EMParams
from skills.learning.gmr import GMR
from skills.learning.io import FORMAT_VERSION, load_model, read_header, save_model


def _model():
    t = np.linspace(0, 1, 200)
    return GMM.fit(np.c_[t, np.sin(3 * t)], EMParams(3, init="time"))


def test_round_trip_keeps_predictions_and_header(tmp_path):
    gmm = _model()
    path = save_model(GMR(gmm, [0]), tmp_path / "task" / "reg")
    assert path.name == "reg.npz"
    header = read_header(path)
    assert header["model_type"] == "gmr" and header["format_version"] == FORMAT_VERSION
    assert header["parameters"]["n_components"] == 3 and header["parameters"]["em"]["init"] == "time"
    assert header["training_data_sha256"] == gmm.training_data_hash and len(gmm.training_data_hash) == 64
    loaded = load_model(path, expected_type="gmr")
    q = np.linspace(0, 1, 11)[:, None]
    np.testing.assert_array_equal(loaded.predict(q), GMR(gmm, [0]).predict(q))


def test_wrong_type_is_refused(tmp_path):
    path = save_model(_model(), tmp_path / "g.npz")
    with pytest.raises(ValueError, match="holds a 'gmm' model, but a 'dmp' model was expected"):
        load_model(path, expected_type="dmp")


def test_other_version_and_foreign_files_are_refused(tmp_path):
    path = save_model(_model(), tmp_path / "g.npz")
    with np.load(path) as f:
        arrays = {k: f[k] for k in f.files}
    header = json.loads(arrays["header"].tobytes())
    header["format_version"] = FORMAT_VERSION + 1
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    np.savez(tmp_path / "future.npz", **arrays)
    with pytest.raises(ValueError, match="format version 2 is not supported"):
        load_model(tmp_path / "future.npz")
    np.savez(tmp_path / "plain.npz", a=np.zeros(3))
    with pytest.raises(ValueError, match="not a hybridtree-model file"):
        load_model(tmp_path / "plain.npz")
    with pytest.raises(FileNotFoundError):
        load_model(tmp_path / "missing.npz")
