"""`MujocoCamera`: the scene's fixed RGB-D camera rendered offscreen (headless with MUJOCO_GL=egl)."""

from __future__ import annotations

import mujoco
import numpy as np

from perception.camera import Camera, CameraIntrinsics
from sim.offscreen import OffscreenRenderer
from sim.scene import CameraPreset


class MujocoCamera(Camera):
    """RGB and metric depth of a fixed MuJoCo camera, with OpenCV-convention intrinsics/extrinsics.

    Depth is the distance along the optical axis in metres; pixels that see nothing are inf.
    The principal point is the image centre in OpenCV pixel coordinates ((W - 1) / 2, (H - 1) / 2).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, preset: CameraPreset) -> None:
        self._model = model
        self._data = data
        self.preset = preset
        self.name = preset.name
        self.intrinsics = CameraIntrinsics(
            width_px=preset.width_px,
            height_px=preset.height_px,
            fx_px=preset.fx_px,
            fy_px=preset.fy_px,
            cx_px=(preset.width_px - 1) / 2.0,
            cy_px=(preset.height_px - 1) / 2.0,
        )
        self._renderer: OffscreenRenderer | None = None

    @property
    def T_base_camera(self) -> np.ndarray:
        """4x4 pose of the camera (OpenCV axes) in the robot base frame."""
        cam = self._model.camera(self.name)  # a fixed camera on the world body
        R_mj = np.zeros(9)
        mujoco.mju_quat2Mat(R_mj, self._model.cam_quat[cam.id])
        T = np.eye(4)
        T[:3, :3] = R_mj.reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = self._model.cam_pos[cam.id]
        return T

    def extrinsics(self) -> np.ndarray:
        """Same as `T_base_camera`: camera-to-base transform (x_base = T @ x_camera)."""
        return self.T_base_camera

    def _frames(self) -> OffscreenRenderer:
        if self._renderer is None:
            try:
                self._renderer = OffscreenRenderer(self._model, self.preset.height_px, self.preset.width_px)
            except Exception as exc:  # no GL context: say how to get one
                raise RuntimeError(
                    f"cannot create an offscreen renderer for camera {self.name!r} ({exc}); on a machine "
                    "without a display set MUJOCO_GL=egl (or osmesa) before starting"
                ) from exc
        return self._renderer

    def rgb(self) -> np.ndarray:
        return self._frames().rgb(self._data, self.name)

    def depth_m(self) -> np.ndarray:
        depth = self._frames().depth(self._data, self.name).astype(float)
        far = self._model.vis.map.zfar * self._model.stat.extent
        depth[depth >= far * (1.0 - 1e-4)] = np.inf
        return depth

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
