"""Applies the cutting model to the knife in MuJoCo, once per physics step (a scene step hook).

Each step, before `mj_step`, the hook reads the knife's edge frame (the tool's `tcp` site: middle of
the edge, x along the edge, z from the spine towards the edge) and its velocity from the current
joint state, expresses them in the object frame, steps the `CuttingModel` and applies the resulting
wrench to the tool body through `data.xfrc_applied` (force at the body's centre of mass, torque moved
there from the edge). All of it is one compiled call (`sim.tasks.cutting.hook_kernels.hook_step`);
only a step that may start a new cut plane goes back to the model's Python. The wrist
force/torque sensor then measures the cutting forces like any other load. The vegetable itself must
not collide with the knife (the model supplies those forces); it may collide with everything else,
and the board stops the blade once the cut is through.

An object builder adds cutting to its vegetable with one call:

    add_cutting(ctx, "carrot", position_m=..., yaw_rad=...)

which registers the step hook and a ground-truth source (cut_through, cut_depth_m, ...: metrics
only, never for skills or monitors).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim.tasks.cutting.hook_kernels import NONFINITE, WORK, WORK_SIZE, MujocoCalls, apply_wrench, hook_step
from sim.tasks.cutting.materials import Material, material
from sim.tasks.cutting.model import Blade, CuttingModel, CuttingNumerics, CuttingStep
from sim.tasks.cutting.strips import CONTACT, NEW_CUT, NO_CONTACT, OUT
from skills.control.robot import Tool, get_tool

_CUT_THROUGH = OUT.index("cut_through")


def blade_of(tool: Tool) -> Blade:
    """Blade geometry from the tool's `*_blade` box geom (edge along tool x, height along tool z)."""
    for geom in tool.geoms:
        if geom.name.endswith("blade") and geom.type == "box":
            return Blade(edge_length_m=2.0 * geom.size[0], height_m=2.0 * geom.size[2])
    raise ValueError(f"tool {tool.name!r} has no '*blade' box geom; cutting needs a knife")


def rotation_z(yaw_rad: float) -> np.ndarray:
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class CuttingHook:
    """The per-step hook for one object: state of the cut plus the MuJoCo ids it needs.

    object_rotation / object_position_m: pose of the object frame (sim.tasks.cutting.shapes: origin on the
    board under the object's centre, x along its long axis, z up) in the world; the object is fixed.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    cutting: CuttingModel
    object_rotation: np.ndarray
    object_position_m: np.ndarray
    tool_body: str = "tool"
    tcp_site: str = "tcp"
    force_max_N: float = 0.0
    cut_through_time_s: float | None = None

    def __post_init__(self) -> None:
        m, d = self.model, self.data
        self._body = m.body(self.tool_body).id
        self._site = m.site(self.tcp_site).id
        self._mj = MujocoCalls.of(m, d, self._site, self._body)
        self._jac = np.zeros((8, m.nv))  # J_p, J_r of the site, J_p^T u, M^-1 J_p^T u (`hook_step`)
        self._work = work = np.zeros(WORK_SIZE)  # the hook's numbers (`hook_kernels.WORK`)
        self._R, self._p = work[WORK["R"]].reshape(3, 3), work[WORK["origin"]]
        self._R[:], self._p[:] = self.object_rotation, self.object_position_m
        self._p_obj, self._e_obj, self._v_obj, self._w_obj = (work[WORK[k]] for k in "pevw")
        self._applied, self._no_wrench = work[WORK["applied"]], work[WORK["no_wrench"]]
        work[WORK["dt_s"]] = self._dt = float(m.opt.timestep)
        self._applying = False  # a wrench may be applied (cleared far from the object)
        self._stepped_once = False
        self._p_list = self._p.tolist()
        # views of the data's fixed buffers, read every step (an attribute read makes a new array)
        self._site_pos, self._com = d.site_xpos[self._site], d.xipos[self._body]
        self._xfrc = d.xfrc_applied[self._body]
        shape = self.cutting.material.shape
        self._reach_m = (
            0.5 * np.hypot(self.cutting.blade.edge_length_m, self.cutting.blade.height_m)
            + max(shape.height_m, getattr(shape, "length_m", 0.0), 2.0 * shape.max_half_width_m)
            + 0.05
        )

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """One physics step of the hook's own model and data (those it was made for)."""
        # Far from the object (judged on last step's kinematics): no wrench, no kinematics update.
        sx, sy, sz = self._site_pos.tolist()
        gx, gy, gz = sx - self._p_list[0], sy - self._p_list[1], sz - self._p_list[2]
        if gx * gx + gy * gy + gz * gz > self._reach_m * self._reach_m:
            if self._applying:
                self._xfrc -= self._applied
                self._applied[:] = 0.0
                self._applying = False
            return
        c = self.cutting
        state = c.compiled_state()
        status = hook_step(self._mj, self._work, self._jac, *state)
        if status == NONFINITE:
            raise ValueError("CuttingModel.step: blade pose/velocity contains NaN or inf")
        self._applying = self._stepped_once = True
        if status == NEW_CUT:
            p, e, v, w = self._p_obj, self._e_obj, self._v_obj, self._w_obj
            edge_mass_kg = self._work[WORK["edge_mass_kg"]]
            wrench = c.advance_new_cut(p, e, v, w, self._dt, edge_mass_kg)
            status = NO_CONTACT if wrench is None else CONTACT
            force_N = apply_wrench(self._R, self._no_wrench if wrench is None else wrench, self._site_pos,
                                   self._com, self._applied, self._xfrc)
            self._work[WORK["force_N"]] = force_N
        if status == CONTACT:
            self.force_max_N = max(self.force_max_N, float(self._work[WORK["force_N"]]))
            # the front moves only in a step that fractures, and only then can the cut have gone through
            if self.cut_through_time_s is None and c.output[_CUT_THROUGH] > 0.0:
                self.cut_through_time_s = float(d.time)

    @property
    def last(self) -> CuttingStep | None:
        """The cutting model's last step near the object (None before the first)."""
        return self.cutting.last_step() if self._stepped_once else None

    @property
    def force_world_N(self) -> np.ndarray:
        """Cutting force applied to the knife in the last step (world frame), e.g. for recording."""
        return self._applied[:3].copy()

    def ground_truth(self) -> dict[str, Any]:
        """Simulator truth about the cut, for metrics and reports only."""
        c = self.cutting
        return {
            "cut_through": c.cut_through,
            "cut_depth_m": c.crack_depth_m,
            "cut_fraction": c.cut_fraction,
            "cut_through_time_s": self.cut_through_time_s,
            "fracture_energy_J": c.fracture_energy_J,
            "cutting_force_max_N": self.force_max_N,
            "material": c.material.name,
            "cut_misaligned_steps": c.misaligned_steps,
        }


def make_cutting_hook(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    mat: Material | str,
    *,
    position_m: np.ndarray,
    yaw_rad: float = 0.0,
    tool: str = "knife",
    numerics: CuttingNumerics | None = None,
    object_body: str | None = None,
) -> CuttingHook:
    """A cutting hook for the object placed at `position_m` with its long axis at `yaw_rad` (world).

    If `object_body` is given, its geoms are checked not to collide with the tool's geoms.
    """
    mat = material(mat) if isinstance(mat, str) else mat
    if object_body is not None:
        _check_no_knife_collision(model, object_body)
    cutting = CuttingModel(mat, blade_of(get_tool(tool)), numerics or CuttingNumerics())
    return CuttingHook(model, data, cutting, rotation_z(yaw_rad), np.asarray(position_m, dtype=float))


def _check_no_knife_collision(model: mujoco.MjModel, object_body: str) -> None:
    body = model.body(object_body).id
    tool = model.body("tool").id
    tool_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == tool]
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body:
            continue
        for t in tool_geoms:
            if (model.geom_contype[g] & model.geom_conaffinity[t]) or (
                model.geom_contype[t] & model.geom_conaffinity[g]
            ):
                raise ValueError(
                    f"geom {model.geom(g).name!r} of the cut object {object_body!r} collides with the knife "
                    f"geom {model.geom(t).name!r}; the cutting model supplies those forces, so give the "
                    f"object's geoms contype/conaffinity bits that exclude the tool "
                    f"(e.g. contype=2, conaffinity=2)"
                )


def add_cutting(
    ctx: Any,
    mat: Material | str,
    *,
    position_m: np.ndarray,
    yaw_rad: float = 0.0,
    object_body: str | None = None,
    numerics: CuttingNumerics | None = None,
) -> None:
    """Register cutting of an object on a scene `BuildContext` (step hook + ground-truth source).

    position_m: world position of the object frame's origin (on the board under the object's centre);
    yaw_rad: direction of the object's long axis about world z. The hook is made when the scene is
    compiled; `ctx.info["cutting.hook"]` then holds it (e.g. for tests and plots).
    """
    mat = material(mat) if isinstance(mat, str) else mat
    tool = "knife"
    holder: dict[str, CuttingHook] = {}

    def hook_factory(model: mujoco.MjModel, data: mujoco.MjData) -> CuttingHook:
        hook = make_cutting_hook(model, data, mat, position_m=position_m, yaw_rad=yaw_rad, tool=tool,
                                 numerics=numerics, object_body=object_body)
        holder["hook"] = hook
        ctx.info["cutting.hook"] = hook
        return hook

    def truth_factory(model: mujoco.MjModel, data: mujoco.MjData):
        def truth(m: mujoco.MjModel, d: mujoco.MjData) -> dict[str, Any]:
            return holder["hook"].ground_truth() if "hook" in holder else {}

        return truth

    ctx.step_hook_factories.append(hook_factory)
    ctx.ground_truth_factories.append(truth_factory)
    ctx.info["cutting.material"] = mat.name
    ctx.info["cutting.object_position_m"] = np.asarray(position_m, dtype=float)
    ctx.info["cutting.object_yaw_rad"] = float(yaw_rad)
