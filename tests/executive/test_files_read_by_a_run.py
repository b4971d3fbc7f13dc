"""Files a run reads are checked by validation: the calibration file (intrinsics positive, image size
whole numbers, extrinsics a rotation) and the scene preset (every field typed, finite, in range), each
problem at the file's own line and column; and a run whose simulator record contradicts the tree's
SUCCESS says so in report.json."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from executive.clock import ManualClock
from executive.errors import ValidationError
from executive.execute import execute
from executive.loader import load_tree

ROOT = Path(__file__).resolve().parents[2]
SHIPPED_CALIBRATION = ROOT / "perception" / "calibration" / "cutting_vegetable.yaml"


def _cutting_with_calibration(tmp_path: Path, calibration_text: str) -> Path:
    (tmp_path / "cal.yaml").write_text(calibration_text)
    shutil.copytree(ROOT / "trees" / "objects", tmp_path / "objects")
    text = (ROOT / "trees" / "cutting.yaml").read_text().replace(
        "- detect: {target: any, out: target}",
        f"- detect: {{target: any, out: target, calibration: {tmp_path / 'cal.yaml'}}}")
    tree = tmp_path / "cutting.yaml"
    tree.write_text(text)
    return tree


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


@pytest.mark.parametrize(("old", "new", "message"), [
    ("fx_px: 615.0", "fx_px: -615", "intrinsics.fx_px (focal length) must be a positive number"),
    ("fy_px: 615.0", "fy_px: .nan", "intrinsics.fy_px (focal length) must be a positive number"),
    ("width_px: 640", "width_px: '640'", "intrinsics.width_px must be a positive whole number"),
    ("height_px: 480", "height_px: 480.5", "intrinsics.height_px must be a positive whole number"),
    ("cx_px: 319.5", "cx_px: 9000", "intrinsics.cx_px = 9000 lies outside the image"),
])
def test_an_implausible_calibration_is_refused_at_its_line(tmp_path, old, new, message):
    text = SHIPPED_CALIBRATION.read_text().replace(old, new)
    tree = _cutting_with_calibration(tmp_path, text)
    with pytest.raises(ValidationError) as err:
        load_tree(tree, "carrot")
    line = _line_of(text, new)
    located = [p for p in err.value.problems if p.loc.file.endswith("cal.yaml") and message in p.message]
    assert located and located[0].loc.line == line, err.value


def test_a_calibration_whose_rotation_is_not_a_rotation_is_refused(tmp_path):
    text = SHIPPED_CALIBRATION.read_text().replace("- 0.28270110746628097", "- 2.8270110746628097", 1)
    tree = _cutting_with_calibration(tmp_path, text)
    with pytest.raises(ValidationError, match="T_robot_camera.rotation_wxyz is not a rotation"):
        load_tree(tree, "carrot")


def test_a_calibration_path_that_is_a_folder_says_so(tmp_path):
    tree = _cutting_with_calibration(tmp_path, "")
    (tmp_path / "cal.yaml").unlink()
    (tmp_path / "cal.yaml").mkdir()
    with pytest.raises(ValidationError, match="is not a regular file"):
        load_tree(tree, "carrot")


def test_the_shipped_calibration_and_scenes_are_plausible():
    from sim.scene import scene_names, scene_problems

    for name in scene_names():
        assert scene_problems(name)[1] == [], name
    load_tree(ROOT / "trees" / "cutting.yaml", "carrot")


@pytest.mark.parametrize(("old", "new", "message"), [
    ("width_px: 640", "width_px: '640'", "width_px must be a whole number"),
    ("force_noise_N: 0.1", "force_noise_N: -0.1", "force_noise_N is a standard deviation and must be >= 0"),
    ("center_xy_m: [0.35, 0.0]", "center_xy_m: [.nan, 0.0]", "center_xy_m must be a list of finite numbers"),
    ("fx_px: 615.0", "fx_px: 0", "fx_px must be positive"),
])
def test_an_implausible_scene_is_refused_at_its_line(tmp_path, monkeypatch, old, new, message):
    import sim.scene

    shipped = sim.scene.scene_files()
    text = shipped["cutting_vegetable"].read_text().replace(old, new)
    assert new in text
    scene = tmp_path / "cutting_vegetable.yaml"
    scene.write_text(text)
    monkeypatch.setattr(sim.scene, "scene_files", lambda: {**shipped, "cutting_vegetable": scene})
    with pytest.raises(ValidationError) as err:
        load_tree(ROOT / "trees" / "cutting.yaml", "carrot")
    located = [p for p in err.value.problems if p.loc.file == str(scene) and message in p.message]
    assert located and located[0].loc.line == _line_of(text, new), err.value


def _report(tmp_path: Path, record: dict) -> dict:
    tree = tmp_path / "tree.yaml"
    tree.write_text("name: quick\nroot: succeed\n")
    execute(load_tree(tree), robot=None, clock=ManualClock(), out_dir=str(tmp_path / "out"),
            ground_truth=lambda: record)
    return json.loads((tmp_path / "out" / "report.json").read_text())


def test_a_success_the_simulator_contradicts_is_a_warning_in_the_report(tmp_path):
    report = _report(tmp_path, {"cut_through": False, "cut_fraction": 0.0})
    assert report["status"] == "SUCCESS"
    assert report["warnings"] == [
        "the tree reported SUCCESS, but the simulator's cut is not through (cut_fraction 0)"]


def test_a_success_the_simulator_confirms_has_no_warnings(tmp_path):
    assert "warnings" not in _report(tmp_path, {"cut_through": True, "cut_fraction": 1.0})


@pytest.mark.parametrize("damage", ["truncated", "random_bytes", "other_type"])
def test_validate_opens_the_model_files(tmp_path, monkeypatch, damage):
    import numpy as np

    import skills.model_store as store_module

    models = tmp_path / "models"
    shutil.copytree(ROOT / "skills" / "cutting" / "models", models)
    target = models / "saw_position.npz"
    if damage == "truncated":
        target.write_bytes(target.read_bytes()[:200])
    elif damage == "random_bytes":
        target.write_bytes(np.random.default_rng(0).bytes(4000))
    else:
        shutil.copy(models / "saw_stiffness.npz", target)  # a stiffness model where a position one belongs
    monkeypatch.setattr(store_module, "model_store", lambda: store_module.ModelStore({"cutting": models}))
    with pytest.raises(ValidationError) as err:
        load_tree(ROOT / "trees" / "cutting.yaml", "carrot")
    text = str(err.value)
    assert "saw_position.npz" in text, text
    assert ("cannot be loaded" in text) and ("tpgmm" in text if damage == "other_type" else True), text
