"""Scenes from YAML presets (`sim/scenes/NAME.yaml`, a task's `sim/tasks/TASK/scenes/NAME.yaml`):
robot, tool, objects, a camera.

Preset keys (all but `objects` optional):

    name: cutting_board
    doc: one line
    robot: {tool: knife, q0: [7 joint angles, rad]}
    wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}   # flange F/T sensor noise (std dev)
    camera: {name: scene_camera, pos_m: [x, y, z], look_at_m: [x, y, z],
             width_px: 640, height_px: 480, fx_px: 615.0, fy_px: 615.0}   # or `camera: null`
    objects: [{type: table, ...}, {type: board, ...}]            # types: see sim.objects

The robot base is the world origin. Errors name the preset file and the offending key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import yaml

from sim.objects import BuildContext, build_object, run_objects
from sim.robot_model import robot_spec
from skills.control.robot import get_tool

READY_Q = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def scene_files() -> dict[str, Path]:
    """The shipped scene presets by name: `sim/scenes/` and every task's scenes folder (`sim.tasks`)."""
    from sim.tasks import scene_dirs

    files: dict[str, Path] = {}
    for folder in scene_dirs():
        for path in sorted(folder.glob("*.yaml")):
            if path.stem in files:
                raise RuntimeError(f"scene {path.stem!r} is defined twice: {files[path.stem]} and {path}")
            files[path.stem] = path
    return files


def scene_names() -> list[str]:
    """Names of the shipped scene presets."""
    return sorted(scene_files())


def _shown(path: Path) -> str:
    """A scene file as messages name it (relative to the project)."""
    root = Path(__file__).resolve().parents[1]
    try:
        return str(path.resolve().relative_to(root))
    except ValueError:
        return str(path)


@dataclass(frozen=True)
class RobotPreset:
    tool: str = "knife"
    q0: tuple[float, ...] = READY_Q


@dataclass(frozen=True)
class WrenchSensorPreset:
    """Noise (standard deviation) of the modelled wrist force/torque sensor."""

    force_noise_N: float = 0.1
    torque_noise_Nm: float = 0.005


@dataclass(frozen=True)
class CameraPreset:
    """A fixed pinhole RGB-D camera looking from `pos_m` at `look_at_m` (square pixels, centred)."""

    name: str = "scene_camera"
    pos_m: tuple[float, float, float] = (1.15, 0.0, 0.75)
    look_at_m: tuple[float, float, float] = (0.5, 0.0, 0.02)
    width_px: int = 640
    height_px: int = 480
    fx_px: float = 615.0
    fy_px: float = 615.0
    depth_near_m: float = 0.05
    depth_far_m: float = 5.0

    def __post_init__(self) -> None:
        if abs(self.fx_px - self.fy_px) > 1e-9:
            raise ValueError(f"camera {self.name!r}: fx_px must equal fy_px (square pixels), got "
                             f"{self.fx_px} and {self.fy_px}")
        if np.linalg.norm(np.subtract(self.look_at_m, self.pos_m)) < 1e-6:
            raise ValueError(f"camera {self.name!r}: look_at_m must differ from pos_m")

    @property
    def fovy_deg(self) -> float:
        return float(np.degrees(2.0 * np.arctan(0.5 * self.height_px / self.fy_px)))

    def rotation_base_camera_cv(self) -> np.ndarray:
        """Camera axes in the base frame, OpenCV convention (x right, y down, z forward)."""
        z = np.subtract(self.look_at_m, self.pos_m)
        z = z / np.linalg.norm(z)
        up = np.array([0.0, 0.0, 1.0])
        if abs(z @ up) > 0.999:
            up = np.array([1.0, 0.0, 0.0])
        x = np.cross(z, up)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        return np.column_stack([x, y, z])


@dataclass
class ScenePreset:
    name: str
    doc: str = ""
    robot: RobotPreset = field(default_factory=RobotPreset)
    wrench_sensor: WrenchSensorPreset = field(default_factory=WrenchSensorPreset)
    camera: CameraPreset | None = None
    objects: list[dict[str, Any]] = field(default_factory=list)
    path: Path | None = None


def _section(cls: type, values: Any, where: str):
    if values is None:
        values = {}
    if not isinstance(values, dict):
        raise ValueError(f"{where}: expected a mapping, got {type(values).__name__}")
    allowed = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - allowed)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")
    try:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def load_preset(name: str) -> ScenePreset:
    """Read and check the scene preset `name`; ValueError listing known scenes if absent."""
    files = scene_files()
    if name not in files:
        raise ValueError(f"unknown scene {name!r}; known scenes: {', '.join(files)}")
    path = files[name]
    with path.open() as f:
        raw = yaml.safe_load(f) or {}
    where = _shown(path)
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: a scene preset must be a mapping")
    allowed = {"name", "doc", "robot", "wrench_sensor", "camera", "objects"}
    unknown = sorted(set(raw) - allowed)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")
    objects = raw.get("objects") or []
    if not isinstance(objects, list):
        raise ValueError(f"{where}: `objects` must be a list of mappings")
    preset = ScenePreset(
        name=raw.get("name", name),
        doc=raw.get("doc", ""),
        robot=_section(RobotPreset, raw.get("robot"), f"{where}: robot"),
        wrench_sensor=_section(WrenchSensorPreset, raw.get("wrench_sensor"), f"{where}: wrench_sensor"),
        camera=None if raw.get("camera", None) is None else _section(CameraPreset, raw["camera"],
                                                                     f"{where}: camera"),
        objects=objects,
        path=path,
    )
    if len(preset.robot.q0) != 7:
        raise ValueError(f"{where}: robot.q0 needs 7 joint angles, got {len(preset.robot.q0)}")
    return preset


@dataclass
class Scene:
    """A compiled scene: the MuJoCo model plus what the backend and camera need to know."""

    preset: ScenePreset
    model: mujoco.MjModel
    build: BuildContext

    @property
    def info(self) -> dict[str, Any]:
        return self.build.info


def _add_environment(spec: mujoco.MjSpec) -> None:
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    # shadow maps of 2048^2 instead of MuJoCo's 4096^2: a software-rendered colour image costs 2.5x
    # less; the depth image (which the detectors segment) is the same bit for bit
    spec.visual.quality.shadowsize = 2048
    spec.stat.extent = 2.0
    spec.stat.center = [0.4, 0.0, 0.2]
    spec.visual.map.znear = 0.01
    spec.visual.map.zfar = 5.0
    spec.worldbody.add_light(name="key_light", pos=[0.6, -0.6, 2.0], dir=[-0.1, 0.3, -1.0],
                             diffuse=[0.7, 0.7, 0.7])
    spec.worldbody.add_light(name="fill_light", pos=[1.5, 0.8, 1.5], dir=[-0.6, -0.4, -0.7],
                             diffuse=[0.4, 0.4, 0.4])
    floor = spec.worldbody.add_geom(name="floor", pos=[0.0, 0.0, -0.75], size=[3.0, 3.0, 0.05],
                                    rgba=[0.35, 0.37, 0.4, 1.0])
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.contype = 2
    floor.conaffinity = 3


def _add_camera(spec: mujoco.MjSpec, cam: CameraPreset) -> None:
    R_cv = cam.rotation_base_camera_cv()
    R_mj = R_cv @ np.diag([1.0, -1.0, -1.0])  # MuJoCo cameras look along -z with y up
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, R_mj.flatten())
    spec.worldbody.add_camera(name=cam.name, pos=list(cam.pos_m), quat=list(quat), fovy=cam.fovy_deg)


def scene_run_objects(name: str) -> tuple[str, ...] | None:
    """The run objects (`--object NAME`) scene preset `name` can place, or None if its objects do not
    depend on the run's object (the object file then only changes the tree's params)."""
    preset = load_preset(name)
    return run_objects(preset.objects, _shown(preset.path))


def build_scene(name: str, *, object_name: str | None = None, seed: int = 0,
                object_values: dict[str, Any] | None = None) -> Scene:
    """Build and compile the scene preset `name` (objects may depend on `object_name`, `seed` and
    `object_values`, the run's initial blackboard)."""
    preset = load_preset(name)
    spec = robot_spec(get_tool(preset.robot.tool))
    _add_environment(spec)
    ctx = BuildContext(spec=spec, object_name=object_name, rng=np.random.default_rng(seed),
                       object_values=object_values, seed=int(seed))
    where = _shown(preset.path)
    for i, entry in enumerate(preset.objects):
        build_object(ctx, entry, f"{where}: objects[{i}]")
    if preset.camera is not None:
        _add_camera(spec, preset.camera)
    model = spec.compile()
    return Scene(preset=preset, model=model, build=ctx)


# ------------------------------------------------------------------------- plausibility (validation)
def _finite(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return bool(np.isfinite(float(value)))
    except OverflowError:
        return False


def _range_problem(key: str, value: float) -> str | None:
    """Ranges that follow from a field's name: noise >= 0; sizes, radii, pixels, focal lengths > 0."""
    if "noise" in key and value < 0:
        return f"{key} is a standard deviation and must be >= 0, got {value}"
    positive = ("size", "radius", "width", "height", "length", "fx_px", "fy_px", "depth_near", "depth_far",
                "mass")
    if any(word in key for word in positive) and not value > 0:
        return f"{key} must be positive, got {value}"
    return None


def _field_problems(annotation: str, key: str, value: Any) -> str | None:
    """What is wrong with `value` for a dataclass field annotated `annotation` (as text), or None."""
    text = annotation.replace(" ", "")
    if value is None and ("None" in text or "Any" in text):
        return None
    if text.startswith(("tuple[", "list[")) and "float" in text:
        if not isinstance(value, list | tuple) or not all(_finite(v) for v in value):
            return f"{key} must be a list of finite numbers, got {value!r:.60}"
        if "..." not in text and text.count("float") != len(value):
            return f"{key} must have {text.count('float')} numbers, got {len(value)}"
        return next((p for v in value if (p := _range_problem(key, float(v)))), None)
    if text in ("float", "float|None"):
        if not _finite(value):
            return f"{key} must be a finite number, got {value!r:.60}"
        return _range_problem(key, float(value))
    if text in ("int", "int|None"):
        if isinstance(value, bool) or not isinstance(value, int):
            return f"{key} must be a whole number, got {value!r:.60}"
        return _range_problem(key, float(value))
    if text == "bool" and not isinstance(value, bool):
        return f"{key} must be true or false, got {value!r:.60}"
    if text in ("str", "str|None") and not isinstance(value, str):
        return f"{key} must be text, got {value!r:.60}"
    return None


def _dataclass_problems(cls: type, values: Any, path: tuple[Any, ...]) -> list[tuple[tuple[Any, ...], str]]:
    if values is None:
        return []
    if not isinstance(values, dict):
        return [(path, f"{'.'.join(map(str, path))} must be a mapping")]
    found = []
    annotations = {f.name: str(f.type) for f in fields(cls)}
    for key, value in values.items():
        if key == "type":
            continue
        if key not in annotations:
            allowed = ", ".join(sorted(annotations))
            found.append(((*path, key), f"unknown key {key!r:.60}; allowed: {allowed}"))
            continue
        wrong = _field_problems(annotations[key], str(key), value)
        if wrong:
            found.append(((*path, key), wrong))
    return found


def scene_problems(name: str) -> tuple[Path, list[tuple[tuple[Any, ...], str]]]:
    """The preset file of scene `name` and what makes it implausible, as (key path, message) pairs:
    every field of the robot, wrench sensor, camera and objects typed, finite and in range (noise
    >= 0; sizes, pixels and focal lengths > 0; camera depth near < far). Empty when plausible."""
    from sim.objects import _BUILDERS, object_types

    path = scene_files()[name]
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, OSError, UnicodeDecodeError) as exc:
        return path, [((), f"cannot be read: {exc}")]
    if not isinstance(raw, dict):
        return path, [((), "a scene preset must be a mapping")]
    found = _dataclass_problems(RobotPreset, raw.get("robot"), ("robot",))
    q0 = (raw.get("robot") or {}).get("q0") if isinstance(raw.get("robot"), dict) else None
    if q0 is not None and (not isinstance(q0, list) or len(q0) != 7):
        found.append((("robot", "q0"), "robot.q0 must be 7 joint angles in rad"))
    found += _dataclass_problems(WrenchSensorPreset, raw.get("wrench_sensor"), ("wrench_sensor",))
    camera = raw.get("camera")
    found += _dataclass_problems(CameraPreset, camera, ("camera",))
    if isinstance(camera, dict) and _finite(camera.get("depth_near_m", 0.05)) \
            and _finite(camera.get("depth_far_m", 5.0)) \
            and not camera.get("depth_near_m", 0.05) < camera.get("depth_far_m", 5.0):
        found.append((("camera", "depth_near_m"), "camera.depth_near_m must be below depth_far_m"))
    objects = raw.get("objects") or []
    if not isinstance(objects, list):
        return path, [*found, (("objects",), "objects must be a list of mappings")]
    object_types()
    for i, entry in enumerate(objects):
        kind = entry.get("type") if isinstance(entry, dict) else None
        if kind not in _BUILDERS:
            found.append((("objects", i), f"objects[{i}]: unknown object type {kind!r:.40}"))
            continue
        found += _dataclass_problems(_BUILDERS[kind].params_type, entry, ("objects", i))
    return path, found
