"""Frames of a simulation session for videos: an offscreen render of the whole scene.

The view is a free camera looking at the robot's workspace (not the perception camera, whose images
are what skills see). Rendering reads the simulation state only: a recorded run is the same run.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class View:
    """Where the video camera looks from (a MuJoCo free camera)."""

    lookat_m: tuple[float, float, float] = (0.45, 0.0, 0.15)
    distance_m: float = 1.6
    azimuth_deg: float = 150.0
    elevation_deg: float = -25.0


class FrameSource:
    """RGB frames (height x width x 3, uint8) of a session's scene; also the ground-truth contact
    force on the tool, for the overlay (the simulator's, never the robot's sensor)."""

    def __init__(self, session, width: int, height: int, view: View | None = None) -> None:
        model = session.model
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
            model.vis.global_.offheight = max(height, model.vis.global_.offheight)
        self.session = session
        self.renderer = mujoco.Renderer(model, height, width)
        view = view or View()
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = view.lookat_m
        self.camera.distance = view.distance_m
        self.camera.azimuth = view.azimuth_deg
        self.camera.elevation = view.elevation_deg

    def frame(self) -> np.ndarray:
        self.renderer.update_scene(self.session.data, self.camera)
        return self.renderer.render()

    def contact_force_N(self) -> float:
        return float(np.linalg.norm(self.session.robot.force_on_tool_truth()))

    def close(self) -> None:
        self.renderer.close()
