"""Scene presets, the object registry and the rendered RGB-D camera."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sim.camera import MujocoCamera  # noqa: E402
from sim.objects import BuildContext, build_object, object_types  # noqa: E402
from sim.scene import build_scene, load_preset, scene_names  # noqa: E402


def test_presets_listed_and_unknown_scene_is_a_clear_error():
    assert {"cutting_board", "table"} <= set(scene_names())
    with pytest.raises(ValueError, match="known scenes: .*cutting_board"):
        load_preset("no_such_scene")


def test_object_registry_rejects_unknown_types_and_keys():
    assert {"table", "board", "box"} <= set(object_types())
    ctx = BuildContext(spec=mujoco.MjSpec())
    with pytest.raises(ValueError, match="unknown object type 'teapot'"):
        build_object(ctx, {"type": "teapot"}, "here")
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['colour'\]"):
        build_object(ctx, {"type": "board", "colour": "red"}, "here")


@pytest.fixture(scope="module")
def camera_scene():
    scene = build_scene("cutting_board")
    data = mujoco.MjData(scene.model)
    data.qpos[:7] = scene.preset.robot.q0
    mujoco.mj_forward(scene.model, data)
    cam = MujocoCamera(scene.model, data, scene.preset.camera)
    yield scene, cam
    cam.close()


def test_camera_intrinsics_are_realistic(camera_scene):
    _, cam = camera_scene
    k = cam.intrinsics
    assert (k.width_px, k.height_px) == (640, 480)
    assert k.fx_px == pytest.approx(615.0) and k.fy_px == pytest.approx(615.0)


def test_depth_backprojects_onto_the_board(camera_scene):
    scene, cam = camera_scene
    rgb, depth = cam.rgb(), cam.depth_m()
    assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8
    assert depth.shape == (480, 640)
    top = scene.info["board.top_center_m"]
    half = scene.info["board.half_extent_xy_m"]
    T = cam.T_base_camera
    K = cam.intrinsics.K
    # project points well inside the board, read depth there, back-project to the base frame
    for dx, dy in [(0.0, 0.0), (0.1, 0.08), (-0.12, -0.1)]:
        p = top + np.array([dx, dy, 0.0])
        pc = np.linalg.inv(T) @ np.r_[p, 1.0]
        uv = (K @ pc[:3])[:2] / pc[2]
        u, v = int(round(uv[0])), int(round(uv[1]))
        z = depth[v, u]
        ray = np.linalg.solve(K, np.array([u, v, 1.0]))
        back = T[:3, :3] @ (ray * z) + T[:3, 3]
        assert abs(back[2] - top[2]) < 1.5e-3
        assert np.all(np.abs(back[:2] - top[:2]) < half)
    # the board is lighter than the table around it
    pc = np.linalg.inv(T) @ np.r_[top, 1.0]
    u, v = ((K @ pc[:3])[:2] / pc[2]).round().astype(int)
    assert rgb[v, u].astype(int).sum() > rgb[v, 5].astype(int).sum()


@pytest.mark.parametrize("name", scene_names())
def test_every_preset_builds_and_holds_still(name):
    from sim.session import open_session

    session = open_session(name, seed=2)
    start = session.robot.state().tool_position_m
    session.robot.advance(0.2)
    state = session.robot.state()
    assert np.all(np.isfinite(state.q))
    assert np.linalg.norm(state.tool_position_m - start) < 1e-3
    session.close()
