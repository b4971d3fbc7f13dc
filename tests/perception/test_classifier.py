"""The Gaussian classifier: fitting, rejection of unknown objects, file round trip."""

import numpy as np
import pytest

from perception.detection.classifier import FEATURE_NAMES, GaussianClassifier
from perception.detection.config import classifier_path

D = len(FEATURE_NAMES)


def _data(rng):
    centres = {"a": np.linspace(0.0, 1.0, D), "b": np.linspace(1.0, 0.0, D)}
    X, y = [], []
    for name, c in centres.items():
        X.append(c + rng.normal(scale=0.01, size=(20, D)))
        y += [name] * 20
    return np.concatenate(X), y, centres


def test_classifies_known_and_rejects_far_away_objects():
    X, y, centres = _data(np.random.default_rng(0))
    clf = GaussianClassifier.fit(X, y)
    assert clf.predict(centres["a"])[0] == "a" and clf.predict(centres["b"])[0] == "b"
    name, conf, _ = clf.predict(centres["a"])
    assert conf > 0.99
    assert clf.predict(np.full(D, 5.0))[0] == "unknown"
    # halfway between the classes is far from both (in units of the floored std): unknown too
    assert clf.predict(0.5 * (centres["a"] + centres["b"]))[0] == "unknown"


def test_file_round_trip_and_errors(tmp_path):
    X, y, centres = _data(np.random.default_rng(1))
    clf = GaussianClassifier.fit(X, y)
    back = GaussianClassifier.load(clf.save(tmp_path / "c.npz"))
    assert back.classes == clf.classes and np.allclose(back.mean, clf.mean) and np.allclose(back.std, clf.std)
    with pytest.raises(ValueError, match="not found"):
        GaussianClassifier.load(tmp_path / "none.npz")


def test_shipped_model_knows_the_four_vegetables():
    clf = GaussianClassifier.load(classifier_path("vegetables"))
    assert set(clf.classes) == {"potato", "cucumber", "carrot", "eggplant"}
    assert all(n >= 10 for n in clf.n_train)
