"""The roller's free wheel: the arm carries its rigid inertia without the axial moment, in both models."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from sim.robot_model import robot_spec
from skills.control.robot import build_pinocchio, get_tool


def test_pinocchio_equals_mujoco_with_the_wheel_spinning_freely():
    tool = get_tool("roller")
    arm = build_pinocchio(tool)
    model = robot_spec(tool).compile()
    data = mujoco.MjData(model)
    assert model.nv == 8 and model.joint(7).name == "roller_wheel_axle"
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.uniform(arm.q_min, arm.q_max)
        data.qpos[:7], data.qpos[7] = q, rng.uniform(-3, 3)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        M = np.zeros((8, 8))
        mujoco.mj_fullM(model, data, M)
        free = M[:7, :7] - np.outer(M[:7, 7], M[7, :7]) / M[7, 7]  # Schur complement of the spin
        pdata = arm.model.createData()
        Mp = pin.crba(arm.model, pdata, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert np.abs(free - Mp).max() < 1e-12
        assert np.abs(data.qfrc_bias[:7] - pin.computeGeneralizedGravity(arm.model, pdata, q)).max() < 1e-11
        tcp = data.site_xpos[model.site("tcp").id]
        pin.framesForwardKinematics(arm.model, pdata, q)
        assert np.abs(pdata.oMf[arm.tcp_frame_id].translation - tcp).max() < 1e-12
    assert tool.mass_kg == np.float64(0.35)
