"""`open_session`: build a scene preset into a running simulation (robot backend + camera).

    session = open_session("cutting_board", seed=0, controller={"mode": "aic"})
    robot = session.robot          # RobotBackend; robot.advance(0.01) runs 10 control periods
    camera = session.camera        # perception.camera.Camera, or None if the preset has none
    metrics = session.ground_truth()   # simulator truth, for reports only
    session.close()
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from sim.backend import MujocoRobotBackend
from sim.camera import MujocoCamera
from sim.scene import Scene, build_scene, scene_names, scene_run_objects
from skills.control.config import ControllerConfig
from skills.control.controller import ImpedanceController
from skills.control.robot import build_pinocchio, get_tool

# scene_names: the presets open_session accepts; scene_run_objects: the object names a preset accepts
__all__ = ["SimSession", "open_session", "scene_names", "scene_run_objects"]


@dataclass
class SimSession:
    """A running simulation: the robot backend, the camera and the simulator's ground truth."""

    scene: Scene
    model: mujoco.MjModel
    data: mujoco.MjData
    robot: MujocoRobotBackend
    camera: MujocoCamera | None
    ground_truth_sources: list = field(default_factory=list)
    viewer: Any = None

    def ground_truth(self) -> dict[str, Any]:
        """Simulator truth for metrics and reports (never for skills or monitors)."""
        ts = self.robot.timeseries()
        forces = np.linalg.norm(ts["F_contact"], axis=1) if len(ts["t"]) else np.zeros(0)
        in_contact = forces > 1e-6
        truth: dict[str, Any] = {
            "contact_force_max_N": float(forces.max()) if forces.size else 0.0,
            "contact_force_mean_N": float(forces[in_contact].mean()) if in_contact.any() else 0.0,
            "contact_time_s": float(in_contact.sum() * self.robot.dt_s),
            "tool_position_m": self.data.site_xpos[self.model.site("tcp").id].tolist(),
        }
        for source in self.ground_truth_sources:
            if getattr(source, "needs_timeseries", False):  # e.g. a metric against the desired force
                truth.update(source(self.model, self.data, ts))
            else:
                truth.update(source(self.model, self.data))
        return truth

    def close(self) -> None:
        if self.camera is not None:
            self.camera.close()
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None


def _viewer_hook(model: mujoco.MjModel, data: mujoco.MjData):
    """Open a passive viewer; returns (viewer, step hook that syncs it at about real time)."""
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise ValueError("the viewer needs a display (DISPLAY is not set); run without --viewer to "
                         "simulate headless, or start it from a desktop session")
    import mujoco.viewer

    viewer = mujoco.viewer.launch_passive(model, data)
    start = {"wall": time.perf_counter(), "sim": float(data.time)}
    every = max(1, int(round(1.0 / 60.0 / model.opt.timestep)))

    def sync(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if int(round(d.time / m.opt.timestep)) % every:
            return
        ahead = (d.time - start["sim"]) - (time.perf_counter() - start["wall"])
        if ahead > 0:
            time.sleep(ahead)
        if viewer.is_running():
            viewer.sync()

    return viewer, sync


def open_session(scene: str, *, seed: int = 0, controller: dict | None = None, object_name: str | None = None,
                 viewer: bool = False, record: bool = True,
                 object_values: dict[str, Any] | None = None) -> SimSession:
    """Build scene preset `scene` and start the robot holding its initial pose.

    controller: the tree's `controller:` mapping (`skills.control.config`: mode, law, host settings,
        one mapping per law / stiffness source).
    object_name: the run's object (e.g. "carrot"), passed to object builders that use it.
    object_values: the run's initial blackboard (tree + object file), for objects an object file
        describes by values (a plate's vertices).
    record: keep the 1 kHz timeseries (benchmarks switch it off).
    viewer: open MuJoCo's passive viewer (needs a display), synced at about real time.
    Raises ValueError for an unknown scene (listing the known ones), bad controller parameters or a
    viewer without a display.
    """
    config = ControllerConfig.from_mapping(controller)
    built = build_scene(scene, object_name=object_name, seed=seed, object_values=object_values)
    model = built.model
    data = mujoco.MjData(model)
    preset = built.preset
    data.qpos[:7] = preset.robot.q0
    tool = get_tool(preset.robot.tool)
    arm = build_pinocchio(tool)
    ctrl = ImpedanceController(arm, config, dt_s=float(model.opt.timestep))
    hooks = [factory(model, data) for factory in built.build.step_hook_factories]
    sources = [factory(model, data) for factory in built.build.ground_truth_factories]
    window = None
    if viewer:
        window, sync = _viewer_hook(model, data)
        hooks.append(sync)
    robot = MujocoRobotBackend(
        model, data, ctrl, tool,
        rng=np.random.default_rng(seed),
        force_noise_N=preset.wrench_sensor.force_noise_N,
        torque_noise_Nm=preset.wrench_sensor.torque_noise_Nm,
        step_hooks=hooks,
        record=record,
    )
    for hook in hooks:  # hooks that measure against the controller (e.g. tracking while in contact)
        bind = getattr(hook, "bind_robot", None)
        if bind is not None:
            bind(robot)
    camera = MujocoCamera(model, data, preset.camera) if preset.camera is not None else None
    return SimSession(scene=built, model=model, data=data, robot=robot, camera=camera,
                      ground_truth_sources=sources, viewer=window)
