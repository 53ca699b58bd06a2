"""Compiled (numba) kernels of the kinematics: Jacobian columns, point Jacobians, assembly.

The kernels calling one another live in this one file on purpose: numba's on-disk cache of a
function is invalidated only by changes to the function's own file.

All arrays are SI (m, rad) and expressed in the model's world frame (the original frame O when
the caller passes vehicle coordinates in O). Jacobians are [linear velocity of the point;
angular velocity] per unit rate of the active coordinates, both in world axes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = [
    "SWIVEL_MIN_A",
    "SWIVEL_MIN_B",
    "assemble",
    "config_from_active",
    "log3",
    "swivel_angle",
    "update_kinematics",
]

SWIVEL_MIN_A = 1e-4  # below this |a| (sine of the S–W / g angle) ψ is undefined
SWIVEL_MIN_B = 1e-5  # m; below this |b| (elbow distance from the S–W line) ψ is undefined


@njit(cache=True, fastmath=False)
def swivel_angle(
    S: np.ndarray,
    E: np.ndarray,
    W: np.ndarray,
    g: np.ndarray,
    dS: np.ndarray,
    dE: np.ndarray,
    dW: np.ndarray,
    dg: np.ndarray,
    grad: np.ndarray,
) -> tuple[float, bool, float, float]:
    """ψ (rad), whether it is defined, |a|, |b| (m); writes dψ/dx into ``grad`` (n)."""
    n = grad.shape[0]
    d0, d1, d2 = W[0] - S[0], W[1] - S[1], W[2] - S[2]
    L = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if L < 1e-12:
        grad[:] = 0.0
        return 0.0, False, 0.0, 0.0
    u0, u1, u2 = d0 / L, d1 / L, d2 / L
    e0, e1, e2 = E[0] - S[0], E[1] - S[1], E[2] - S[2]
    gu = g[0] * u0 + g[1] * u1 + g[2] * u2
    eu = e0 * u0 + e1 * u1 + e2 * u2
    a0, a1, a2 = g[0] - gu * u0, g[1] - gu * u1, g[2] - gu * u2
    b0, b1, b2 = e0 - eu * u0, e1 - eu * u1, e2 - eu * u2
    na = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    nb = math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
    # a x b
    c0, c1, c2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    X = a0 * b0 + a1 * b1 + a2 * b2
    Y = u0 * c0 + u1 * c1 + u2 * c2
    if na < SWIVEL_MIN_A or nb < SWIVEL_MIN_B:
        grad[:] = 0.0
        return 0.0, False, na, nb
    psi = math.atan2(Y, X)
    inv = 1.0 / (X * X + Y * Y)
    for k in range(n):
        dd0, dd1, dd2 = dW[0, k] - dS[0, k], dW[1, k] - dS[1, k], dW[2, k] - dS[2, k]
        de0, de1, de2 = dE[0, k] - dS[0, k], dE[1, k] - dS[1, k], dE[2, k] - dS[2, k]
        ud = u0 * dd0 + u1 * dd1 + u2 * dd2
        du0, du1, du2 = (dd0 - u0 * ud) / L, (dd1 - u1 * ud) / L, (dd2 - u2 * ud) / L
        dg0, dg1, dg2 = dg[0, k], dg[1, k], dg[2, k]
        dgu = dg0 * u0 + dg1 * u1 + dg2 * u2
        gdu = g[0] * du0 + g[1] * du1 + g[2] * du2
        da0 = dg0 - dgu * u0 - gdu * u0 - gu * du0
        da1 = dg1 - dgu * u1 - gdu * u1 - gu * du1
        da2 = dg2 - dgu * u2 - gdu * u2 - gu * du2
        deu = de0 * u0 + de1 * u1 + de2 * u2
        edu = e0 * du0 + e1 * du1 + e2 * du2
        db0 = de0 - deu * u0 - edu * u0 - eu * du0
        db1 = de1 - deu * u1 - edu * u1 - eu * du1
        db2 = de2 - deu * u2 - edu * u2 - eu * du2
        dX = da0 * b0 + da1 * b1 + da2 * b2 + a0 * db0 + a1 * db1 + a2 * db2
        # da x b and a x db
        p0, p1, p2 = da1 * b2 - da2 * b1, da2 * b0 - da0 * b2, da0 * b1 - da1 * b0
        q0, q1, q2 = a1 * db2 - a2 * db1, a2 * db0 - a0 * db2, a0 * db1 - a1 * db0
        dY = du0 * c0 + du1 * c1 + du2 * c2 + u0 * (p0 + q0) + u1 * (p1 + q1) + u2 * (p2 + q2)
        grad[k] = (X * dY - Y * dX) * inv
    return psi, True, na, nb


REDUNDANT_ACTIVE = 0  # a redundant axis that is an active coordinate
REDUNDANT_PASSIVE = 1  # a redundant axis that is a passive (dummy) virtual slot
REDUNDANT_ELBOW = 2  # an arm's swivel angle


@njit(cache=True)
def config_from_active(
    x_virtual: np.ndarray,
    active: np.ndarray,
    src: np.ndarray,
    qidx: np.ndarray,
    coef: np.ndarray,
    continuous: np.ndarray,
    q: np.ndarray,
) -> None:
    """Pinocchio configuration ``q`` from the virtual-model vector (SI, all slots)."""
    for i in range(src.shape[0]):
        value = coef[i] * x_virtual[active[src[i]]]
        k = qidx[i]
        if continuous[i]:
            q[k] = np.cos(value)
            q[k + 1] = np.sin(value)
        else:
            q[k] = value


@njit(cache=True)
def _spatial_active(
    J: np.ndarray,
    src: np.ndarray,
    vidx: np.ndarray,
    coef: np.ndarray,
    support: np.ndarray,
    out: np.ndarray,
) -> None:
    """Columns of the world spatial Jacobian (at the world origin) of a body, per active
    coordinate: Pinocchio's columns of the body's supporting joints times the tangent map."""
    out[:, :] = 0.0
    for i in range(src.shape[0]):
        v = vidx[i]
        if support[v]:
            c = coef[i]
            k = src[i]
            for r in range(6):
                out[r, k] += c * J[r, v]


@njit(cache=True)
def _mul44(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> None:
    """``out = A @ B`` for 4 × 4 matrices, in loops (a BLAS call costs more at this size)."""
    for i in range(4):
        a0, a1, a2, a3 = A[i, 0], A[i, 1], A[i, 2], A[i, 3]
        for j in range(4):
            out[i, j] = a0 * B[0, j] + a1 * B[1, j] + a2 * B[2, j] + a3 * B[3, j]


@njit(cache=True)
def _point_linear(J6: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Linear-velocity Jacobian of point ``p`` of the body: v + ω × p per column."""
    for k in range(J6.shape[1]):
        wx, wy, wz = J6[3, k], J6[4, k], J6[5, k]
        out[0, k] = J6[0, k] + wy * p[2] - wz * p[1]
        out[1, k] = J6[1, k] + wz * p[0] - wx * p[2]
        out[2, k] = J6[2, k] + wx * p[1] - wy * p[0]


@njit(cache=True)
def assemble(
    J: np.ndarray,
    P: np.ndarray,
    support: np.ndarray,
    src: np.ndarray,
    vidx: np.ndarray,
    coef: np.ndarray,
    trunk_local: np.ndarray,
    down: np.ndarray,
    hand_local: np.ndarray,
    offset: np.ndarray,
    x_virtual: np.ndarray,
    redundant_kind: np.ndarray,
    redundant_index: np.ndarray,
    redundant_column: np.ndarray,
    cp_pose: np.ndarray,
    cp_jac: np.ndarray,
    points: np.ndarray,
    psi: np.ndarray,
    psi_jac: np.ndarray,
    psi_defined: np.ndarray,
    psi_measure: np.ndarray,
    r: np.ndarray,
    Jr: np.ndarray,
    J6: np.ndarray,
    dS: np.ndarray,
    dE: np.ndarray,
    dW: np.ndarray,
    dg: np.ndarray,
) -> None:
    """Everything the solver needs, from Pinocchio's joint Jacobian ``J`` and placements ``P``.

    ``P[0]`` is the trunk joint's placement; for arm ``a``, ``P[1+4a] .. P[4+4a]`` are those of
    its shoulder, elbow, wrist and hand joints; ``support[i]`` marks the tangent indices that move
    the body of ``P[i]``. Writes the control-point poses (hand ∘ offset) and 6 × n Jacobians, the
    points S, E, W, ψ with dψ/dx (the last defined ψ is kept where ψ is undefined), and the
    redundant coordinates r with their Jacobian. ``redundant_index`` is the virtual slot of a
    slot axis or the arm of an elbow axis; ``redundant_column`` the active coordinate of an active
    slot axis (else unused).
    """
    n = J6.shape[1]
    # trunk: downward direction and its differential dg = ω × g
    trunk = np.empty((4, 4))
    _mul44(P[0], trunk_local, trunk)
    g = np.zeros(3)
    for i in range(3):
        g[i] = trunk[i, 0] * down[0] + trunk[i, 1] * down[1] + trunk[i, 2] * down[2]
    _spatial_active(J, src, vidx, coef, support[0], J6)
    for k in range(n):
        wx, wy, wz = J6[3, k], J6[4, k], J6[5, k]
        dg[0, k] = wy * g[2] - wz * g[1]
        dg[1, k] = wz * g[0] - wx * g[2]
        dg[2, k] = wx * g[1] - wy * g[0]
    n_arms = hand_local.shape[0]
    hand = trunk  # the trunk's pose is not needed any more: the hand frame's scratch
    p = np.empty(3)  # the control point
    for a in range(n_arms):
        base = 1 + 4 * a
        for i in range(3):
            points[a, 0, i] = P[base, i, 3]
            points[a, 1, i] = P[base + 1, i, 3]
            points[a, 2, i] = P[base + 2, i, 3]
        S, E, W = points[a, 0], points[a, 1], points[a, 2]
        _spatial_active(J, src, vidx, coef, support[base], J6)
        _point_linear(J6, S, dS)
        _spatial_active(J, src, vidx, coef, support[base + 1], J6)
        _point_linear(J6, E, dE)
        _spatial_active(J, src, vidx, coef, support[base + 2], J6)
        _point_linear(J6, W, dW)
        value, defined, na, nb = swivel_angle(S, E, W, g, dS, dE, dW, dg, psi_jac[a])
        psi_defined[a] = defined
        psi_measure[a, 0] = na
        psi_measure[a, 1] = nb
        if defined:
            psi[a] = value
        # control point = hand frame ∘ offset
        _mul44(P[base + 3], hand_local[a], hand)
        pose = cp_pose[a]
        _mul44(hand, offset[a], pose)
        _spatial_active(J, src, vidx, coef, support[base + 3], J6)
        for i in range(3):
            p[i] = pose[i, 3]
        _point_linear(J6, p, cp_jac[a, :3])
        cp_jac[a, 3:] = J6[3:]
    # redundant coordinates
    for i in range(redundant_kind.shape[0]):
        kind = redundant_kind[i]
        idx = redundant_index[i]
        Jr[i, :] = 0.0
        if kind == REDUNDANT_ELBOW:
            r[i] = psi[idx]
            Jr[i, :] = psi_jac[idx]
        else:
            r[i] = x_virtual[idx]
            if kind == REDUNDANT_ACTIVE:
                Jr[i, redundant_column[i]] = 1.0


JOINT_PRISMATIC = 0  # translation along the axis
JOINT_REVOLUTE = 1  # rotation about the axis (also Pinocchio's unbounded revolute: cos/sin)


@njit(cache=True)
def forward(
    x_virtual: np.ndarray,
    active: np.ndarray,
    parent: np.ndarray,
    placement: np.ndarray,
    jtype: np.ndarray,
    axis: np.ndarray,
    jsrc: np.ndarray,
    jcoef: np.ndarray,
    jv: np.ndarray,
    oMi: np.ndarray,
    J: np.ndarray,
) -> None:
    """Forward kinematics and the world joint Jacobian of a chain of 1-DoF joints, computed the
    way Pinocchio does (``computeJointJacobians``: ``oMi`` placements, ``J`` columns
    [p × ω; ω] for a revolute joint through p, [a; 0] for a prismatic one), from the joint table
    of the Pinocchio model (:class:`~redundancy.kinematics.Kinematics` builds it and its tests
    compare the two). Joint ``j`` (1 … nj−1) has value ``jcoef[j] · x_virtual[active[jsrc[j]]]``."""
    nj = parent.shape[0]
    oMi[0] = np.eye(4)
    M = np.empty((4, 4))
    X = np.eye(4)
    for j in range(1, nj):
        value = jcoef[j] * x_virtual[active[jsrc[j]]]
        ax0, ax1, ax2 = axis[j, 0], axis[j, 1], axis[j, 2]
        X[:, :] = 0.0
        X[3, 3] = 1.0
        if jtype[j] == JOINT_PRISMATIC:
            X[0, 0] = X[1, 1] = X[2, 2] = 1.0
            X[0, 3], X[1, 3], X[2, 3] = ax0 * value, ax1 * value, ax2 * value
        else:
            c, s = math.cos(value), math.sin(value)
            t = 1.0 - c
            X[0, 0] = c + ax0 * ax0 * t
            X[0, 1] = ax0 * ax1 * t - ax2 * s
            X[0, 2] = ax0 * ax2 * t + ax1 * s
            X[1, 0] = ax1 * ax0 * t + ax2 * s
            X[1, 1] = c + ax1 * ax1 * t
            X[1, 2] = ax1 * ax2 * t - ax0 * s
            X[2, 0] = ax2 * ax0 * t - ax1 * s
            X[2, 1] = ax2 * ax1 * t + ax0 * s
            X[2, 2] = c + ax2 * ax2 * t
        P = oMi[parent[j]]
        L = placement[j]
        for r in range(3):
            for k in range(4):
                M[r, k] = P[r, 0] * L[0, k] + P[r, 1] * L[1, k] + P[r, 2] * L[2, k]
            M[r, 3] += P[r, 3]
        Oj = oMi[j]
        for r in range(3):
            for k in range(4):
                Oj[r, k] = M[r, 0] * X[0, k] + M[r, 1] * X[1, k] + M[r, 2] * X[2, k]
            Oj[r, 3] += M[r, 3]
        Oj[3, 0] = Oj[3, 1] = Oj[3, 2] = 0.0
        Oj[3, 3] = 1.0
        w0 = Oj[0, 0] * ax0 + Oj[0, 1] * ax1 + Oj[0, 2] * ax2
        w1 = Oj[1, 0] * ax0 + Oj[1, 1] * ax1 + Oj[1, 2] * ax2
        w2 = Oj[2, 0] * ax0 + Oj[2, 1] * ax1 + Oj[2, 2] * ax2
        v = jv[j]
        if jtype[j] == JOINT_PRISMATIC:
            J[0, v], J[1, v], J[2, v] = w0, w1, w2
            J[3, v] = J[4, v] = J[5, v] = 0.0
        else:
            p0, p1, p2 = Oj[0, 3], Oj[1, 3], Oj[2, 3]
            J[0, v] = p1 * w2 - p2 * w1
            J[1, v] = p2 * w0 - p0 * w2
            J[2, v] = p0 * w1 - p1 * w0
            J[3, v], J[4, v], J[5, v] = w0, w1, w2


@njit(cache=True)
def gather_placements(oMi: np.ndarray, ids: np.ndarray, P: np.ndarray) -> None:
    for i in range(ids.shape[0]):
        P[i] = oMi[ids[i]]


@njit(cache=True)
def log3(R: np.ndarray, out: np.ndarray) -> None:
    """Rotation vector (rad) of the rotation matrix ``R`` (the inverse of Rodrigues' formula)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    c = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    theta = math.acos(c)
    v0, v1, v2 = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    if theta < 1e-6:
        f = 0.5 + theta * theta / 12.0
        out[0], out[1], out[2] = f * v0, f * v1, f * v2
    elif theta < math.pi - 1e-4:
        f = theta / (2.0 * math.sin(theta))
        out[0], out[1], out[2] = f * v0, f * v1, f * v2
    else:  # near π: the axis from the symmetric part
        d = np.array([R[0, 0], R[1, 1], R[2, 2]])
        i = int(np.argmax(d))
        a = np.zeros(3)
        a[i] = math.sqrt(max(0.0, (d[i] - c) / (1.0 - c)))
        j, k = (i + 1) % 3, (i + 2) % 3
        a[j] = (R[j, i] + R[i, j]) / (2.0 * (1.0 - c) * a[i])
        a[k] = (R[k, i] + R[i, k]) / (2.0 * (1.0 - c) * a[i])
        sgn = 1.0 if (a[0] * v0 + a[1] * v1 + a[2] * v2) >= 0.0 else -1.0
        n = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
        for m in range(3):
            out[m] = sgn * theta * a[m] / n


@njit(cache=True)
def update_kinematics(x_virtual, K, B):  # type: ignore[no-untyped-def]
    """The whole compiled kinematics at ``x_virtual`` (SI): forward kinematics, placements and
    the assembled control points, Jacobians, swivel angles and redundant coordinates, written
    into the buffers ``B`` from the tables ``K`` (tuples in the order of
    :data:`~redundancy.kinematics.kinematics.COMPILED_TABLES` and ``COMPILED_BUFFERS``)."""
    (
        jparent,
        jplacement,
        jtype,
        jaxis,
        jsrc,
        jcoef,
        jv,
        joint_ids,
        support,
        src,
        vidx,
        coef,
        trunk_local,
        down,
        hand_local,
        offset,
        r_kind,
        r_index,
        r_column,
        active,
    ) = K
    (oMi, Jc, P, cp, cpJ, points, psi, psiJ, psidef, psimeas, r, Jr, J6, dS, dE, dW, dg) = B
    forward(x_virtual, active, jparent, jplacement, jtype, jaxis, jsrc, jcoef, jv, oMi, Jc)
    gather_placements(oMi, joint_ids, P)
    assemble(
        Jc,
        P,
        support,
        src,
        vidx,
        coef,
        trunk_local,
        down,
        hand_local,
        offset,
        x_virtual,
        r_kind,
        r_index,
        r_column,
        cp,
        cpJ,
        points,
        psi,
        psiJ,
        psidef,
        psimeas,
        r,
        Jr,
        J6,
        dS,
        dE,
        dW,
        dg,
    )
