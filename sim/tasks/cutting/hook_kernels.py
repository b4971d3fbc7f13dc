"""The cutting hook's per-step work in one compiled call (numba where it is installed; the same code
runs as plain Python otherwise): the knife's pose and Jacobian at the current joint state, its edge
frame and velocity in the object frame, its apparent mass along the edge, the cutting model's step
and its wrench moved to the tool's centre of mass in the world. At 3-vectors a numpy call, and every
call from Python into MuJoCo or numba, costs more than the arithmetic, so `hook_step` calls MuJoCo's
C functions itself (`MujocoCalls`): the same functions on the same data as the Python bindings call.
"""

from __future__ import annotations

import ctypes
import glob
import math
import os

import mujoco
import numpy as np

from sim.tasks.cutting.strips import CONTACT, NEW_CUT, advance_cuts

try:
    from llvmlite import ir
    from numba import carray, njit, types
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - only where numba has no wheel
    intrinsic = None

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

NONFINITE = -1
"""`hook_step`'s result when the blade pose or velocity is not finite (else advance_cuts' result)."""


def _library() -> ctypes.CDLL:
    """MuJoCo's shared library, the one the Python bindings are linked with (next to them)."""
    folder = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(glob.glob(os.path.join(folder, pattern)))
        if found:
            return ctypes.CDLL(found[0])
    raise ImportError(f"MuJoCo's shared library not found in {folder}; the cutting hook calls it directly")


class MujocoCalls:
    """What `hook_step` reads of MuJoCo, as an int64 array (`MJ`): the model and data, the C functions
    it calls, the tcp site's id, and the addresses of the data's rows it reads or writes (MjData's
    buffers are allocated once, so the addresses hold as long as the data lives)."""

    _functions: tuple[int, ...] | None = None

    @classmethod
    def of(cls, model: mujoco.MjModel, data: mujoco.MjData, site: int, body: int) -> np.ndarray:
        if cls._functions is None:
            lib = _library()
            cls._functions = tuple(ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
                                   for name in ("mj_kinematics", "mj_comPos", "mj_jacSite", "mj_solveM"))
        rows = (data.site_xpos[site], data.site_xmat[site], data.qvel, data.xipos[body],
                data.xfrc_applied[body])
        addresses = [model._address, data._address, *cls._functions, site, *(r.ctypes.data for r in rows)]
        return np.array(addresses, dtype=np.int64)


MJ = ("model", "data", "mj_kinematics", "mj_comPos", "mj_jacSite", "mj_solveM", "site",
      "site_xpos", "site_xmat", "qvel", "xipos", "xfrc_applied")
"""Entries of `MujocoCalls.of`'s array (the last five: addresses of the site's, the tool body's rows)."""
_R, _ORIGIN, _P, _E, _V, _W, _EDGE_FRAME, _APPLIED, _ZEROS = 0, 9, 12, 15, 18, 21, 24, 33, 39
_EDGE_MASS, _FORCE, _DT, WORK_SIZE = 45, 46, 47, 48
WORK = {"R": slice(_R, _R + 9), "origin": slice(_ORIGIN, _ORIGIN + 3), "p": slice(_P, _P + 3),
        "e": slice(_E, _E + 3), "v": slice(_V, _V + 3), "w": slice(_W, _W + 3),
        "E": slice(_EDGE_FRAME, _EDGE_FRAME + 9), "applied": slice(_APPLIED, _APPLIED + 6),
        "no_wrench": slice(_ZEROS, _ZEROS + 6), "edge_mass_kg": _EDGE_MASS, "force_N": _FORCE, "dt_s": _DT}
"""Layout of the hook's work array (float64, WORK_SIZE): the object's pose (R row-major, origin),
the edge frame in the object frame (p, e, v, w, E row-major), the wrench applied now, zeros, the edge
mass and |force| of the step, the time step."""


if intrinsic is not None:

    @intrinsic
    def _doubles_at(typingctx, address):
        """The address as a float64 pointer (for numba.carray)."""

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

        return types.CPointer(types.float64)(address), codegen

    @intrinsic
    def _mj_call(typingctx, fn, m, d):
        """void fn(const mjModel* m, mjData* d) at address fn."""

        def codegen(context, builder, signature, args):
            ptr = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
            f = builder.inttoptr(args[0], fnty.as_pointer())
            builder.call(f, [builder.inttoptr(a, ptr) for a in args[1:]])
            return context.get_dummy_value()

        return types.none(fn, m, d), codegen

    @intrinsic
    def _mj_call_arrays(typingctx, fn, m, d, a, b, n):
        """void fn(const mjModel* m, mjData* d, mjtNum* a, mjtNum* b, int n) at address fn."""

        def codegen(context, builder, signature, args):
            ptr = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr, ptr, ptr, ir.IntType(32)])
            f = builder.inttoptr(args[0], fnty.as_pointer())
            pointers = [builder.inttoptr(x, ptr) for x in args[1:5]]
            builder.call(f, [*pointers, builder.trunc(args[5], ir.IntType(32))])
            return context.get_dummy_value()

        return types.none(fn, m, d, a, b, n), codegen

    _carray = carray

else:  # pragma: no cover - plain Python: the same C calls through ctypes

    def _doubles_at(address):
        return ctypes.cast(int(address), ctypes.POINTER(ctypes.c_double))

    def _carray(pointer, shape):
        return np.ctypeslib.as_array(pointer, shape)

    def _mj_call(fn, m, d):
        ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(int(fn))(int(m), int(d))

    def _mj_call_arrays(fn, m, d, a, b, n):
        signature = ctypes.CFUNCTYPE(None, *[ctypes.c_void_p] * 4, ctypes.c_int)
        signature(int(fn))(int(m), int(d), int(a), int(b), int(n))


@njit(cache=True, nogil=True)
def _dot(a, b):
    """sum_k a[k] b[k], in index order from 0.0."""
    s = 0.0
    for k in range(b.shape[0]):
        s += a[k] * b[k]
    return s


@njit(cache=True, nogil=True)
def _rotate(R, i, a0, a1, a2):
    """(R a)_i, summed over k = 0, 1, 2 from 0.0."""
    return 0.0 + R[i, 0] * a0 + R[i, 1] * a1 + R[i, 2] * a2


@njit(cache=True, nogil=True)
def _rotate_back(R, i, a0, a1, a2):
    """(R^T a)_i, summed over k = 0, 1, 2 from 0.0."""
    return 0.0 + R[0, i] * a0 + R[1, i] * a1 + R[2, i] * a2


@njit(cache=True, nogil=True)
def edge_in_object(site_pos, site_mat, jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e):
    """Edge site in the object frame (R, origin: the object's pose in the world), in place:

        p = R^T (x_site - origin),  E = R^T R_tcp diag(1, -1, -1)  (the TCP's z points from the
        spine towards the edge, the model's edge-site z towards the spine),  v = R^T J_p dq,  w = R^T J_r dq,
        jt_u = J_p^T (R E[:, 0])  (for the apparent mass along the edge),  e = E[:, 0] (the edge direction).

    Returns p.p + v.v + w.w + E[:, 0].E[:, 0] (finite iff all of them are)."""
    vx, vy, vz = _dot(jacp[0], qvel), _dot(jacp[1], qvel), _dot(jacp[2], qvel)
    wx, wy, wz = _dot(jacr[0], qvel), _dot(jacr[1], qvel), _dot(jacr[2], qvel)
    dx, dy, dz = site_pos[0] - origin[0], site_pos[1] - origin[1], site_pos[2] - origin[2]
    check = 0.0
    for i in range(3):
        sp = _rotate_back(R, i, dx, dy, dz)
        sv, sw = _rotate_back(R, i, vx, vy, vz), _rotate_back(R, i, wx, wy, wz)
        p[i], v[i], w[i] = sp, sv, sw
        check += sp * sp + sv * sv + sw * sw
        for c in range(3):
            s = _rotate_back(R, i, site_mat[c], site_mat[3 + c], site_mat[6 + c])
            E[i, c] = s if c == 0 else -s
    for i in range(3):
        check += E[i, 0] * E[i, 0]
        e[i] = E[i, 0]
    ex, ey, ez = e[0], e[1], e[2]
    u0, u1, u2 = _rotate(R, 0, ex, ey, ez), _rotate(R, 1, ex, ey, ez), _rotate(R, 2, ex, ey, ez)
    for j in range(qvel.shape[0]):
        jt_u[0, j] = jacp[0, j] * u0 + jacp[1, j] * u1 + jacp[2, j] * u2
    return check


@njit(cache=True, nogil=True)
def apply_wrench(R, wrench_obj, site_pos, com, applied, xfrc):
    """The model's wrench (object frame: force f, then torque t about the edge site) as a world wrench
    at the tool's centre of mass: force = R f, torque = R t + (x_site - com) x force; `xfrc` (the
    tool body's row of xfrc_applied) gets the change from `applied`, which then holds the new wrench.
    Returns |force|."""
    fx, fy, fz = wrench_obj[0], wrench_obj[1], wrench_obj[2]
    tx, ty, tz = wrench_obj[3], wrench_obj[4], wrench_obj[5]
    f0, f1, f2 = _rotate(R, 0, fx, fy, fz), _rotate(R, 1, fx, fy, fz), _rotate(R, 2, fx, fy, fz)
    t0, t1, t2 = _rotate(R, 0, tx, ty, tz), _rotate(R, 1, tx, ty, tz), _rotate(R, 2, tx, ty, tz)
    rx, ry, rz = site_pos[0] - com[0], site_pos[1] - com[1], site_pos[2] - com[2]
    t0 += ry * f2 - rz * f1
    t1 += rz * f0 - rx * f2
    t2 += rx * f1 - ry * f0
    wrench = (f0, f1, f2, t0, t1, t2)
    for i in range(6):
        xfrc[i] += wrench[i] - applied[i]
        applied[i] = wrench[i]
    return math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)


@njit(cache=True, nogil=True)
def hook_step(mj, work, jac, planes, geometry, n_cuts, bounds, params, out, totals):
    """One step of the cutting hook near the object, before mj_step; returns NONFINITE, or the result
    of `advance_cuts` (on NEW_CUT the wrench is not applied yet: the caller tries the new cut, then
    calls `apply_wrench`).

    mj: `MujocoCalls` (layout `MJ`); work: the hook's numbers (layout `WORK`); jac (8 x nv): rows J_p,
    J_r (mj_jacSite), jt_u, M^-1 jt_u; planes ... totals: the cutting model's
    (`sim.tasks.cutting.model.CuttingModel.compiled_state`).

    The same operations as the Python composition: mj_kinematics, mj_comPos (poses and motion axes
    of the current state, as mj_step will use them), mj_jacSite, `edge_in_object`, the apparent
    mass 1 / (u^T J M^-1 J^T u) with the mass matrix factor of the last step (mj_solveM; the sum in
    index order, which is numpy's BLAS dot for fewer than 16 joints, the arm's 7 here: longer
    vectors are summed in blocks there), `advance_cuts`, `apply_wrench`.
    """
    m, d = mj[0], mj[1]
    nv = jac.shape[1]
    site_pos, site_mat = _carray(_doubles_at(mj[7]), (3,)), _carray(_doubles_at(mj[8]), (9,))
    qvel, com = _carray(_doubles_at(mj[9]), (nv,)), _carray(_doubles_at(mj[10]), (3,))
    xfrc = _carray(_doubles_at(mj[11]), (6,))
    R, origin = work[_R:_R + 9].reshape((3, 3)), work[_ORIGIN:_ORIGIN + 3]
    p, e, v, w = work[_P:_P + 3], work[_E:_E + 3], work[_V:_V + 3], work[_W:_W + 3]
    E = work[_EDGE_FRAME:_EDGE_FRAME + 9].reshape((3, 3))
    applied, no_wrench = work[_APPLIED:_APPLIED + 6], work[_ZEROS:_ZEROS + 6]
    _mj_call(mj[2], m, d)  # mj_kinematics
    _mj_call(mj[3], m, d)  # mj_comPos
    jacp, jacr, jt_u, minv_jt_u = jac[0:3], jac[3:6], jac[6:7], jac[7:8]
    _mj_call_arrays(mj[4], m, d, jacp.ctypes.data, jacr.ctypes.data, mj[6])  # mj_jacSite at the site
    finite = edge_in_object(site_pos, site_mat, jacp, jacr, qvel, R, origin, p, E, v, w, jt_u, e)
    if not math.isfinite(finite):
        return NONFINITE
    _mj_call_arrays(mj[5], m, d, minv_jt_u.ctypes.data, jt_u.ctypes.data, 1)  # mj_solveM, one row
    inverse_mass = 0.0
    for k in range(nv):
        inverse_mass += jt_u[0, k] * minv_jt_u[0, k]
    edge_mass_kg = 1.0 / inverse_mass if inverse_mass > 0.0 else math.inf
    work[_EDGE_MASS] = edge_mass_kg
    status = advance_cuts(planes, geometry, n_cuts, bounds, params, p, e, v, w, work[_DT], edge_mass_kg, out,
                          totals)
    if status != NEW_CUT:
        work[_FORCE] = apply_wrench(R, out if status == CONTACT else no_wrench, site_pos, com, applied, xfrc)
    return status
