"""The compiled cycle's entry points on the packed workspace (:mod:`.workspace`): the views of
its fields, the cycle's scratch, and the kernels Python calls — :func:`packed_execute` (a whole
``execute`` in one call), :func:`packed_cycle` (the cycle alone) and :func:`packed_values`.

Every array an entry point gets from Python is used without its owner
(:func:`redundancy._views.unowned`) and every field as a borrowed view: none of them counts
references while the cycle runs (docs/benchmarks.md, issue 13).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from .._views import borrowed, unowned
from ..solver.compiled import solver_scratch_size
from .compiled import compiled_cycle, inputs_look_valid, values_at
from .escape import track
from .lead import FOLLOWING, follow_base, remember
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

__all__ = ["NOT_RUN", "packed_cycle", "packed_execute", "packed_values", "scratch_size"]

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
    and ``n_rows`` rows of the collision row buffer (one per pair); the solver's scratch
    (:func:`~redundancy.solver.compiled.solver_scratch_size`) last."""
    n_task = 7 * n_arms + n_coord
    return (
        3 * n_slots + 3 * n + 6 * n_arms * (n + 1) + n_task * (n + 1) + n_arms * (n + 3) + 34
        + n_rows * (n + 1) + 3 * n + n_arms
        + solver_scratch_size(n, 6 * n_arms, n_task, n_rows, n_arms)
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

    Every array is used without its owner (:func:`redundancy._views.unowned`: the caller
    holds them)."""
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
