"""The compiled inner loop of :func:`redundancy.ik.solve_ik`: one Levenberg–Marquardt descent
from one start configuration, on the compiled kinematics of the control cycle.

Everything is SI (m, rad) over the virtual model; the vehicle coordinates are in the frame the
targets are expressed in (O). One iteration:

1. forward kinematics, control-point poses and Jacobians, swivel angles (the control cycle's
   kernels, :func:`redundancy.kinematics.kernels.update_kinematics`);
2. the error e: for each controlled hand ``[p* − p; log(R* Rᵀ)]`` (world axes), for each held
   elbow ``remainder(ψ* − ψ, 2π)``; done when every hand is within ``tol_pos`` [m] and
   ``tol_rot`` [rad] and every elbow within ``tol_rot``;
3. the step Δx = Jᵀ (J Jᵀ + λ I)⁻¹ e over the free columns with Sugihara's damping
   λ = ½‖e‖² + ``bias`` (Sugihara 2011, "Solvability-unconcerned inverse kinematics by the
   Levenberg–Marquardt method": global convergence from far, quadratic near a solution);
   columns at a bound whose step points out of the range are removed and the step solved again
   (an active set, at most ``ACTIVE_SET_PASSES`` times);
4. the step is scaled so that no coordinate moves more than ``max_step`` [rad or m], then
   x ← clip(x + Δx, lower, upper): every iterate is within the limits.

A descent whose error has not dropped by 1 % over ``STALL_WINDOW`` iterations is given up
(the caller restarts from another configuration).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from ..kinematics.kernels import log3, update_kinematics
from ..solver.dense import cholesky_solve

__all__ = ["descend"]

ACTIVE_SET_PASSES = 4
STALL_WINDOW = 12


@njit(cache=True)
def _errors(
    cp: np.ndarray,
    psi: np.ndarray,
    psidef: np.ndarray,
    hand_on: np.ndarray,
    targets: np.ndarray,
    elbow_on: np.ndarray,
    elbow_goal: np.ndarray,
    e: np.ndarray,
    worst: np.ndarray,
) -> int:
    """Fill ``e`` with the task errors; ``worst`` ← [worst position error, worst rotation error,
    worst elbow error]; returns the number of rows."""
    n_arms = cp.shape[0]
    Rerr = np.empty((3, 3))
    w = np.empty(3)
    m = 0
    worst[:] = 0.0
    for a in range(n_arms):
        if not hand_on[a]:
            continue
        T = cp[a]
        G = targets[a]
        for i in range(3):
            e[m + i] = G[i, 3] - T[i, 3]
            for j in range(3):
                Rerr[i, j] = G[i, 0] * T[j, 0] + G[i, 1] * T[j, 1] + G[i, 2] * T[j, 2]
        log3(Rerr, w)
        e[m + 3], e[m + 4], e[m + 5] = w[0], w[1], w[2]
        ep = math.sqrt(e[m] ** 2 + e[m + 1] ** 2 + e[m + 2] ** 2)
        eo = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
        worst[0] = max(worst[0], ep)
        worst[1] = max(worst[1], eo)
        m += 6
    for a in range(n_arms):
        if not elbow_on[a] or not psidef[a]:
            continue
        err = elbow_goal[a] - psi[a]
        err = err - 2.0 * math.pi * round(err / (2.0 * math.pi))
        e[m] = err
        worst[2] = max(worst[2], abs(err))
        m += 1
    return m


@njit(cache=True)
def descend(  # type: ignore[no-untyped-def]
    x_virtual: np.ndarray,
    K,
    B,
    free: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    hand_on: np.ndarray,
    targets: np.ndarray,
    elbow_on: np.ndarray,
    elbow_goal: np.ndarray,
    tol_pos: float,
    tol_rot: float,
    bias: float,
    max_step: float,
    max_iterations: int,
    worst: np.ndarray,
) -> tuple[bool, int]:
    """One descent from ``x_virtual`` (all slots, SI; overwritten with the last iterate).

    ``free`` (n active, 0/1), ``lower``/``upper`` (n) the coordinates' ranges, ``hand_on``
    (arms, 0/1) and ``targets`` (arms × 4 × 4, m) the controlled control points, ``elbow_on``
    and ``elbow_goal`` [rad] the held swivel angles. Returns (converged, iterations); ``worst``
    ← the errors at the returned configuration (see :func:`_errors`)."""
    active = K[19]
    cp, cpJ, psi, psiJ, psidef = B[3], B[4], B[6], B[7], B[8]
    n = active.shape[0]
    n_arms = cp.shape[0]
    rows = 6 * n_arms + n_arms
    e = np.zeros(rows)
    J = np.zeros((rows, n))
    cols = np.empty(n, dtype=np.int64)
    use = np.empty(n, dtype=np.bool_)
    x = np.empty(n)
    history = np.full(STALL_WINDOW, np.inf)
    for it in range(max_iterations + 1):
        update_kinematics(x_virtual, K, B)
        m = _errors(cp, psi, psidef, hand_on, targets, elbow_on, elbow_goal, e, worst)
        if worst[0] <= tol_pos and worst[1] <= tol_rot and worst[2] <= tol_rot:
            return True, it
        if it == max_iterations:
            break
        energy = 0.0
        for r in range(m):
            energy += e[r] * e[r]
        old = history[it % STALL_WINDOW]
        history[it % STALL_WINDOW] = energy
        if it >= STALL_WINDOW and energy > 0.98 * old:
            break  # no progress: give up this descent
        # the task Jacobian rows
        r = 0
        for a in range(n_arms):
            if hand_on[a]:
                J[r : r + 6] = cpJ[a]
                r += 6
        for a in range(n_arms):
            if elbow_on[a] and psidef[a]:
                J[r] = psiJ[a]
                r += 1
        for i in range(n):
            x[i] = x_virtual[active[i]]
            use[i] = free[i] != 0
        lam = 0.5 * energy + bias
        dx = np.zeros(n)
        for _ in range(ACTIVE_SET_PASSES):
            k = 0
            for i in range(n):
                if use[i]:
                    cols[k] = i
                    k += 1
            if k == 0:
                break
            Jk = np.empty((m, k))
            for c in range(k):
                for rr in range(m):
                    Jk[rr, c] = J[rr, cols[c]]
            A = Jk @ Jk.T
            for rr in range(m):
                A[rr, rr] += lam
            z = cholesky_solve(A, e[:m].copy().reshape((m, 1)))
            step = z.reshape(m) @ Jk
            dx[:] = 0.0
            blocked = False
            for c in range(k):
                i = cols[c]
                dx[i] = step[c]
                if (x[i] <= lower[i] + 1e-12 and step[c] < 0.0) or (
                    x[i] >= upper[i] - 1e-12 and step[c] > 0.0
                ):
                    use[i] = False
                    blocked = True
            if not blocked:
                break
            for i in range(n):  # the blocked columns do not move
                if not use[i]:
                    dx[i] = 0.0
        biggest = 0.0
        for i in range(n):
            biggest = max(biggest, abs(dx[i]))
        s = max_step / biggest if biggest > max_step else 1.0
        for i in range(n):
            v = min(max(x[i] + s * dx[i], lower[i]), upper[i])
            x_virtual[active[i]] = v
    return False, max_iterations
