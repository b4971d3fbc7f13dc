"""The `qp` law's compiled step (`qp_kernels.impedance_step_w`, the QP through DAQP's C API) gives the
torques, stiffness, damping, model force and tank bookkeeping of the same law on DAQP's Python
interface (`QpImpedance._choose_impedance` around `StiffnessQp.solve`) bit for bit, step after step:
force tracking with and without force bounds, and position holding where the tank holds a stiffness
step back (or, without the tank, is overdrawn by it)."""

import numpy as np
import pytest

from skills.control import qp_kernels
from skills.control.config import ControllerConfig
from skills.control.controller import ImpedanceController
from skills.control.reference import ImpedanceReference
from skills.control.robot import build_pinocchio, get_tool
from skills.control.rotations import wxyz_from_rotation

Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def _controller(mode: str) -> ImpedanceController:
    config = ControllerConfig.from_mapping({"mode": mode})
    return ImpedanceController(build_pinocchio(get_tool("knife")), config)


def _reference(phase: int, x0: np.ndarray, quat: np.ndarray) -> ImpedanceReference:
    """Phase 0: a desired force; 1: the same within force bounds; 2: position holding at 3 cm from
    the tool with a stiff reference (a stiffness step the tank cannot pay for at once)."""
    target = x0 + np.array([0.03, -0.01, 0.02])
    if phase == 2:
        return ImpedanceReference(position_m=target, orientation_wxyz=quat,
                                  stiffness_translational_N_m=np.eye(3) * 4000.0)
    bounds = {"force_min_N": np.array([-4.0, -30.0, -8.0]), "force_max_N": np.array([1.0, 30.0, -2.0])}
    return ImpedanceReference(position_m=target, orientation_wxyz=quat,
                              desired_force_N=np.array([-2.0, 3.0, -5.0]), **(bounds if phase == 1 else {}))


@pytest.mark.parametrize("mode", ["qp", "qp_notank"])
def test_the_compiled_step_equals_the_python_interface_step_after_step(mode, monkeypatch):
    compiled = _controller(mode)
    with monkeypatch.context() as patch:
        patch.setattr(qp_kernels, "solve_w", None)  # as where daqp is another version than daqp_c's
        python = _controller(mode)
    assert compiled.law.qp.backend == "daqp C API"
    assert python.law.qp.backend.startswith("daqp Python interface")
    rng = np.random.default_rng(7)
    q, dq = Q0.copy(), np.zeros(7)
    for ctrl in (compiled, python):
        ctrl.reset(0.0, q, dq)
    x0, quat = compiled.dyn.position.copy(), wxyz_from_rotation(compiled.dyn.rotation)
    solved = 0
    for step in range(1, 1801):
        if step % 10 == 1:  # a reference every 10 ms, a new phase every 600 ms
            reference = _reference((step - 1) // 600, x0, quat)
            for ctrl in (compiled, python):
                ctrl.set_reference(reference)
        dq = 0.95 * dq + rng.normal(0.0, 0.01, 7)  # the joints move on their own (no physics here)
        q = q + 0.001 * dq
        a, b = compiled.compute(0.001 * step, q, dq), python.compute(0.001 * step, q, dq)
        assert a.tobytes() == b.tobytes(), step
        for name in ("k", "d", "xi", "F_model"):
            assert getattr(compiled.law, name).tobytes() == getattr(python.law, name).tobytes(), (step, name)
        assert compiled.law.tank.values.tobytes() == python.law.tank.values.tobytes(), step
        assert compiled.law.counts.tolist() == [float(c) for c in python.law.counts], step
        solved += compiled.law.counts[0] > 0
    assert solved >= 1000  # the QP solved in the force phases
    tank = compiled.law.tank
    if mode == "qp":
        assert tank.held_s > 0.0 and tank.overdrawn_J == 0.0  # the hold-back path ran
    else:
        assert tank.overdrawn_J > 0.0
