"""Frames of the shared-context renderer equal mujoco.Renderer's bit for bit."""

import mujoco
import numpy as np
import pytest

from sim.camera import MujocoCamera
from sim.offscreen import OffscreenRenderer
from sim.scene import build_scene


@pytest.fixture(scope="module")
def cutting_scene():
    scene = build_scene("cutting_vegetable", object_name="carrot")
    data = mujoco.MjData(scene.model)
    data.qpos[:7] = scene.preset.robot.q0
    mujoco.mj_forward(scene.model, data)
    return scene, data


def test_frames_equal_mujoco_renderer(cutting_scene):
    scene, data = cutting_scene
    preset = scene.preset.camera
    reference = mujoco.Renderer(scene.model, preset.height_px, preset.width_px)
    try:
        reference.update_scene(data, camera=preset.name)
        rgb = reference.render().copy()
        reference.enable_depth_rendering()
        reference.update_scene(data, camera=preset.name)
        depth = reference.render().copy()
    finally:
        reference.close()
    declared = scene.model.vis.global_.offwidth, scene.model.vis.global_.offheight
    for _ in range(2):  # a second renderer on the same shared context draws the same frames
        ours = OffscreenRenderer(scene.model, preset.height_px, preset.width_px)
        # its buffer has the frame's size; the model keeps its declared offscreen size
        assert (scene.model.vis.global_.offwidth, scene.model.vis.global_.offheight) == declared
        try:
            np.testing.assert_array_equal(ours.rgb(data, preset.name), rgb)
            np.testing.assert_array_equal(ours.depth(data, preset.name), depth)
            np.testing.assert_array_equal(ours.rgb(data, preset.name), rgb)  # depth flags restored
        finally:
            ours.close()


def test_camera_errors_are_clear(cutting_scene):
    scene, data = cutting_scene
    preset = scene.preset.camera
    ours = OffscreenRenderer(scene.model, preset.height_px, preset.width_px)
    with pytest.raises(ValueError, match="no camera 'nowhere'"):
        ours.rgb(data, "nowhere")
    ours.close()
    with pytest.raises(RuntimeError, match="after close"):
        ours.rgb(data, preset.name)
    with pytest.raises(ValueError, match="exceeds the model's offscreen framebuffer"):
        OffscreenRenderer(scene.model, 100_000, 640)
    cam = MujocoCamera(scene.model, data, preset)
    assert cam.rgb().shape == (preset.height_px, preset.width_px, 3)
    cam.close()
