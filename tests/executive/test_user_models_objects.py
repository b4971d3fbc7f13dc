"""Models and objects where users keep them: `model:` as a file path, `--models DIR` searched first,
and an object file with a new name that says which `kind:` of object the scene places."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from executive.cli import main
from executive.errors import ValidationError
from executive.loader import load_tree
from skills.model_store import model_store

ROOT = Path(__file__).resolve().parents[2]
MODELS = model_store().folders["cutting"]


def _tree(tmp_path: Path, model: str) -> Path:
    tree = tmp_path / "t.yaml"
    tree.write_text("scene: cutting_vegetable\ninputs: [target]\nroot:\n"
                    f"  saw: {{target: target, model: {model}}}\n")
    return tree


@pytest.fixture
def user_models(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    for part in ("position", "stiffness"):
        shutil.copy(MODELS / f"carrot_saw_{part}.npz", folder / f"my_saw_{part}.npz")
    yield folder
    model_store().search_first([])


def test_a_model_given_by_path(tmp_path, user_models, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for given in ("./mine/my_saw", str(user_models / "my_saw"), "mine/my_saw_position.npz"):
        doc = load_tree(_tree(tmp_path, given))
        assert doc.root.values["model"] == str(user_models / "my_saw")
    assert model_store().path(doc.root.values["model"] + "_stiffness") == user_models / "my_saw_stiffness.npz"


def test_a_missing_model_file_is_reported_with_its_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValidationError) as caught:
        load_tree(_tree(tmp_path, "./nowhere/saw"))
    (problem,) = caught.value.problems
    assert (problem.loc.line, "no model file") == (4, problem.message.split(": ", 1)[1][:13])
    assert "nowhere/saw_position.npz" in problem.message and "nowhere/saw_stiffness.npz" in problem.message


def test_models_folder_is_searched_first(tmp_path, user_models, capsys):
    tree = _tree(tmp_path, "cutting/my_saw")
    assert main(["validate", str(tree)]) == 1
    assert "unknown model 'cutting/my_saw'" in capsys.readouterr().err
    assert main(["validate", str(tree), "--models", str(user_models)]) == 0
    assert model_store().path("cutting/my_saw_position") == user_models / "my_saw_position.npz"
    assert model_store().path("cutting/saw_position") == MODELS / "saw_position.npz"  # not shadowed
    assert main(["validate", str(tree), "--models", str(tmp_path / "none")]) == 2


def _cutting_copy(tmp_path: Path, object_text: str) -> Path:
    shutil.copy(ROOT / "trees" / "cutting.yaml", tmp_path / "cutting.yaml")
    (tmp_path / "objects").mkdir()
    (tmp_path / "objects" / "long_carrot.yaml").write_text(object_text)
    return tmp_path / "cutting.yaml"


def test_an_object_variant_names_its_kind(tmp_path):
    text = (ROOT / "trees" / "objects" / "carrot.yaml").read_text() + "kind: carrot\n"
    doc = load_tree(_cutting_copy(tmp_path, text), "long_carrot")
    assert (doc.object_name, doc.object_kind, doc.scene_object) == ("long_carrot", "carrot", "carrot")


def test_an_unknown_kind_is_reported_at_the_kind(tmp_path):
    with pytest.raises(ValidationError) as caught:
        load_tree(_cutting_copy(tmp_path, "description: x\nkind: carot\n"), "long_carrot")
    (problem,) = caught.value.problems
    assert (problem.loc.line, problem.loc.col) == (2, 7)
    assert "cannot place objects of kind 'carot'" in problem.message
    assert "did you mean 'carrot'" in problem.hint


def test_a_variant_without_kind_says_how_to_name_it(tmp_path):
    with pytest.raises(ValidationError) as caught:
        load_tree(_cutting_copy(tmp_path, "description: x\n"), "long_carrot")
    assert "add `kind: KIND` to the object file" in caught.value.problems[0].hint
