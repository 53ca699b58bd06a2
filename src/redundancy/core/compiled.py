"""The control cycle compiled as one numba function (the fast path of the core).

It runs, after the inputs have passed validation, the same steps as the reference cycle in
:mod:`redundancy.core.core` (``RedundancySolutionCore._reference_cycle``): units → SI, vehicle
coordinates into the original frame O, the compiled forward kinematics, the latches, the tasks of
the :class:`~redundancy.core.plan.CyclePlan`, the solver step of
:mod:`redundancy.solver.compiled`, the swivel-limit verification at the commanded configuration,
the vehicle's odometry range and the outputs. The tests run both paths side by side.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .._views import borrowed, unowned
from ..kinematics.distance import collision_distances, distance_rows
from ..kinematics.kernels import log3, update_kinematics
from ..solver.compiled import solve_step_compiled
from ..solver.differential import drive_columns, drive_step
from ..solver.limit_avoidance import preferred_step
from .escape import attraction_step, track
from .lead import FOLLOWING, follow_base, remember
from .plan import ARM_HELD, ARM_MOVING, ELBOW_HOLD
from .workspace import (
    COLLISION,
    ESCAPE,
    KINEMATIC_BUFFERS,
    KINEMATIC_TABLES,
    LEAD,
    PARAMETERS,
    PLAN,
    STATE,
)

__all__ = [
    "compiled_cycle",
    "inputs_look_valid",
    "limit_command",
    "packed_cycle",
    "packed_execute",
    "packed_values",
    "scratch_size",
    "values_at",
]


@njit(cache=True)
def _smoothstep(value: float, off: float, on: float) -> float:
    t = min(1.0, max(0.0, (value - off) / (on - off)))
    return t * t * (3.0 - 2.0 * t)


@njit(cache=True)
def collision_constraints(K, B, Col, dt, Z, o):  # type: ignore[no-untyped-def]
    """The distances of the collision pairs at the configuration of ``B`` and, with avoidance
    on, the inequality rows J_d Δx ≥ b of the pairs closer than the influence distance
    (b = −ξ dt (d − d_safe)/(d_influence − d_safe), the velocity damper over one period).
    Writes ``Col``'s buffers and result [min distance, closest pair, rows]; returns (rows J,
    bounds b, row count), J and b copied into the scratch ``Z`` from ``o`` on (room for every
    row of ``Col``'s row buffer: the solver may change them, the buffer stays the kernel's)."""
    (joint, local, kind, param, bound, pairs, support, world, dist, wa, wb, normal, rows, which,
     result, sc) = Col  # fmt: skip
    enabled, d_safe, d_infl, xi = sc[0] != 0.0, sc[1], sc[2], sc[3]
    closest = collision_distances(
        B[0], joint, local, kind, param, bound, pairs, d_infl, world, dist, wa, wb, normal
    )
    result[0] = dist[closest] if closest >= 0 else np.inf
    result[1] = closest
    mc = 0
    if enabled:
        mc = distance_rows(
            B[1], K[9], K[10], K[11], support, pairs, dist, wa, wb, normal, d_infl, rows, which
        )
    result[2] = mc
    result[3] = 0.0
    nx = rows.shape[1]
    cJ = borrowed(Z, o, (mc, nx))
    cJ[:, :] = rows[:mc]
    cb = borrowed(Z, o + rows.shape[0] * nx, (mc,))
    for i in range(mc):
        cb[i] = -xi * dt * (dist[which[i]] - d_safe) / (d_infl - d_safe)
    return cJ, cb, mc


@njit(cache=True)
def compiled_cycle(q_port, xyzr, redun, has_redun, K, B, C, S, plan, par, out, Col, Z):  # type: ignore[no-untyped-def]
    """One cycle. ``K`` kinematic tables, ``B``/``C`` kinematic buffers (current configuration /
    verification), ``S`` state, ``plan`` the cycle plan, ``par`` parameters, ``out`` outputs
    (q_ref, xyzr_out, redun_out, status), ``Col`` the collision tables and buffers, ``Z`` the
    scratch of the cycle's temporaries (:func:`scratch_size` floats; nothing in it outlives the
    cycle). Inputs are validated port values."""
    (
        to_si,
        vehicle_slots,
        vehicle_cols,
        redundant_to_si,
        model_lower,
        model_upper,
        weights,
        max_step,
    ) = par[0]
    (
        dt,
        pos_tol,
        ang_tol,
        red_ang_tol,
        max_lin,
        max_ang,
        a_off,
        a_on,
        b_off,
        b_on,
        thr,
        lmax,
        margin,
        limit_margin,
        limit_gain,
    ) = par[1]
    max_iter = par[2]
    differential = par[4] != 0  # a differential base: no sideways steps (solver.differential)
    frame, held_pose, held_swivel, latch, redun_ref, redun_init, prev_q, has_prev = S[:8]
    escape_arm, escape_goal, escape_gain = S[8], S[9], S[10][0]  # the way out of a stall (.escape)
    (
        free,
        lower,
        upper,
        arm_role,
        elbow_task,
        elbow_redun,
        coord_cols,
        coord_redun,
        coord_tol,
        sw_on,
        sw_lo_true,
        sw_hi_true,
    ) = plan
    q_ref, xyzr_out, redun_out, status = out
    active = K[19]
    cp, cpJ, psi, psiJ, psidef, psimeas, r = B[3], B[4], B[6], B[7], B[8], B[9], B[10]
    n = active.shape[0]
    n_arms = cp.shape[0]
    ns = to_si.shape[0]
    n_task = 6 * n_arms + n_arms + coord_cols.shape[0]
    # the temporaries, in the scratch (the order of scratch_size)
    q_odom = borrowed(Z, 0, (ns,))
    x_virtual = borrowed(Z, ns, (ns,))
    dq = borrowed(Z, 2 * ns, (ns,))
    o = 3 * ns
    x = borrowed(Z, o, (n,))
    dx = borrowed(Z, o + n, (n,))
    preferred = borrowed(Z, o + 2 * n, (n,))
    o += 3 * n
    sJ = borrowed(Z, o, (6 * n_arms, n))
    o += 6 * n_arms * n
    se = borrowed(Z, o, (6 * n_arms,))
    o += 6 * n_arms
    tJ = borrowed(Z, o, (n_task, n))
    o += n_task * n
    te = borrowed(Z, o, (n_task,))
    o += n_task
    psiJ_s = borrowed(Z, o, (n_arms, n))
    o += n_arms * n
    sw_val = borrowed(Z, o, (n_arms,))
    sw_lo = borrowed(Z, o + n_arms, (n_arms,))
    sw_hi = borrowed(Z, o + 2 * n_arms, (n_arms,))
    o += 3 * n_arms
    target = borrowed(Z, o, (4, 4))
    Rerr = borrowed(Z, o + 16, (3, 3))
    w = borrowed(Z, o + 25, (3,))
    e = borrowed(Z, o + 28, (6,))
    o += 34
    # units and the original frame
    for i in range(ns):
        q_odom[i] = q_port[i] * to_si[i]
    _in_original(q_odom, vehicle_slots, frame, x_virtual)
    vs0, vs1 = vehicle_slots[0], vehicle_slots[1]
    c0, s0 = math.cos(frame[2]), math.sin(frame[2])
    update_kinematics(x_virtual, K, B)
    cJ, cb, mc = collision_constraints(K, B, Col, dt, Z, o)
    for i in range(n):
        x[i] = x_virtual[active[i]]
    if latch[0]:
        held_pose[:] = cp
        latch[0] = 0
    if latch[1]:
        held_swivel[:] = psi
        latch[1] = 0
    if has_redun:
        for i in range(redun.shape[0]):
            redun_ref[i] = redun[i] * redundant_to_si[i]
        redun_init[0] = 1
    elif redun_init[0] == 0:
        redun_ref[:] = r
        redun_init[0] = 1
    # tasks
    sJ[:, :] = 0.0
    se[:] = 0.0
    tJ[:, :] = 0.0
    te[:] = 0.0
    m1 = 0
    m2 = 0
    converged = True
    for a in range(n_arms):
        role = arm_role[a]
        if role == 0:
            continue
        if role == ARM_HELD:
            target[:, :] = held_pose[a]
        else:
            target[:, :] = 0.0
            target[3, 3] = 1.0
            base = 12 * a
            for i in range(3):
                target[i, 3] = xyzr[base + i] * 1e-3
                for j in range(3):
                    target[i, j] = xyzr[base + 3 + 3 * i + j]
        T = cp[a]
        for i in range(3):
            e[i] = target[i, 3] - T[i, 3]
        for i in range(3):
            for j in range(3):
                Rerr[i, j] = (
                    target[i, 0] * T[j, 0] + target[i, 1] * T[j, 1] + target[i, 2] * T[j, 2]
                )
        log3(Rerr, w)
        e[3], e[4], e[5] = w[0], w[1], w[2]
        ep = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        eo = math.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2)
        if ep > pos_tol or eo > ang_tol:
            converged = False
        if role == ARM_MOVING and escape_arm[a] != 0:
            continue  # escaping: a joint-space attraction in place of the pose task
        if role == ARM_HELD:
            sJ[m1 : m1 + 6] = cpJ[a]
            se[m1 : m1 + 6] = e
            m1 += 6
        else:
            if ep > max_lin * dt:
                f = max_lin * dt / ep
                e[0] *= f
                e[1] *= f
                e[2] *= f
            if eo > max_ang * dt:
                f = max_ang * dt / eo
                e[3] *= f
                e[4] *= f
                e[5] *= f
            tJ[m2 : m2 + 6] = cpJ[a]
            te[m2 : m2 + 6] = e
            m2 += 6
    for a in range(n_arms):
        task = elbow_task[a]
        if task == 0 or not psidef[a]:
            continue
        goal = held_swivel[a] if task == ELBOW_HOLD else redun_ref[elbow_redun[a]]
        weight = _smoothstep(psimeas[a, 0], a_off, a_on) * _smoothstep(psimeas[a, 1], b_off, b_on)
        err = goal - psi[a]
        err = err - 2.0 * math.pi * round(err / (2.0 * math.pi))
        if abs(err) > red_ang_tol:
            converged = False
        err = max(-max_ang * dt, min(max_ang * dt, err))
        if weight > 0:
            tJ[m2] = weight * psiJ[a]
            te[m2] = weight * err
            m2 += 1
    for i in range(coord_cols.shape[0]):
        col = coord_cols[i]
        err = redun_ref[coord_redun[i]] - x[col]
        if abs(err) > coord_tol[i]:
            converged = False
        tJ[m2, :] = 0.0
        tJ[m2, col] = 1.0
        te[m2] = err
        m2 += 1
    sw_val[:] = 0.0
    sw_lo[:] = 0.0
    sw_hi[:] = 0.0
    sw_use = np.zeros(n_arms, dtype=np.bool_)
    any_limit = False
    for a in range(n_arms):
        if sw_on[a]:
            any_limit = True
            if psidef[a]:
                sw_use[a] = True
                sw_val[a] = psi[a]
                sw_lo[a] = sw_lo_true[a] + margin
                sw_hi[a] = sw_hi_true[a] - margin
    dx[:] = 0.0
    cx, cy, ct = vehicle_cols[0], vehicle_cols[1], vehicle_cols[2]
    psiJ_s[:, :] = psiJ
    free_s, lower_s, upper_s = free, lower, upper
    if differential:  # solve for the forward distance v in place of (Δx, Δy)
        drive_columns(sJ, m1, cx, cy, x[ct])
        drive_columns(tJ, m2, cx, cy, x[ct])
        drive_columns(psiJ_s, n_arms, cx, cy, x[ct])
        drive_columns(cJ, mc, cx, cy, x[ct])
        free_s, lower_s, upper_s = free.copy(), lower.copy(), upper.copy()
        free_s[cy] = 0
        lower_s[cx] = lower_s[cy] = -np.inf
        upper_s[cx] = upper_s[cy] = np.inf
    preferred[:] = 0.0  # joint-limit avoidance in the null space (solver.limit_avoidance)
    preferred_step(x, free_s, lower_s, upper_s, max_step, limit_margin, limit_gain, preferred)
    if escape_arm.any():
        attraction_step(
            x, free_s, escape_goal, max_step, escape_gain, differential, cx, cy, ct, preferred
        )
    condition, _, _, m0 = solve_step_compiled(
        x,
        free_s,
        lower_s,
        upper_s,
        max_step,
        sJ,
        se,
        m1,
        tJ,
        te,
        m2,
        weights,
        vehicle_cols[0],
        vehicle_cols[1],
        max_step[vehicle_cols[0]],
        psiJ_s,
        sw_val,
        sw_lo,
        sw_hi,
        sw_use,
        thr,
        lmax,
        max_iter,
        dx,
        preferred,
        cJ,
        cb,
        mc,
    )
    Col[14][3] = m0
    if differential:
        drive_step(x, dx, cx, cy, ct, lower, upper, True)
    if any_limit:  # verify ψ at the commanded configuration; shorten the step if needed
        psi_c = C[6]
        defined_c = C[8]
        ok_step = False
        for _ in range(12):
            y = x_virtual.copy()
            for i in range(n):
                y[active[i]] += dx[i]
            psi_c[:] = psi
            update_kinematics(y, K, C)
            ok = True
            for a in range(n_arms):
                if not sw_on[a] or not defined_c[a]:
                    continue
                now, new = psi[a], psi_c[a]
                if (new > sw_hi_true[a] and new > now) or (new < sw_lo_true[a] and new < now):
                    ok = False
            if ok:
                ok_step = True
                break
            dx *= 0.5
        if not ok_step:
            dx[:] = 0.0
        if differential:  # a shortened step turns less: lay it on its new heading
            drive_step(x, dx, cx, cy, ct, lower, upper, False)
    # command: q_ref = q_cur + Δ (vehicle Δ rotated from O back to odometry), odometry range
    dq[:] = 0.0
    for i in range(n):
        dq[active[i]] = dx[i]
    has_base = vs0 >= 0
    if has_base:
        dxo, dyo = dq[vs0], dq[vs1]
        dq[vs0] = c0 * dxo - s0 * dyo
        dq[vs1] = s0 * dxo + c0 * dyo
    scale = 1.0
    for m in range(2 if has_base else 0):
        k = vehicle_slots[m]
        col = vehicle_cols[m]
        cur, d = q_odom[k], dq[k]
        if d > 0 and cur + d > model_upper[col]:
            scale = min(scale, max(0.0, (model_upper[col] - cur) / d))
        elif d < 0 and cur + d < model_lower[col]:
            scale = min(scale, max(0.0, (model_lower[col] - cur) / d))
    if scale < 1.0:
        dq[vs0] *= scale
        dq[vs1] *= scale
    for i in range(ns):
        q_ref[i] = q_port[i] + dq[i] / to_si[i]
    slot_lower, slot_upper, slot_step = par[3][0], par[3][1], par[3][2]
    limit_command(q_port, q_ref, dq, prev_q, has_prev, slot_lower, slot_upper, slot_step, vs0, vs1)
    status[0] = 1.0 if converged else 0.0
    status[1] = condition
    _report(cp, r, redundant_to_si, xyzr_out, redun_out)


@njit(cache=True)
def _cap_planar(q_ref, ref, vs0, vs1, limit):  # type: ignore[no-untyped-def]
    """Scale the vehicle's (x, y) change from ``ref`` so that its norm is at most ``limit``
    (nothing for a fixed base, ``vs0`` < 0)."""
    if vs0 < 0:
        return
    ex = q_ref[vs0] - ref[vs0]
    ey = q_ref[vs1] - ref[vs1]
    norm = math.sqrt(ex * ex + ey * ey)
    if norm > limit:
        q_ref[vs0] = ref[vs0] + ex * limit / norm
        q_ref[vs1] = ref[vs1] + ey * limit / norm


@njit(cache=True)
def limit_command(q_port, q_ref, dq, prev_q, has_prev, lo, hi, step, vs0, vs1):  # type: ignore[no-untyped-def]
    """The limits of every slot of the command ``q_ref`` (in place, port units), as the
    reference cycle's ``_limit_command``: a slot the cycle does not move is brought inside its
    range at no more than its velocity limit; the velocity limits hold against the previous
    command ``prev_q`` too; no slot ends further outside its range than in ``prev_q``. The
    vehicle's x and y share the translational limit. Updates ``prev_q``/``has_prev``."""
    ns = q_ref.shape[0]
    for k in range(ns):
        if dq[k] == 0.0:
            inside = min(max(q_port[k], lo[k]), hi[k])
            q_ref[k] = min(max(inside, q_port[k] - step[k]), q_port[k] + step[k])
    _cap_planar(q_ref, q_port, vs0, vs1, step[vs0])
    if has_prev[0]:
        for k in range(ns):
            if k != vs0 and k != vs1:
                q_ref[k] = min(max(q_ref[k], prev_q[k] - step[k]), prev_q[k] + step[k])
        _cap_planar(q_ref, prev_q, vs0, vs1, step[vs0])
        for k in range(ns):
            q_ref[k] = min(max(q_ref[k], min(lo[k], prev_q[k])), max(hi[k], prev_q[k]))
    prev_q[:] = q_ref
    has_prev[0] = 1


@njit(cache=True)
def values_at(q_port, K, B, C, S, par, xyzr_out, redun_out):  # type: ignore[no-untyped-def]
    """``xyzR_out`` and ``redun_cur_out`` of the configuration ``q_port`` (port units): the
    kinematics on the verification buffers ``C`` (ψ continued from ``B``'s), nothing else."""
    to_si, vehicle_slots = par[0][0], par[0][1]
    x_virtual = np.empty(to_si.shape[0])
    _in_original(q_port * to_si, vehicle_slots, S[0], x_virtual)
    C[6][:] = B[6]
    update_kinematics(x_virtual, K, C)
    _report(C[3], C[10], par[0][3], xyzr_out, redun_out)


@njit(cache=True)
def _in_original(q_odom, vehicle_slots, frame, x_virtual):  # type: ignore[no-untyped-def]
    """The virtual configuration (SI) with the vehicle expressed in O = ``frame`` (x, y, θ of O
    in odometry) instead of the odometry frame, into ``x_virtual``."""
    x_virtual[:] = q_odom
    vs0, vs1, vs2 = vehicle_slots[0], vehicle_slots[1], vehicle_slots[2]
    if vs0 < 0:  # a fixed base: no base axes
        return
    c0, s0 = math.cos(frame[2]), math.sin(frame[2])
    dxv, dyv = q_odom[vs0] - frame[0], q_odom[vs1] - frame[1]
    x_virtual[vs0] = c0 * dxv + s0 * dyv
    x_virtual[vs1] = -s0 * dxv + c0 * dyv
    x_virtual[vs2] = q_odom[vs2] - frame[2]


@njit(cache=True)
def _report(cp, r, redundant_to_si, xyzr_out, redun_out):  # type: ignore[no-untyped-def]
    """The control points ``cp`` (4 × 4, m) into ``xyzr_out`` (mm, row-major rotations) and the
    redundant coordinates ``r`` (SI) into ``redun_out`` (port units)."""
    for a in range(cp.shape[0]):
        T = cp[a]
        base = 12 * a
        for i in range(3):
            xyzr_out[base + i] = T[i, 3] * 1e3
            for j in range(3):
                xyzr_out[base + 3 + 3 * i + j] = T[i, j]
    for i in range(r.shape[0]):
        redun_out[i] = r[i] / redundant_to_si[i]


@njit(cache=True)
def _within(values: np.ndarray, lower: np.ndarray, upper: np.ndarray, start: int) -> bool:
    """All ``values`` finite and within ``lower[start + i]`` … ``upper[start + i]``."""
    for i in range(values.shape[0]):
        v = values[i]
        if not (math.isfinite(v) and lower[start + i] <= v <= upper[start + i]):
            return False
    return True


@njit(cache=True)
def inputs_look_valid(
    q: np.ndarray,
    xyzr: np.ndarray,
    redun: np.ndarray,
    n_poses: int,
    tol: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> bool:
    """Fast check of validated-length inputs: all finite and within their plausible ranges
    (``lower``/``upper``: q, xyzr, redun concatenated) and every xyzR rotation orthonormal
    within ``tol`` with determinant +1. False sends the caller to the full validation, which
    says why."""
    nq, nx = q.shape[0], xyzr.shape[0]
    if not (
        _within(q, lower, upper, 0)
        and _within(xyzr, lower, upper, nq)
        and _within(redun, lower, upper, nq + nx)
    ):
        return False
    for p in range(n_poses):
        b = 12 * p + 3
        for i in range(3):
            for j in range(3):
                d = (
                    xyzr[b + i] * xyzr[b + j]
                    + xyzr[b + 3 + i] * xyzr[b + 3 + j]
                    + xyzr[b + 6 + i] * xyzr[b + 6 + j]
                )
                if abs(d - (1.0 if i == j else 0.0)) > tol:
                    return False
        det = (
            xyzr[b] * (xyzr[b + 4] * xyzr[b + 8] - xyzr[b + 5] * xyzr[b + 7])
            - xyzr[b + 1] * (xyzr[b + 3] * xyzr[b + 8] - xyzr[b + 5] * xyzr[b + 6])
            + xyzr[b + 2] * (xyzr[b + 3] * xyzr[b + 7] - xyzr[b + 4] * xyzr[b + 6])
        )
        if det <= 0.0:
            return False
    return True


# ------------------------------------------------------------------ the packed entry point
_T0 = 0
_B0 = _T0 + len(KINEMATIC_TABLES)
_C0 = _B0 + len(KINEMATIC_BUFFERS)
_S0 = _C0 + len(KINEMATIC_BUFFERS)
_P0 = _S0 + len(STATE)
_R0 = _P0 + len(PLAN)
_X0 = _R0 + len(PARAMETERS)
_D0 = _X0 + len(COLLISION)
_E0 = _D0 + len(LEAD)
_Z0 = _E0 + len(ESCAPE)


@njit(cache=True)
def scratch_size(n_slots: int, n: int, n_arms: int, n_coord: int, n_rows: int) -> int:
    """Floats of the scratch of :func:`compiled_cycle` (field ``cycle_scratch``) for ``n_slots``
    slots, ``n`` active coordinates, ``n_arms`` arms, ``n_coord`` coordinate tasks of the plan
    and ``n_rows`` rows of the collision row buffer (one per pair)."""
    n_task = 7 * n_arms + n_coord
    return (
        3 * n_slots + 3 * n + 6 * n_arms * (n + 1) + n_task * (n + 1) + n_arms * (n + 3) + 34
        + n_rows * (n + 1)
    )  # fmt: skip


@njit(cache=True)
def _scratch(F, L, K, B, plan, Col):  # type: ignore[no-untyped-def]
    """The scratch field of a packed workspace; an empty array when it is too small for this
    workspace's cycle (then the caller does not run it)."""
    Z = _f1(F, L, _Z0)
    rows = Col[12]
    need = scratch_size(L[_R0, 2], K[19].shape[0], B[3].shape[0], plan[6].shape[0], rows.shape[0])
    if Z.shape[0] < need or rows.shape[1] != K[19].shape[0]:
        return Z[:0]
    return Z


@njit(cache=True)
def _f1(F: np.ndarray, L: np.ndarray, k: int) -> np.ndarray:
    return borrowed(F, L[k, 1], (L[k, 2],))


@njit(cache=True)
def _f2(F: np.ndarray, L: np.ndarray, k: int) -> np.ndarray:
    return borrowed(F, L[k, 1], (L[k, 2], L[k, 3]))


@njit(cache=True)
def _f3(F: np.ndarray, L: np.ndarray, k: int) -> np.ndarray:
    return borrowed(F, L[k, 1], (L[k, 2], L[k, 3], L[k, 4]))


@njit(cache=True)
def _buffers(F, I, L, b):  # type: ignore[no-untyped-def]  # noqa: E741
    return (
        _f3(F, L, b), _f2(F, L, b + 1), _f3(F, L, b + 2), _f3(F, L, b + 3), _f3(F, L, b + 4),
        _f3(F, L, b + 5), _f1(F, L, b + 6), _f2(F, L, b + 7), _f1(I, L, b + 8),
        _f2(F, L, b + 9), _f1(F, L, b + 10), _f2(F, L, b + 11), _f2(F, L, b + 12),
        _f2(F, L, b + 13), _f2(F, L, b + 14), _f2(F, L, b + 15), _f2(F, L, b + 16),
    )  # fmt: skip


@njit(cache=True)
def _unpack(F, I, L):  # type: ignore[no-untyped-def]  # noqa: E741
    """The tables, buffers, state, plan and parameters of a packed workspace, as views."""
    t = _T0
    K = (
        _f1(I, L, t), _f3(F, L, t + 1), _f1(I, L, t + 2), _f2(F, L, t + 3), _f1(I, L, t + 4),
        _f1(F, L, t + 5), _f1(I, L, t + 6), _f1(I, L, t + 7), _f2(I, L, t + 8),
        _f1(I, L, t + 9), _f1(I, L, t + 10), _f1(F, L, t + 11), _f2(F, L, t + 12),
        _f1(F, L, t + 13), _f3(F, L, t + 14), _f3(F, L, t + 15), _f1(I, L, t + 16),
        _f1(I, L, t + 17), _f1(I, L, t + 18), _f1(I, L, t + 19),
    )  # fmt: skip
    B = _buffers(F, I, L, _B0)
    C = _buffers(F, I, L, _C0)
    s = _S0
    S = (_f1(F, L, s), _f3(F, L, s + 1), _f1(F, L, s + 2), _f1(I, L, s + 3), _f1(F, L, s + 4),
         _f1(I, L, s + 5), _f1(F, L, s + 6), _f1(I, L, s + 7), _f1(I, L, s + 8),
         _f1(F, L, s + 9), _f1(F, L, s + 10))  # fmt: skip
    p = _P0
    plan = (
        _f1(I, L, p), _f1(F, L, p + 1), _f1(F, L, p + 2), _f1(I, L, p + 3), _f1(I, L, p + 4),
        _f1(I, L, p + 5), _f1(I, L, p + 6), _f1(I, L, p + 7), _f1(F, L, p + 8),
        _f1(I, L, p + 9), _f1(F, L, p + 10), _f1(F, L, p + 11),
    )  # fmt: skip
    r = _R0
    sc = _f1(F, L, r + 8)
    par = (
        (_f1(F, L, r), _f1(I, L, r + 1), _f1(I, L, r + 2), _f1(F, L, r + 3), _f1(F, L, r + 4),
         _f1(F, L, r + 5), _f1(F, L, r + 6), _f1(F, L, r + 7)),
        (sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[8], sc[9], sc[10], sc[11],
         sc[12], sc[13], sc[14]),
        _f1(I, L, r + 9)[0],
        (_f1(F, L, r + 10), _f1(F, L, r + 11), _f1(F, L, r + 12), _f1(F, L, r + 13),
         _f1(F, L, r + 14)),
        _f1(I, L, r + 9)[1],
    )  # fmt: skip
    c = _X0
    Col = (
        _f1(I, L, c), _f3(F, L, c + 1), _f1(I, L, c + 2), _f2(F, L, c + 3), _f1(F, L, c + 4),
        _f2(I, L, c + 5), _f2(I, L, c + 6), _f3(F, L, c + 7), _f1(F, L, c + 8),
        _f2(F, L, c + 9), _f2(F, L, c + 10), _f2(F, L, c + 11), _f2(F, L, c + 12),
        _f1(I, L, c + 13), _f1(F, L, c + 14), _f1(F, L, c + 15),
    )  # fmt: skip
    return K, B, C, S, plan, par, Col


@njit(cache=True)
def packed_cycle(q_port, xyzr, redun, has_redun, F, I, L, out):  # type: ignore[no-untyped-def]  # noqa: E741
    """:func:`compiled_cycle` on a :class:`~redundancy.core.workspace.Workspace`: ``out`` is
    one array holding q_ref, xyzr_out, redun_out and status, in that order."""
    F, I, L, out = unowned(F), unowned(I), unowned(L), unowned(out)  # noqa: E741
    q_port, xyzr, redun = unowned(q_port), unowned(xyzr), unowned(redun)
    K, B, C, S, plan, par, Col = _unpack(F, I, L)
    n_q = par[0][0].shape[0]
    n_x = 12 * B[3].shape[0]
    n_r = B[10].shape[0]
    outs = (
        out[:n_q], out[n_q : n_q + n_x], out[n_q + n_x : n_q + n_x + n_r],
        out[n_q + n_x + n_r : n_q + n_x + n_r + 2],
    )  # fmt: skip
    Z = _scratch(F, L, K, B, plan, Col)
    if Z.shape[0] == 0:
        return False
    if not inputs_look_valid(q_port, xyzr, redun, B[3].shape[0], 1e-6, par[3][3], par[3][4]):
        return False
    compiled_cycle(q_port, xyzr, redun, has_redun, K, B, C, S, plan, par, outs, Col, Z)
    return True


@njit(cache=True)
def _unpack_lead(F, I, L):  # type: ignore[no-untyped-def]  # noqa: E741
    """The reference-continuity fields of a packed workspace (:data:`~.workspace.LEAD`)."""
    d = _D0
    return (
        _f2(F, L, d), _f1(I, L, d + 1), _f1(I, L, d + 2), _f1(F, L, d + 3), _f1(F, L, d + 4),
        _f1(F, L, d + 5),
    )  # fmt: skip


@njit(cache=True)
def _unpack_escape(F, I, L):  # type: ignore[no-untyped-def]  # noqa: E741
    """The stall detector's arrays of a packed workspace (:data:`~.workspace.ESCAPE`)."""
    e = _E0
    return (
        _f1(I, L, e), _f1(F, L, e + 1), _f1(F, L, e + 2), _f1(F, L, e + 3), _f1(I, L, e + 4)
    )  # fmt: skip


NOT_RUN = -1
""":func:`packed_execute`: the quick input check failed, nothing was changed."""


@njit(cache=True)
def packed_execute(  # type: ignore[no-untyped-def]
    q_port, xyzr, redun, has_redun, F, I, L, out, tracking  # noqa: E741
):  # fmt: skip
    """The whole compiled part of ``RedundancySolutionCore.execute`` in one call: the quick
    input check (lengths, ranges, rotations), the base of reference continuity
    (:func:`.lead.follow_base`), :func:`compiled_cycle` from it, the command appended to the
    recent ones (:func:`.lead.remember`) and, with ``tracking`` and unless the cycle was solved
    from the latest command (its reported values are then the measured configuration's, which
    Python computes), the escape monitor's stall detector (:func:`.escape.track` on the
    monitor's arrays, packed in the workspace: :data:`~.workspace.ESCAPE`).

    ``out`` as in :func:`packed_cycle`. Returns :data:`NOT_RUN` (nothing changed: the caller
    validates) or ``relation + 4 · found`` (relation: :data:`.lead.DIRECT`, ``FOLLOWING`` or
    ``DEPARTED``; found: what :func:`.escape.track` returned, 0 when it did not run).

    Every array is used without its owner (:func:`redundancy._views.unowned`: the caller holds them)."""
    F, I, L, out = unowned(F), unowned(I), unowned(L), unowned(out)  # noqa: E741
    q_port, xyzr, redun = unowned(q_port), unowned(xyzr), unowned(redun)
    K, B, C, S, plan, par, Col = _unpack(F, I, L)
    history, hstate, slots, slack, base, lead = _unpack_lead(F, I, L)
    n_q = par[0][0].shape[0]
    n_x = 12 * B[3].shape[0]
    n_r = B[10].shape[0]
    if q_port.shape[0] != n_q or xyzr.shape[0] != n_x or redun.shape[0] != n_r:
        return NOT_RUN
    if out.shape[0] != n_q + n_x + n_r + 2:
        return NOT_RUN
    Z = _scratch(F, L, K, B, plan, Col)
    if Z.shape[0] == 0:
        return NOT_RUN
    relation = 0
    solve_from = q_port
    if lead[1] != 0.0:  # (writes only base)
        relation = follow_base(q_port, history, hstate, slots, lead[0], slack, base)
        if relation == FOLLOWING:
            solve_from = base
    if not inputs_look_valid(solve_from, xyzr, redun, B[3].shape[0], 1e-6, par[3][3], par[3][4]):
        return NOT_RUN
    outs = (
        out[:n_q], out[n_q : n_q + n_x], out[n_q + n_x : n_q + n_x + n_r],
        out[n_q + n_x + n_r :],
    )  # fmt: skip
    compiled_cycle(solve_from, xyzr, redun, has_redun, K, B, C, S, plan, par, outs, Col, Z)
    remember(outs[0], history, hstate, slots)
    found = 0
    if tracking and relation != FOLLOWING:
        moving, epar, ring, target, estate = _unpack_escape(F, I, L)
        found = track(xyzr, outs[1], outs[3], moving, epar, ring, target, estate)
    return relation + 4 * found


@njit(cache=True)
def packed_values(q_port, F, I, L, xyzr_out, redun_out):  # type: ignore[no-untyped-def]  # noqa: E741
    """:func:`values_at` on a :class:`~redundancy.core.workspace.Workspace`."""
    F, I, L, q_port = unowned(F), unowned(I), unowned(L), unowned(q_port)  # noqa: E741
    xyzr_out, redun_out = unowned(xyzr_out), unowned(redun_out)
    K, B, C, S, _plan, par, _col = _unpack(F, I, L)
    values_at(q_port, K, B, C, S, par, xyzr_out, redun_out)
