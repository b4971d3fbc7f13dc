"""The arm's rigid-body terms for a serial chain of revolute joints, in one compiled call.

`ArmDynamics` needs, every control step: the mass matrix M (CRBA), the non-linear effects
C dq + g (RNEA at zero joint acceleration), the TCP pose, its Jacobian in the base frame at the TCP
(pinocchio's LOCAL_WORLD_ALIGNED) and its drift J_dot dq (the classical acceleration at ddq = 0).
Pinocchio computes them in seven calls whose Python-to-C++ crossings and result copies cost more
than the arithmetic for seven joints; here they are one loop over the chain, in world-frame
spatial algebra (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 2, 5 and 6):

  joint i: axis z_i through p_i, motion subspace S_i = (p_i x z_i, z_i)  [linear; angular]
  V_i = V_{i-1} + S_i dq_i,   A_i = A_{i-1} + (V_i x S_i) dq_i,   A_0 = -g   (spatial, at the origin)
  F_i = I_i A_i + V_i x* (I_i V_i),   tau_i = S_i . sum_{k >= i} F_k           (RNEA, Eq. 5.9-5.11)
  M_ij = S_i . (sum_{k >= max(i, j)} I_k) S_j                                  (CRBA, Eq. 6.5)

with I_k the k-th body's spatial inertia about the world origin. The model's geometry, inertias,
armature and gravity are read from the pinocchio model once (`SerialChain.from_model`), so the two
agree to rounding (tests/control/test_rigid_body.py compares every term on random states); a model
that is not such a chain (a prismatic or free joint, a branch, nq != nv) returns None and keeps
pinocchio's calls.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from skills.control.kernels import jit

_PACKED_FIELDS = ("placement_R", "placement_p", "axis", "mass_kg", "com_m", "inertia_com", "armature",
                  "gravity_m_s2", "tcp_R", "tcp_p")
"""`SerialChain.packed`'s order; `unpack` slices the same order."""
_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class SerialChain:
    """The chain's constant data, in each joint's parent frame (arrays for the compiled kernel)."""

    placement_R: np.ndarray
    """(n, 3, 3): rotation of joint i's frame at q_i = 0 in its parent's frame."""
    placement_p: np.ndarray
    """(n, 3): origin of joint i's frame in its parent's frame (m)."""
    axis: np.ndarray
    """(n, 3): joint i's rotation axis in its own frame (unit)."""
    mass_kg: np.ndarray
    """(n,): mass of body i."""
    com_m: np.ndarray
    """(n, 3): centre of mass of body i in joint i's frame."""
    inertia_com: np.ndarray
    """(n, 3, 3): rotational inertia of body i about its centre of mass, joint i's frame (kg m^2)."""
    armature: np.ndarray
    """(n,): reflected rotor inertia added to M's diagonal (kg m^2), as pinocchio's crba does."""
    gravity_m_s2: np.ndarray
    """(3,): gravity in the base frame."""
    tcp_R: np.ndarray
    """(3, 3): TCP frame rotation in the last joint's frame."""
    tcp_p: np.ndarray
    """(3,): TCP origin in the last joint's frame (m)."""

    @classmethod
    def from_model(cls, model, tcp_frame_id: int) -> SerialChain | None:
        """The chain of a pinocchio model, or None if it is not a serial chain of revolute joints
        with the TCP on its last joint."""
        n = model.nv
        if model.nq != n or model.njoints != n + 1:
            return None
        axes = []
        for i in range(1, model.njoints):
            joint = model.joints[i]
            name = joint.shortname()
            if model.parents[i] != i - 1 or joint.nq != 1 or joint.nv != 1 or joint.idx_v != i - 1:
                return None
            if name.startswith("JointModelR") and name[len("JointModelR"):] in _AXES:
                axes.append(_AXES[name[len("JointModelR"):]])
            elif name == "JointModelRevoluteUnaligned":
                axes.append(tuple(np.asarray(joint.extract().axis, dtype=float)))
            else:
                return None
        frame = model.frames[tcp_frame_id]
        if frame.parentJoint != n:
            return None
        placements = [model.jointPlacements[i] for i in range(1, n + 1)]
        inertias = [model.inertias[i] for i in range(1, n + 1)]
        return cls(
            placement_R=np.array([np.asarray(X.rotation) for X in placements]),
            placement_p=np.array([np.asarray(X.translation) for X in placements]),
            axis=np.array(axes, dtype=float),
            mass_kg=np.array([float(inertia.mass) for inertia in inertias]),
            com_m=np.array([np.asarray(inertia.lever) for inertia in inertias]),
            inertia_com=np.array([np.asarray(inertia.inertia) for inertia in inertias]),
            armature=np.asarray(model.armature, dtype=float).copy(),
            gravity_m_s2=np.asarray(model.gravity.linear, dtype=float).copy(),
            tcp_R=np.asarray(frame.placement.rotation).copy(),
            tcp_p=np.asarray(frame.placement.translation).copy(),
        )

    def terms(self, q: np.ndarray, dq: np.ndarray, M: np.ndarray, nle: np.ndarray, H: np.ndarray,
              J: np.ndarray, drift: np.ndarray) -> None:
        """M, C dq + g, the TCP pose H (4x4), its Jacobian J (6 x n, base frame at the TCP) and drift
        J_dot dq (6) at (q, dq), written in place."""
        chain_terms(self.placement_R, self.placement_p, self.axis, self.mass_kg, self.com_m,
                    self.inertia_com, self.armature, self.gravity_m_s2, self.tcp_R, self.tcp_p,
                    q, dq, M, nle, H, J, drift)

    def bound_terms(self):
        """`terms` with the chain's constants bound, packed (one call and nine arguments less per
        control step: each argument of a compiled call costs about 0.1 us to dispatch)."""
        return partial(chain_terms_packed, self.packed())

    def packed(self) -> np.ndarray:
        """The constants in one flat array, in field order (`chain_terms_packed` and
        `chain_kinematics_packed` read it; `unpack` slices it back)."""
        return np.concatenate([np.ravel(getattr(self, name)) for name in _PACKED_FIELDS])

    def kinematics(self, q: np.ndarray, H: np.ndarray, J: np.ndarray) -> None:
        """The TCP pose H (4x4) and Jacobian J (6 x n, base frame at the TCP) at q, in place."""
        chain_kinematics(self.placement_R, self.placement_p, self.axis, self.tcp_R, self.tcp_p, q, H, J)


@jit
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@jit
def _advance(R, p, PR, Pp, u, angle, R_new):
    """(R, p) <- (R, p) x placement (PR, Pp) x rotation about the unit axis u by `angle`, in place;
    returns the axis in the world."""
    for r in range(3):
        R_new[r, 0] = p[r] + R[r, 0] * Pp[0] + R[r, 1] * Pp[1] + R[r, 2] * Pp[2]
    p[0], p[1], p[2] = R_new[0, 0], R_new[1, 0], R_new[2, 0]
    for r in range(3):
        for c in range(3):
            R_new[r, c] = R[r, 0] * PR[0, c] + R[r, 1] * PR[1, c] + R[r, 2] * PR[2, c]
    ux, uy, uz = u[0], u[1], u[2]
    cq, sq = np.cos(angle), np.sin(angle)
    vq = 1.0 - cq
    # Rodrigues: rotation about the unit axis u
    E00, E01, E02 = cq + ux * ux * vq, ux * uy * vq - uz * sq, ux * uz * vq + uy * sq
    E10, E11, E12 = uy * ux * vq + uz * sq, cq + uy * uy * vq, uy * uz * vq - ux * sq
    E20, E21, E22 = uz * ux * vq - uy * sq, uz * uy * vq + ux * sq, cq + uz * uz * vq
    for r in range(3):
        a, b, c = R_new[r, 0], R_new[r, 1], R_new[r, 2]
        R[r, 0] = a * E00 + b * E10 + c * E20
        R[r, 1] = a * E01 + b * E11 + c * E21
        R[r, 2] = a * E02 + b * E12 + c * E22
    return (R[0, 0] * ux + R[0, 1] * uy + R[0, 2] * uz,
            R[1, 0] * ux + R[1, 1] * uy + R[1, 2] * uz,
            R[2, 0] * ux + R[2, 1] * uy + R[2, 2] * uz)


@jit
def _tcp_pose_and_jacobian(R, p, S, tcp_R, tcp_p, H, J):
    """H = (R, p) x TCP placement; J's columns from the motion subspaces S about the origin (rows
    n x 6), moved to the TCP point: v_tcp = v_O + w x p_tcp. Returns p_tcp."""
    for r in range(3):
        H[r, 3] = p[r] + R[r, 0] * tcp_p[0] + R[r, 1] * tcp_p[1] + R[r, 2] * tcp_p[2]
        for c in range(3):
            H[r, c] = R[r, 0] * tcp_R[0, c] + R[r, 1] * tcp_R[1, c] + R[r, 2] * tcp_R[2, c]
        H[3, r] = 0.0
    H[3, 3] = 1.0
    px, py, pz = H[0, 3], H[1, 3], H[2, 3]
    for j in range(S.shape[0]):
        w0, w1, w2 = S[j, 3], S[j, 4], S[j, 5]
        a0, a1, a2 = _cross(w0, w1, w2, px, py, pz)
        J[0, j] = S[j, 0] + a0
        J[1, j] = S[j, 1] + a1
        J[2, j] = S[j, 2] + a2
        J[3, j], J[4, j], J[5, j] = w0, w1, w2
    return px, py, pz


@jit
def chain_kinematics(placement_R, placement_p, axis, tcp_R, tcp_p, q, H, J):
    """The TCP pose H (4x4) and Jacobian J (6 x n, base frame at the TCP) at q only."""
    n = q.shape[0]
    R = np.eye(3)
    p = np.zeros(3)
    S = np.empty((n, 6))
    R_new = np.empty((3, 3))
    for i in range(n):
        z0, z1, z2 = _advance(R, p, placement_R[i], placement_p[i], axis[i], q[i], R_new)
        l0, l1, l2 = _cross(p[0], p[1], p[2], z0, z1, z2)
        S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5] = l0, l1, l2, z0, z1, z2
    _tcp_pose_and_jacobian(R, p, S, tcp_R, tcp_p, H, J)


@jit
def chain_terms(placement_R, placement_p, axis, mass, com, inertia_com, armature, gravity,
                tcp_R, tcp_p, q, dq, M, nle, H, J, drift):
    """See the module doc; spatial vectors are (linear, angular) about the world origin."""
    n = q.shape[0]
    R = np.eye(3)
    p = np.zeros(3)
    S = np.empty((n, 6))
    V = np.zeros(6)
    A = np.zeros(6)  # with gravity, for C dq + g
    A_drift = np.zeros(6)  # without, for J_dot dq
    A[0], A[1], A[2] = -gravity[0], -gravity[1], -gravity[2]
    F = np.empty((n, 6))
    inertia = np.empty((n, 6, 6))
    R_new = np.empty((3, 3))
    h = np.empty(6)  # I_i V_i
    f = np.empty(6)  # I_i A_i
    for i in range(n):
        z0, z1, z2 = _advance(R, p, placement_R[i], placement_p[i], axis[i], q[i], R_new)
        l0, l1, l2 = _cross(p[0], p[1], p[2], z0, z1, z2)
        S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5] = l0, l1, l2, z0, z1, z2
        # velocity and velocity-product acceleration (V_i x S_i) dq_i
        qd = dq[i]
        for k in range(6):
            V[k] += S[i, k] * qd
        c0, c1, c2 = _cross(V[3], V[4], V[5], l0, l1, l2)
        d0, d1, d2 = _cross(V[0], V[1], V[2], z0, z1, z2)
        e0, e1, e2 = _cross(V[3], V[4], V[5], z0, z1, z2)
        ax = ((c0 + d0) * qd, (c1 + d1) * qd, (c2 + d2) * qd, e0 * qd, e1 * qd, e2 * qd)
        for k in range(6):
            A[k] += ax[k]
            A_drift[k] += ax[k]
        # spatial inertia of body i about the origin: [[m E, -m [c]], [m [c], I_c - m [c][c]]]
        m = mass[i]
        lc = com[i]
        cx = p[0] + R[0, 0] * lc[0] + R[0, 1] * lc[1] + R[0, 2] * lc[2]
        cy = p[1] + R[1, 0] * lc[0] + R[1, 1] * lc[1] + R[1, 2] * lc[2]
        cz = p[2] + R[2, 0] * lc[0] + R[2, 1] * lc[1] + R[2, 2] * lc[2]
        Ii = inertia[i]
        Ic = inertia_com[i]
        for r in range(3):
            for c in range(3):
                s = 0.0
                for k in range(3):
                    s += R[r, k] * (Ic[k, 0] * R[c, 0] + Ic[k, 1] * R[c, 1] + Ic[k, 2] * R[c, 2])
                Ii[3 + r, 3 + c] = s
                Ii[r, c] = m if r == c else 0.0
        C = ((0.0, -cz, cy), (cz, 0.0, -cx), (-cy, cx, 0.0))
        for r in range(3):
            for c in range(3):
                mc = m * C[r][c]
                Ii[r, 3 + c] = -mc
                Ii[3 + r, c] = mc
                Ii[3 + r, 3 + c] -= m * (C[r][0] * C[0][c] + C[r][1] * C[1][c] + C[r][2] * C[2][c])
        # body force F_i = I_i A_i + V_i x* (I_i V_i)
        for r in range(6):
            sh = 0.0
            sf = 0.0
            for c in range(6):
                sh += Ii[r, c] * V[c]
                sf += Ii[r, c] * A[c]
            h[r] = sh
            f[r] = sf
        # force cross product (v, w) x* (hl, ha) = (w x hl, v x hl + w x ha)
        g0, g1, g2 = _cross(V[3], V[4], V[5], h[0], h[1], h[2])
        k0, k1, k2 = _cross(V[0], V[1], V[2], h[0], h[1], h[2])
        m0, m1, m2 = _cross(V[3], V[4], V[5], h[3], h[4], h[5])
        F[i, 0], F[i, 1], F[i, 2] = f[0] + g0, f[1] + g1, f[2] + g2
        F[i, 3], F[i, 4], F[i, 5] = f[3] + k0 + m0, f[4] + k1 + m1, f[5] + k2 + m2
    # backward: subtree forces and composite inertias
    f_sub = np.zeros(6)
    I_sub = np.zeros((6, 6))
    IS = np.empty(6)
    for i in range(n - 1, -1, -1):
        s = 0.0
        for k in range(6):
            f_sub[k] += F[i, k]
            s += S[i, k] * f_sub[k]
        nle[i] = s
        for r in range(6):
            for c in range(6):
                I_sub[r, c] += inertia[i, r, c]
        for r in range(6):
            s = 0.0
            for c in range(6):
                s += I_sub[r, c] * S[i, c]
            IS[r] = s
        for j in range(i + 1):
            s = 0.0
            for k in range(6):
                s += S[j, k] * IS[k]
            M[i, j] = s
            M[j, i] = s
        M[i, i] += armature[i]
    # TCP pose, Jacobian at the TCP (base frame) and classical drift acceleration
    px, py, pz = _tcp_pose_and_jacobian(R, p, S, tcp_R, tcp_p, H, J)
    # classical acceleration of the TCP point: a_O + alpha x p + w x (v_O + w x p)
    b0, b1, b2 = _cross(A_drift[3], A_drift[4], A_drift[5], px, py, pz)
    t0, t1, t2 = _cross(V[3], V[4], V[5], px, py, pz)
    u0, u1, u2 = _cross(V[3], V[4], V[5], V[0] + t0, V[1] + t1, V[2] + t2)
    drift[0] = A_drift[0] + b0 + u0
    drift[1] = A_drift[1] + b1 + u1
    drift[2] = A_drift[2] + b2 + u2
    drift[3], drift[4], drift[5] = A_drift[3], A_drift[4], A_drift[5]


@jit
def unpack(packed, n):
    """`SerialChain.packed()` of an n-joint chain back into its fields (views, in field order)."""
    placement_R = packed[0:9 * n].reshape((n, 3, 3))
    o = 9 * n
    placement_p = packed[o:o + 3 * n].reshape((n, 3))
    o += 3 * n
    axis = packed[o:o + 3 * n].reshape((n, 3))
    o += 3 * n
    mass = packed[o:o + n]
    o += n
    com = packed[o:o + 3 * n].reshape((n, 3))
    o += 3 * n
    inertia_com = packed[o:o + 9 * n].reshape((n, 3, 3))
    o += 9 * n
    armature = packed[o:o + n]
    o += n
    gravity = packed[o:o + 3]
    tcp_R = packed[o + 3:o + 12].reshape((3, 3))
    tcp_p = packed[o + 12:o + 15]
    return placement_R, placement_p, axis, mass, com, inertia_com, armature, gravity, tcp_R, tcp_p


@jit
def chain_terms_packed(packed, q, dq, M, nle, H, J, drift):
    """`chain_terms` with the chain's constants as one `SerialChain.packed()` array."""
    placement_R, placement_p, axis, mass, com, inertia_com, armature, gravity, tcp_R, tcp_p = \
        unpack(packed, q.shape[0])
    chain_terms(placement_R, placement_p, axis, mass, com, inertia_com, armature, gravity, tcp_R, tcp_p,
                q, dq, M, nle, H, J, drift)


@jit
def chain_kinematics_packed(packed, q, H, J):
    """`chain_kinematics` with the chain's constants as one `SerialChain.packed()` array."""
    placement_R, placement_p, axis, _, _, _, _, _, tcp_R, tcp_p = unpack(packed, q.shape[0])
    chain_kinematics(placement_R, placement_p, axis, tcp_R, tcp_p, q, H, J)
