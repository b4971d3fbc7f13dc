"""The cutting hook's compiled kernels against their numpy formulation and the Python composition
they replaced, on random inputs and blade motions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sim.tasks.cutting.hook_kernels import apply_wrench, edge_in_object
from sim.tasks.cutting.materials import material
from sim.tasks.cutting.model import CuttingModel
from tests.cutting.cutting_reference_double import ReferenceCuttingDouble

RNG = np.random.default_rng(5)
EDGE_FROM_TCP = np.diag([1.0, -1.0, -1.0])


def _rotation() -> np.ndarray:
    return Rotation.random(random_state=int(RNG.integers(1 << 30))).as_matrix()


def test_edge_in_object():
    for _ in range(20):
        nv = 9
        site_pos, origin, qvel = RNG.normal(size=3), RNG.normal(size=3), RNG.normal(size=nv)
        R_tcp, R = _rotation(), _rotation()
        jacp, jacr = RNG.normal(size=(3, nv)), RNG.normal(size=(3, nv))
        p, v, w, E, jt_u = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((1, nv))
        e = np.empty(3)
        check = edge_in_object(site_pos, R_tcp.reshape(9), jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e)
        E_ref = R.T @ R_tcp @ EDGE_FROM_TCP
        for got, expected in ((p, R.T @ (site_pos - origin)), (E, E_ref), (v, R.T @ jacp @ qvel),
                              (w, R.T @ jacr @ qvel), (jt_u[0], jacp.T @ (R @ E_ref[:, 0])),
                              (e, E_ref[:, 0])):
            assert np.abs(got - expected).max() <= 1e-12 * max(1.0, np.abs(expected).max())
        expected = p @ p + v @ v + w @ w + E[:, 0] @ E[:, 0]
        assert abs(check - expected) <= 1e-12 * expected
    p[:] = 0.0
    site_pos[0] = np.nan
    check = edge_in_object(site_pos, R_tcp.reshape(9), jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e)
    assert not np.isfinite(check)


def test_apply_wrench():
    for _ in range(20):
        R, f, t = _rotation(), RNG.normal(size=3), RNG.normal(size=3)
        site, com, applied = RNG.normal(size=3), RNG.normal(size=3), RNG.normal(size=6)
        xfrc = RNG.normal(size=6)
        before_xfrc, before_applied = xfrc.copy(), applied.copy()
        norm = apply_wrench(R, np.concatenate([f, t]), site, com, applied, xfrc)
        force = R @ f
        wrench = np.concatenate([force, R @ t + np.cross(site - com, force)])
        assert np.abs(applied - wrench).max() <= 1e-12 * np.abs(wrench).max()
        assert np.abs(xfrc - (before_xfrc + wrench - before_applied)).max() <= 1e-12 * np.abs(xfrc).max()
        assert abs(norm - np.linalg.norm(force)) <= 1e-12 * norm


def _random_blade_motion(rng, model, n_steps):
    """Edge frames and velocities that sweep in and out of the object: pressing, sawing, tilting,
    lengthwise, above and beside it, re-entering old cuts and starting new ones (object frame)."""
    shape = model.material.shape
    p = np.array([0.0, 0.0, shape.height_m + 0.003])
    yaw = 0.0
    for i in range(n_steps):
        if i % 150 == 0:  # a new place (often within the plane tolerance of an old cut)
            p = np.array([rng.uniform(-0.4, 0.4) * shape.length_m, rng.normal(0.0, 0.01),
                          shape.height_m * rng.uniform(0.6, 1.05)])
            yaw = rng.choice([0.0, rng.normal(0.0, 0.1), 1.45])  # across, oblique, lengthwise
        v = rng.normal(0.0, [0.003, 0.02, 0.01])
        v[1] += 0.05 * np.sin(2.0 * np.pi * i / 300.0)
        v[2] -= 0.02
        w = rng.normal(0.0, 0.05, size=3)
        c, s = np.cos(yaw), np.sin(yaw)
        e = np.array([-s, c, 0.0]) + rng.normal(0.0, 0.01, size=3)
        e /= np.linalg.norm(e)
        yield p.copy(), e, v, w, float(rng.choice([np.inf, rng.uniform(0.5, 3.0)]))
        p += v * 1e-3
        p[2] = max(p[2], -0.002)


@pytest.mark.parametrize("name", ["carrot", "eggplant", "potato"])
def test_advance_cuts_is_the_python_composition_bit_for_bit(name):
    """`CuttingModel.advance_wrench` (compiled `advance_cuts`, Python only for a new cut plane) gives
    the outputs, fronts and sums of the Python composition around `cut_step`, exactly."""
    rng = np.random.default_rng(3)
    model = CuttingModel(material(name))
    reference = ReferenceCuttingDouble(model)
    contact = 0
    for p, e, v, w, mass in _random_blade_motion(rng, model, 6000):
        got = model.advance_wrench(p, e, v, w, 1e-3, mass)
        expected = reference.advance_wrench(p, e, v, w, 1e-3, mass)
        assert (got is None) == (expected is None)
        if got is not None:
            contact += 1
            np.testing.assert_array_equal(got, expected)
            np.testing.assert_array_equal(model.last_step().force_N, expected[:3])
        assert len(model.cuts) == len(reference.cuts)
        assert model.fracture_energy_J == reference.fracture_energy_J
        assert model.torn_energy_J == reference.torn_energy_J
        assert model.misaligned_steps == reference.misaligned_steps
    for cut, ref in zip(model.cuts, reference.cuts, strict=True):
        assert cut.x_m == ref.x_m
        np.testing.assert_array_equal(cut.strips, ref.strips)
    assert contact > 300 and len(model.cuts) >= 5 and model.misaligned_steps > 0  # storage grew past 4


def test_cuts_changed_from_outside_are_taken_over():
    """Clearing `cuts` (or appending a cut) is seen by the next step; the cuts stay live views."""
    model = CuttingModel(material("cucumber"))
    sec = model.material.shape.section(0.0)
    e = np.array([0.0, 1.0, 0.0])
    for z in np.arange(sec.z_top_m, sec.z_center_m, -2e-5):
        model.advance_wrench(np.array([0.0, 0.0, z]), e, np.array([0.0, 0.0, -0.02]), np.zeros(3), 1e-3)
    assert len(model.cuts) == 1 and model.cuts[0].depth_m > 0.005
    front = model.cuts[0].z_front_m
    model.advance_wrench(np.array([0.0, 0.0, sec.z_center_m - 0.001]), e, np.array([0.0, 0.0, -0.02]),
                         np.zeros(3), 1e-3)
    assert front.min() < sec.z_center_m  # the cut's arrays are the ones the compiled step moves
    model.cuts.clear()
    assert model.advance_wrench(np.array([0.0, 0.0, sec.z_top_m + 0.01]), e, np.zeros(3), np.zeros(3),
                                1e-3) is None
    assert model.compiled_state()[2] == 0


def test_hook_step_is_the_python_composition_bit_for_bit():
    """The hook's one compiled call (MuJoCo's C functions called from the kernel, the model's step,
    the wrench) applies exactly the wrench of the composition through the Python bindings, on random
    joint motions that press, saw and tilt the knife through a carrot (mj_forward, never mj_step)."""
    import mujoco

    from sim.session import open_session
    from sim.tasks.cutting.mujoco_adapter import make_cutting_hook
    from tests.cutting.cutting_reference_double import reference_hook_step

    session = open_session("cutting_board")
    m, d = session.model, session.data
    site, body = m.site("tcp").id, m.body("tool").id
    tcp = d.site_xpos[site].copy()
    d_ref = mujoco.MjData(m)
    hook = make_cutting_hook(m, d, "carrot", position_m=tcp + [0.04, 0.0, -0.028], yaw_rad=np.pi / 2 + 0.2)
    reference = ReferenceCuttingDouble(hook.cutting)
    applied_ref = np.zeros(6)
    rng = np.random.default_rng(8)
    q = d.qpos[:7].copy()
    contact = 0
    for i in range(1500):
        dq = rng.normal(0.0, 0.05, size=7)
        dq[1] += 0.08 * np.sin(2.0 * np.pi * i / 250.0)  # to and fro
        dq[3] -= 0.06  # down into the carrot
        for data in (d, d_ref):
            data.qpos[:7], data.qvel[:7] = q, dq
            mujoco.mj_forward(m, data)
        hook(m, d)
        out, force = reference_hook_step(m, d_ref, site, body, hook.object_rotation, hook.object_position_m,
                                         reference, applied_ref, float(m.opt.timestep))
        np.testing.assert_array_equal(d.xfrc_applied, d_ref.xfrc_applied)
        np.testing.assert_array_equal(hook.force_world_N, applied_ref[:3])
        assert hook.last.in_contact == (out is not None)
        if out is not None:
            contact += 1
            np.testing.assert_array_equal(hook.cutting._out, out)
            assert hook.force_max_N >= force
        q = q + dq * 1e-3
    assert contact > 200 and hook.cutting.fracture_energy_J == reference.fracture_energy_J > 0.0
    session.close()


def test_frame_kernels_are_the_previous_ones_bit_for_bit():
    """`edge_in_object` and `apply_wrench` (scalar sums, no lists) give exactly what they gave."""
    from tests.cutting.cutting_reference_double import previous_apply_wrench, previous_edge_in_object

    for _ in range(200):
        nv = 7
        scale = 10.0 ** RNG.uniform(-3, 2)
        site_pos, origin, qvel = scale * RNG.normal(size=3), RNG.normal(size=3), RNG.normal(size=nv)
        R_tcp, R = _rotation(), _rotation()
        jacp, jacr = RNG.normal(size=(3, nv)), RNG.normal(size=(3, nv))
        got = [np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty((1, nv)), np.empty(3)]
        expected = [np.empty_like(a) for a in got]
        check = edge_in_object(site_pos, R_tcp.reshape(9), jacp, jacr, qvel, R, origin, *got)
        mat = R_tcp.reshape(9)
        check_ref = previous_edge_in_object(site_pos, mat, jacp, jacr, qvel, R, origin, *expected)
        assert check == check_ref
        for a, b in zip(got, expected, strict=True):
            np.testing.assert_array_equal(a, b)
        wrench, com = scale * RNG.normal(size=6), RNG.normal(size=3)
        applied, xfrc = RNG.normal(size=6), RNG.normal(size=6)
        applied_ref, xfrc_ref = applied.copy(), xfrc.copy()
        assert apply_wrench(R, wrench, site_pos, com, applied, xfrc) == previous_apply_wrench(
            R, wrench, site_pos, com, applied_ref, xfrc_ref)
        np.testing.assert_array_equal(applied, applied_ref)
        np.testing.assert_array_equal(xfrc, xfrc_ref)
