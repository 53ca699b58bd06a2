"""The compiled fast path of port validation: every good cycle takes it (its cost is in
docs/benchmarks.md); a value it does not accept goes through the detailed checks of
:mod:`.validation`, which say why."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ... import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)

__all__ = ["looks_valid"]


@njit(cache=True)
def looks_valid(
    values: np.ndarray, rotation_index: np.ndarray, tol: float, lower: np.ndarray, upper: np.ndarray
) -> bool:
    """All ``values`` finite and within their plausible range [``lower``, ``upper``], and every
    rotation (row-major, at ``rotation_index``, shape (k, 9)) orthonormal within ``tol`` with a
    positive determinant."""
    for i in range(values.shape[0]):
        v = values[i]
        if not (math.isfinite(v) and lower[i] <= v <= upper[i]):
            return False
    for p in range(rotation_index.shape[0]):
        r = rotation_index[p]
        for i in range(3):
            for j in range(3):
                d = (
                    values[r[i]] * values[r[j]]
                    + values[r[3 + i]] * values[r[3 + j]]
                    + values[r[6 + i]] * values[r[6 + j]]
                )
                if abs(d - (1.0 if i == j else 0.0)) > tol:
                    return False
        det = (
            values[r[0]] * (values[r[4]] * values[r[8]] - values[r[5]] * values[r[7]])
            - values[r[1]] * (values[r[3]] * values[r[8]] - values[r[5]] * values[r[6]])
            + values[r[2]] * (values[r[3]] * values[r[7]] - values[r[4]] * values[r[6]])
        )
        if det <= 0.0:
            return False
    return True
