"""Offscreen colour and depth frames of a model's fixed camera, on one GL context per process.

`mujoco.Renderer` makes a GL context of its own for each renderer. Under a software OpenGL
(headless EGL without a GPU) a fresh context recompiles its rendering state on the first frame,
which costs more than the frame itself, and a run, a sweep or a benchmark opens one simulation
session after another. Here the context is made once per process and thread (`_shared_context`);
each `OffscreenRenderer` only uploads its model (`MjrContext`). The frames are those of
`mujoco.Renderer` (same scene flags, read-back, metric depth conversion and vertical flip; the test
compares them bit for bit).
"""

from __future__ import annotations

import threading

import mujoco
import numpy as np

_CONTEXTS = threading.local()


def _shared_context():
    """This thread's GL context (None where mujoco has no GL backend, e.g. Filament)."""
    from mujoco.rendering.classic import gl_context

    if getattr(gl_context, "GLContext", None) is None:
        return None
    context = getattr(_CONTEXTS, "context", None)
    if context is None:
        context = gl_context.GLContext(640, 480)  # offscreen drawing uses MuJoCo's own framebuffer
        _CONTEXTS.context = context
    return context


def _frame_sized_context(model: mujoco.MjModel, width: int, height: int) -> mujoco.MjrContext:
    """The model's rendering context with an offscreen buffer of the frame's size, not the model's
    (larger) `offwidth` x `offheight`, and the smallest font (no text is drawn): under a software
    OpenGL it is made in a sixth of the time, and the frames, drawn in the same rectangle, are the
    same."""
    size = model.vis.global_
    saved = size.offwidth, size.offheight
    size.offwidth, size.offheight = width, height
    try:
        return mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50.value)
    finally:
        size.offwidth, size.offheight = saved


class OffscreenRenderer:
    """Frames of `model`'s cameras at width x height pixels (see module doc)."""

    def __init__(self, model: mujoco.MjModel, height: int, width: int) -> None:
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(f"image {width}x{height} exceeds the model's offscreen framebuffer "
                             f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}")
        self._model = model
        self._width, self._height = width, height
        self._scene = mujoco.MjvScene(model=model, maxgeom=10000)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._gl = _shared_context()
        if self._gl is not None:
            self._gl.make_current()
        self._context: mujoco.MjrContext | None = _frame_sized_context(model, width, height)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR

    def _draw(self, data: mujoco.MjData, camera: str, depth: bool) -> None:
        if self._context is None:
            raise RuntimeError("render after close")
        camera_id = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA.value, camera)
        if camera_id == -1:
            raise ValueError(f"the model has no camera {camera!r}")
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL.value, self._scene)
        flags = self._scene.flags
        saved = flags.copy()
        if depth:  # flat colours: the depth is more accurate far away (as mujoco.Renderer does)
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
            flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            if self._gl is not None:
                self._gl.make_current()
            mujoco.mjr_render(self._rect, self._scene, self._context)
        finally:
            np.copyto(flags, saved)

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(height, width, 3) uint8 colour frame."""
        self._draw(data, camera, depth=False)
        frame = np.empty((self._height, self._width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(frame, None, self._rect, self._context)
        return self._upright(frame)

    def depth(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(height, width) float32 depth along the optical axis (m), mujoco.Renderer's conversion of
        the reversed-Z buffer."""
        self._draw(data, camera, depth=True)
        frame = np.empty((self._height, self._width), dtype=np.float32)
        mujoco.mjr_readPixels(None, frame, self._rect, self._context)
        extent = self._model.stat.extent
        zfar = np.float32(self._model.vis.map.zfar * extent)
        znear = np.float32(self._model.vis.map.znear * extent)
        z = frame.astype(np.float64)
        if self._scene.camera[0].orthographic:
            z = zfar - z * (zfar - znear)
        else:
            c_coef = -(zfar + znear) / (zfar - znear)
            d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
            c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
            d_coef = np.float32(-0.5) * d_coef
            z = d_coef / (z + c_coef)
        frame[:] = z.astype(np.float32)
        return self._upright(frame)

    def _upright(self, frame: np.ndarray) -> np.ndarray:
        # EGL, OSMesa and GLFW read the image bottom row first
        return np.flipud(frame).copy() if self._gl is not None else frame

    def close(self) -> None:
        """Free the model's GL resources (the shared context stays for the next renderer)."""
        if self._context is not None:
            if self._gl is not None:
                self._gl.make_current()
            self._context.free()
            self._context = None
