"""Closed-loop behaviour of the impedance controller on the simulated Panda (MuJoCo physics).

- a 5 cm circle at 0.5 Hz in free space is tracked with RMS error < 1 mm at K = 2000 N/m and
  < 5 mm at K = 200 N/m (references sent at the tree rate, 100 Hz);
- a static 10 N force on the tool deflects it by K^-1 F (within 5 %) along each axis, in every
  Cartesian mode, and by J K_j^-1 J^T F in the joint-space variable-stiffness mode.
"""

import numpy as np
import pytest

from sim.session import open_session
from skills.control.reference import ImpedanceReference

pytestmark = pytest.mark.slow  # every test here steps MuJoCo

CENTRE = np.array([0.45, 0.0, 0.35])
RADIUS_M = 0.05
OMEGA = 2.0 * np.pi * 0.5


def _circle(t):
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    return CENTRE + RADIUS_M * np.array([c, s, 0.0]), RADIUS_M * OMEGA * np.array([-s, c, 0.0])


def track_circle(stiffness_N_m: float, mode: str = "cartesian", periods: float = 2.0) -> float:
    """RMS tool position error (m) over `periods` circles after one settling period."""
    session = open_session("table", controller={"mode": mode})
    robot, ctrl = session.robot, session.robot.controller
    quat = robot.state().tool_orientation_wxyz
    K = np.eye(3) * stiffness_N_m

    def ref(p, v):
        return ImpedanceReference(position_m=p, orientation_wxyz=quat, linear_velocity_m_s=v,
                                  stiffness_translational_N_m=K)

    ctrl.set_reference(ref(_circle(0.0)[0], np.zeros(3)))
    robot.advance(1.5)
    t0 = robot.now_s()
    for _ in range(int((1.0 + periods) / 0.5 * 100 / 2)):
        p, v = _circle(robot.now_s() - t0)
        ctrl.set_reference(ref(p, v))
        robot.advance(0.01)
    ts = robot.timeseries()
    m = ts["t"] >= t0 + 1.0
    t = ts["t"][m] - t0
    ideal = CENTRE + RADIUS_M * np.stack([np.cos(OMEGA * t), np.sin(OMEGA * t), 0.0 * t], axis=1)
    err = np.linalg.norm(ts["x"][m] - ideal, axis=1)
    session.close()
    return float(np.sqrt(np.mean(err**2)))


@pytest.mark.parametrize("mode", ["cartesian", "joint_vs"])
@pytest.mark.parametrize(("stiffness", "bound_m"), [(2000.0, 1e-3), (200.0, 5e-3)])
def test_circle_tracking_rms(mode, stiffness, bound_m, record_property):
    rms = track_circle(stiffness, mode)
    record_property("rms_m", rms)
    print(f"{mode}: circle 5 cm @ 0.5 Hz, K = {stiffness:.0f} N/m: RMS error {rms * 1e3:.3f} mm")
    assert rms < bound_m


def _static_deflection(mode: str, axis: int, stiffness_N_m: float = 1000.0, force_N: float = 10.0):
    """Steady-state TCP displacement under a force at the TCP; returns (dx, session)."""
    session = open_session("table", controller={"mode": mode})
    robot, ctrl, model, data = session.robot, session.robot.controller, session.model, session.data
    st = robot.state()
    ctrl.set_reference(ImpedanceReference(position_m=st.tool_position_m,
                                          orientation_wxyz=st.tool_orientation_wxyz,
                                          stiffness_translational_N_m=np.eye(3) * stiffness_N_m))
    robot.advance(0.5)
    x0 = robot.state().tool_position_m
    force = np.zeros(3)
    force[axis] = force_N
    body = model.body("tool").id
    tcp = data.site_xpos[model.site("tcp").id]

    def push(m, d):  # the force acts at the TCP: xfrc_applied acts at the body's centre of mass
        d.xfrc_applied[body, :3] = force
        d.xfrc_applied[body, 3:] = np.cross(tcp - d.xipos[body], force)

    robot.step_hooks.append(push)
    robot.advance(2.0)
    dx = robot.state().tool_position_m - x0
    return dx, force, session


@pytest.mark.parametrize("mode", ["cartesian", "hic", "lic", "fixed"])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_static_stiffness_is_the_commanded_stiffness(mode, axis):
    dx, force, session = _static_deflection(mode, axis)
    K = session.robot.controller.stiffness_translational_N_m
    expected = np.linalg.solve(K, force)
    print(f"{mode} axis {'xyz'[axis]}: dx {dx[axis] * 1e3:.4f} mm, F/K {expected[axis] * 1e3:.4f} mm, "
          f"error {abs(dx[axis] / expected[axis] - 1) * 100:.2f} %")
    assert dx[axis] == pytest.approx(expected[axis], rel=0.05)
    off = np.delete(dx, axis)
    assert np.all(np.abs(off) < 0.05 * abs(expected[axis]))
    session.close()


@pytest.mark.parametrize("axis", [0, 2])
def test_joint_variable_stiffness_deflects_by_its_joint_stiffness(axis):
    dx, force, session = _static_deflection("joint_vs", axis)
    ctrl = session.robot.controller
    K_g = ctrl.smoother.K
    J = ctrl.dyn.J
    K_j = ctrl.law.stiffness_map(J, K_g, ctrl.targets.stiffness_peak_ratio)
    compliance = J[:3] @ np.linalg.solve(K_j, J[:3].T)
    expected = compliance @ force
    assert dx[axis] == pytest.approx(expected[axis], rel=0.05)
    session.close()
