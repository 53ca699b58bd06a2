"""The control cycle compiled as one numba function (the fast path of the core).

It runs, after the inputs have passed validation, the same steps as the reference cycle in
:mod:`redundancy.core.core` (``RedundancySolutionCore._reference_cycle``): units → SI, vehicle
coordinates into the original frame O, the compiled forward kinematics, the latches, the tasks of
the :class:`~redundancy.core.plan.CyclePlan`, the solver step of
:mod:`redundancy.solver.compiled`, the swivel-limit verification at the commanded configuration,
the vehicle's odometry range and the outputs. The tests run both paths side by side. Its entry
points on the packed workspace are in :mod:`.packed`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .._views import borrowed
from ..kinematics.distance import collision_distances, distance_rows
from ..kinematics.kernels import log3, update_kinematics
from ..solver.compiled import solve_step_compiled
from ..solver.differential import drive_columns, drive_step
from ..solver.limit_avoidance import preferred_step
from .escape import attraction_step
from .plan import ARM_HELD, ARM_MOVING, ELBOW_HOLD

__all__ = [
    "compiled_cycle",
    "inputs_look_valid",
    "limit_command",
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
    scratch of the cycle's temporaries (:func:`.packed.scratch_size` floats; nothing in it
    outlives the cycle). Inputs are validated port values."""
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
    o += Col[12].shape[0] * (n + 1)
    free_d = borrowed(Z.view(np.int64), o, (n,))  # the differential base's bounds
    lower_d = borrowed(Z, o + n, (n,))
    upper_d = borrowed(Z, o + 2 * n, (n,))
    sw_use = borrowed(Z.view(np.int64), o + 3 * n, (n_arms,))
    o += 3 * n + n_arms
    solver_scratch = borrowed(Z, o, (Z.shape[0] - o,))  # the rest (solver_scratch_size)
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
    sw_use[:] = 0
    any_limit = False
    for a in range(n_arms):
        if sw_on[a]:
            any_limit = True
            if psidef[a]:
                sw_use[a] = 1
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
        free_d[:] = free
        lower_d[:] = lower
        upper_d[:] = upper
        free_s, lower_s, upper_s = free_d, lower_d, upper_d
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
        solver_scratch,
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
