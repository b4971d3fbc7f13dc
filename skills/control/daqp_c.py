"""DAQP's C library, called directly: the structs of its API and its functions, loaded by ctypes
from the installed `daqp` extension module (which exports the C API), so that compiled code (numba
calls ctypes functions in nopython mode) can set up, update and solve a DAQP workspace without
the Python interface's per-call cost (argument checks, copies, a dict per solve).

The layouts below are those of DAQP 0.11.0 (`include/types.h`, `include/api.h`). Any other
installed version is not used (`AVAILABLE` is False and `UNAVAILABLE_REASON` says why); neither is
this one if a set-up workspace does not read back as written (`_self_check`). Pointers are passed
to the C functions as 64-bit integers (the x86-64 calling convention passes both alike), so that
compiled code can hand over addresses it holds as integers. Compiled code calls the functions
through their addresses, given at run time (`call_setup`, `call_update`, `call_solve`), rather
than through ctypes objects, which numba would bake into the code and then not cache it.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import importlib.util
import platform

import numpy as np

VERSION = "0.11.0"
"""The DAQP version whose struct layouts are written here."""

UPDATE_ALL = 1 | 2 | 4 | 8 | 16
"""DAQP_UPDATE_Rinv | _M | _v | _d | _sense: every part of the LDP from the problem."""

_P = ctypes.c_void_p
_D = ctypes.c_double
_I = ctypes.c_int


class Problem(ctypes.Structure):
    """DAQPProblem: min 1/2 x'Hx + f'x, blower <= [x; A x] <= bupper (the first ms rows simple)."""

    _fields_ = [("n", _I), ("m", _I), ("ms", _I), ("H", _P), ("f", _P), ("A", _P), ("bupper", _P),
                ("blower", _P), ("sense", _P), ("break_points", _P), ("nh", _I), ("problem_type", _I)]


class Settings(ctypes.Structure):
    """DAQPSettings."""

    _fields_ = [("primal_tol", _D), ("dual_tol", _D), ("zero_tol", _D), ("pivot_tol", _D),
                ("progress_tol", _D), ("cycle_tol", _I), ("iter_limit", _I), ("fval_bound", _D),
                ("eps_prox", _D), ("eta_prox", _D), ("rho_soft", _D), ("rel_subopt", _D), ("abs_subopt", _D),
                ("sing_tol", _D), ("refactor_tol", _D), ("time_limit", _D), ("w_soft", _D),
                ("eq_reduction", _I), ("presolve", _I)]


class Result(ctypes.Structure):
    """DAQPResult: x and lam point to caller-owned buffers."""

    _fields_ = [("x", _P), ("lam", _P), ("fval", _D), ("soft_slack", _D), ("exitflag", _I), ("iter", _I),
                ("nodes", _I), ("solve_time", _D), ("setup_time", _D)]


class Workspace(ctypes.Structure):
    """DAQPWorkspace (allocated by the caller, zeroed, like the Python interface's calloc)."""

    _fields_ = [("qp", _P), ("n", _I), ("m", _I), ("ms", _I), ("M", _P), ("dupper", _P), ("dlower", _P),
                ("Rinv", _P), ("v", _P), ("sense", _P), ("scaling", _P), ("RinvD", _P), ("x", _P),
                ("xold", _P), ("lam", _P), ("lam_star", _P), ("u", _P), ("fval", _D), ("L", _P), ("D", _P),
                ("xldl", _P), ("zldl", _P), ("reuse_ind", _I), ("WS", _P), ("n_active", _I),
                ("iterations", _I), ("sing_ind", _I), ("prox_mask", _P), ("n_prox", _I), ("soft_slack", _D),
                ("settings", _P), ("bnb", _P), ("outer_iter", _I), ("hierarchy", _P), ("avi", _P), ("eq", _P),
                ("timer", _P), ("Mu", _P), ("rho_ls", _P), ("rho_us", _P), ("w_ls", _P), ("w_us", _P),
                ("state", _I)]


PROBLEM_SENSE_WORD = Problem.sense.offset // 8
"""Index of `Problem.sense` in the problem struct read as int64 words."""
WORKSPACE_SENSE_WORD = Workspace.sense.offset // 8
"""Index of `Workspace.sense` (DAQP's constraint states) in the workspace read as int64 words."""
RESULT_EXITFLAG_INT = Result.exitflag.offset // 4
"""Index of `Result.exitflag` in the result struct read as int32 words."""
SETTINGS_PRIMAL_TOL = Settings.primal_tol.offset // 8
"""Index of `Settings.primal_tol` in the settings struct read as float64 words."""


def _load() -> tuple[ctypes.CDLL | None, str]:
    try:
        installed = importlib.metadata.version("daqp")
    except importlib.metadata.PackageNotFoundError:
        return None, "daqp is not installed"
    if installed != VERSION:
        return None, f"daqp {installed} is installed; the C structs here are those of daqp {VERSION}"
    if platform.machine() not in ("x86_64", "AMD64") or ctypes.sizeof(ctypes.c_void_p) != 8:
        return None, f"pointers are passed as 64-bit integers (x86-64 only), this is {platform.machine()}"
    spec = importlib.util.find_spec("daqp")
    if spec is None or spec.origin is None:
        return None, "daqp's extension module was not found"
    try:
        return ctypes.CDLL(spec.origin), ""
    except OSError as exc:
        return None, f"daqp's extension module could not be loaded ({exc})"


_lib, UNAVAILABLE_REASON = _load()
_W64, _I32 = ctypes.c_int64, ctypes.c_int


def _function(name: str, restype, *argtypes):
    f = getattr(_lib, name)
    f.restype, f.argtypes = restype, list(argtypes)
    return f


def _address(f) -> int:
    return ctypes.cast(f, ctypes.c_void_p).value


if _lib is not None:
    setup_daqp_main = _function("setup_daqp_main", _I32, _W64, _W64, _W64, _I32)
    """int setup_daqp_main(DAQPProblem*, DAQPWorkspace*, c_float* setup_time, int init_mask)"""
    daqp_update_ldp = _function("daqp_update_ldp", _I32, _I32, _W64, _W64)
    """int daqp_update_ldp(int mask, DAQPWorkspace*, DAQPProblem*)"""
    daqp_solve = _function("daqp_solve", None, _W64, _W64)
    """void daqp_solve(DAQPResult*, DAQPWorkspace*)"""
    allocate_daqp_settings = _function("allocate_daqp_settings", None, _W64)
    free_daqp_workspace = _function("free_daqp_workspace", None, _W64)
    free_daqp_ldp = _function("free_daqp_ldp", None, _W64)
    SETUP_ADDRESS, UPDATE_ADDRESS, SOLVE_ADDRESS = (_address(f) for f in (setup_daqp_main, daqp_update_ldp,
                                                                          daqp_solve))
    """Addresses of setup_daqp_main, daqp_update_ldp and daqp_solve (for `call_*`)."""


def struct_words(struct: ctypes.Structure, dtype) -> np.ndarray:
    """A numpy view of a ctypes struct's memory (compiled code reads and writes its fields there)."""
    return np.frombuffer((ctypes.c_char * ctypes.sizeof(struct)).from_buffer(struct), dtype=dtype)


def settings_of(work: Workspace) -> Settings:
    """The settings struct a workspace points to."""
    return Settings.from_address(work.settings)


def _self_check() -> str:
    """Set up and solve a 2-variable QP through the structs; '' if everything reads back as written."""
    H = np.array([[2.0, 0.0], [0.0, 2.0]])
    f = np.array([-2.0, -4.0])
    A = np.array([[1.0, 1.0]])
    bu, bl = np.array([10.0, 10.0, 1.0]), np.array([-10.0, -10.0, -10.0])
    sense = np.zeros(3, dtype=np.intc)
    x, lam, t = np.zeros(2), np.zeros(3), np.zeros(1)
    qp = Problem(2, 3, 2, H.ctypes.data, f.ctypes.data, A.ctypes.data, bu.ctypes.data, bl.ctypes.data,
                 sense.ctypes.data, None, 0, 0)
    work = Workspace()
    allocate_daqp_settings(ctypes.addressof(work))
    try:
        s = settings_of(work)
        if (s.primal_tol, s.dual_tol, s.iter_limit, s.cycle_tol, s.presolve) != (1e-6, 1e-12, 10000, 10, 1):
            return "DAQP's default settings do not read back as daqp 0.11.0 writes them"
        if setup_daqp_main(ctypes.addressof(qp), ctypes.addressof(work), t.ctypes.data, 0) < 0:
            return "a test problem could not be set up"
        if (work.n, work.m, work.ms, work.qp) != (2, 3, 2, ctypes.addressof(qp)) or not work.sense:
            return "the workspace does not read back as daqp 0.11.0 lays it out"
        res = Result(x.ctypes.data, lam.ctypes.data)
        daqp_solve(ctypes.addressof(res), ctypes.addressof(work))
        # optimum of (x0 - 1)^2 + (x1 - 2)^2 with x0 + x1 <= 1: x = (0, 1), multiplier 2
        if res.exitflag != 1 or not np.allclose(x, [0.0, 1.0]) or not np.isclose(lam[2], 2.0):
            return f"a test problem was solved wrongly (exit flag {res.exitflag}, x {x}, lam {lam})"
        return ""
    finally:
        free_daqp_workspace(ctypes.addressof(work))
        free_daqp_ldp(ctypes.addressof(work))


if _lib is not None:
    _problem = _self_check()
    if _problem:
        UNAVAILABLE_REASON = f"daqp {VERSION}'s C library does not behave as expected: {_problem}"
        _lib = None

AVAILABLE = _lib is not None
"""True when DAQP's C library is used directly (else `UNAVAILABLE_REASON` says why)."""


try:
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - only where numba has no wheel
    intrinsic = None

if intrinsic is not None:
    # numba's cache of the kernel that uses these (`qp_kernels.solve_w`) is keyed on qp_kernels.py:
    # after changing them here, touch that file so that the kernel is compiled anew
    _i32, _i64 = ir.IntType(32), ir.IntType(64)

    def _call(builder, address, result, arguments, values):
        function = builder.inttoptr(address, ir.FunctionType(result, arguments).as_pointer())
        return builder.call(function, [v if t == _i64 else builder.trunc(v, t) for t, v in
                                       zip(arguments, values, strict=True)])

    @intrinsic
    def call_setup(typingctx, address, problem, workspace, setup_time):
        """setup_daqp_main(problem, workspace, setup_time, 0) at `address` (compiled code only)."""
        def codegen(context, builder, signature, args):
            return _call(builder, args[0], _i32, [_i64, _i64, _i64, _i32], [*args[1:], ir.Constant(_i32, 0)])
        return types.int32(types.int64, types.int64, types.int64, types.int64), codegen

    @intrinsic
    def call_update(typingctx, address, mask, workspace, problem):
        """daqp_update_ldp(mask, workspace, problem) at `address` (compiled code only)."""
        def codegen(context, builder, signature, args):
            return _call(builder, args[0], _i32, [_i32, _i64, _i64], args[1:])
        return types.int32(types.int64, types.int64, types.int64, types.int64), codegen

    @intrinsic
    def call_solve(typingctx, address, result, workspace):
        """daqp_solve(result, workspace) at `address` (compiled code only)."""
        def codegen(context, builder, signature, args):
            _call(builder, args[0], ir.VoidType(), [_i64, _i64], args[1:])
            return context.get_dummy_value()
        return types.void(types.int64, types.int64, types.int64), codegen
