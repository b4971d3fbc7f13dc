"""Rendering test setup for perception: headless GL, and scene presets written per test."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import shutil  # noqa: E402

import pytest  # noqa: E402
import yaml  # noqa: E402


@pytest.fixture
def scene_with(tmp_path, monkeypatch):
    """Write a scene preset `test_scene` = cutting_vegetable with the given objects on the board
    (after table, board and tool marker), and point the scene loader at it."""
    import sim.scene
    import sim.tasks

    files = sim.scene.scene_files()
    d = tmp_path / "scenes"
    d.mkdir()
    for f in files.values():
        shutil.copy(f, d)

    def make(objects: list[dict]) -> str:
        preset = yaml.safe_load(files["cutting_vegetable"].read_text())
        preset["name"] = "test_scene"
        preset["objects"] = [o for o in preset["objects"] if o["type"] != "vegetable"] + objects
        (d / "test_scene.yaml").write_text(yaml.safe_dump(preset))
        return "test_scene"

    monkeypatch.setattr(sim.tasks, "scene_dirs", lambda: [d])
    return make
