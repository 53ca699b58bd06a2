"""Compiled helpers of reference continuity (``RedundancySolutionCore._linearisation_base``).

The core keeps the active coordinates of its last commands in a ring buffer ``history``
(rows, oldest overwritten first) with ``state = [next row, rows filled]``. These two kernels
are called once per cycle each.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = ["DEPARTED", "DIRECT", "FOLLOWING", "follow_base", "remember"]

DIRECT = 0
"""``q_cur_in`` is the latest command itself (or there is none yet): solve from it."""
FOLLOWING = 1
"""The robot follows the commands (late, with a delay that may change, or repeated samples):
solve from the latest command."""
DEPARTED = 2
"""The robot is off the recent commands (blocked, pushed, restarted): solve from ``q_cur_in``."""


@njit(cache=True)
def _equals_row(measured: np.ndarray, row: np.ndarray, active: np.ndarray, exact: float) -> bool:
    for i in range(active.shape[0]):  # noqa: SIM110 - a plain loop compiles to a plain loop
        if not abs(measured[active[i]] - row[i]) <= exact:  # NaN never equals
            return False
    return True


@njit(cache=True)
def follow_base(
    measured: np.ndarray,
    history: np.ndarray,
    state: np.ndarray,
    active: np.ndarray,
    exact: float,
    slack: np.ndarray,
    base: np.ndarray,
) -> int:
    """How ``measured`` (port units, every slot) relates to the stored commands, on the
    ``active`` slots: :data:`DIRECT` when it equals the latest command within ``exact`` (or
    nothing is stored); :data:`FOLLOWING` when every active coordinate lies within the range
    the stored commands span in that coordinate, widened by ``slack`` (port units, one per
    active coordinate) — then ``base`` is filled with ``measured`` whose active slots are the
    latest command's; :data:`DEPARTED` otherwise. NaN is never inside.

    Cost: a sample equal to a stored command (a steady delay, a repeated sample) is found by
    scanning back from the latest one, each row left at its first differing coordinate; only
    other samples need the envelope, one pass over the stored rows."""
    size = history.shape[0]
    count = state[1]
    if count < 1:
        return DIRECT
    latest = (state[0] - 1) % size
    if _equals_row(measured, history[latest], active, exact):
        return DIRECT
    inside = False
    for back in range(1, count):
        if _equals_row(measured, history[(latest - back) % size], active, exact):
            inside = True
            break
    if not inside:
        n = active.shape[0]
        lo = history[latest].copy()
        hi = lo.copy()
        for back in range(1, count):
            row = history[(latest - back) % size]
            for i in range(n):
                v = row[i]
                if v < lo[i]:
                    lo[i] = v
                elif v > hi[i]:
                    hi[i] = v
        for i in range(n):
            value = measured[active[i]]
            if not (lo[i] - slack[i] <= value <= hi[i] + slack[i]):
                return DEPARTED
    base[:] = measured
    for i in range(active.shape[0]):
        base[active[i]] = history[latest, i]
    return FOLLOWING


@njit(cache=True)
def remember(
    command: np.ndarray, history: np.ndarray, state: np.ndarray, active: np.ndarray
) -> None:
    """Append the active slots of ``command`` to ``history``."""
    row = state[0]
    for i in range(active.shape[0]):
        history[row, i] = command[active[i]]
    state[0] = (row + 1) % history.shape[0]
    state[1] = min(state[1] + 1, history.shape[0])
