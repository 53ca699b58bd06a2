"""Quintic (fifth-order) polynomial segments with general boundary conditions.

A segment of duration ``T`` [s] is, for each of its ``n`` components,

    p(τ) = c0 + c1 τ + c2 τ² + c3 τ³ + c4 τ⁴ + c5 τ⁵,   τ ∈ [0, T]

with ``p(0) = p0``, ``ṗ(0) = v0``, ``p̈(0) = a0``, ``p(T) = p1``, ``ṗ(T) = v1``,
``p̈(T) = a1``. With ``h = p1 − p0``:

    c0 = p0,  c1 = v0,  c2 = a0 / 2,
    c3 = (20 h − (8 v1 + 12 v0) T − (3 a0 − a1) T²) / (2 T³),
    c4 = (−30 h + (14 v1 + 16 v0) T + (3 a0 − 2 a1) T²) / (2 T⁴),
    c5 = (12 h − 6 (v1 + v0) T + (a1 − a0) T²) / (2 T⁵).

From rest to rest (``v0 = a0 = v1 = a1 = 0``) this is ``p0 + h · s(τ/T)`` with the time law
``s(u) = 10u³ − 15u⁴ + 6u⁵`` (:func:`time_law`): every component follows the same ``s``, so
a straight line (or a geodesic, on its rotation vector) is kept.

Units are the caller's (the trajectory module works in SI: m, rad, s). Outside ``[0, T]`` the
segment is clamped: before the start it is ``(p0, v0, a0)``, after the end exactly
``(p1, v1, a1)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray

__all__ = ["Quintic", "quintic_blend", "time_law"]


def quintic_blend(u: float) -> float:
    """The rest-to-rest quintic (minimum-jerk) blend ``s(u) = 10u³ − 15u⁴ + 6u⁵`` [-] of
    normalised time ``u`` (clamped to [0, 1]): 0 at ``u ≤ 0``, 1 at ``u ≥ 1``, zero velocity
    and acceleration at both ends (peak rate 1.875 at ``u = 0.5``)."""
    u = min(max(u, 0.0), 1.0)
    return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)


def time_law(u: float) -> tuple[float, float, float]:
    """The rest-to-rest quintic time law ``s(u) = 10u³ − 15u⁴ + 6u⁵`` and its first two
    derivatives with respect to ``u`` (normalised time, clamped to [0, 1])."""
    u = min(max(u, 0.0), 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    ds = 30.0 * u * u * (1.0 - u) ** 2
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, ds, dds


def _vector(value: npt.ArrayLike, n: int | None, what: str) -> FloatArray:
    array = np.atleast_1d(np.asarray(value, dtype=np.float64)).astype(np.float64, copy=True)
    if array.ndim != 1 or (n is not None and array.shape[0] != n):
        raise ValueError(f"{what}: expected shape ({n},), got {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{what}: not finite: {array}")
    return array


@dataclass(frozen=True)
class Quintic:
    """A quintic segment over ``n`` components (build it with :meth:`between`).

    Attributes:
        coefficients: shape ``(6, n)``, ``coefficients[k]`` multiplies ``τᵏ``.
        duration: ``T`` [s], > 0.
        end: ``(p1, v1, a1)``, returned exactly for ``τ ≥ T``.
    """

    coefficients: FloatArray
    duration: float
    end: tuple[FloatArray, FloatArray, FloatArray]
    _columns: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # each component's six coefficients as Python floats: :meth:`position` evaluates a
        # few components faster in floats than NumPy does on arrays of three, and the same
        # IEEE operations in the same order give the same numbers
        object.__setattr__(self, "_columns", tuple(map(tuple, self.coefficients.T.tolist())))

    @classmethod
    def between(
        cls,
        p0: npt.ArrayLike,
        p1: npt.ArrayLike,
        duration: float,
        v0: npt.ArrayLike | None = None,
        a0: npt.ArrayLike | None = None,
        v1: npt.ArrayLike | None = None,
        a1: npt.ArrayLike | None = None,
    ) -> Quintic:
        """The segment from ``(p0, v0, a0)`` to ``(p1, v1, a1)`` in ``duration`` seconds;
        missing velocities and accelerations are zero.

        Raises:
            ValueError: a duration that is not a finite positive number, shapes that differ,
                or non-finite values.
        """
        if not (np.isfinite(duration) and duration > 0.0):
            raise ValueError(f"quintic duration must be a finite number > 0 s, got {duration}")
        start = _vector(p0, None, "p0")
        n = start.shape[0]
        goal = _vector(p1, n, "p1")
        zero = np.zeros(n)
        w0 = zero if v0 is None else _vector(v0, n, "v0")
        b0 = zero if a0 is None else _vector(a0, n, "a0")
        w1 = zero if v1 is None else _vector(v1, n, "v1")
        b1 = zero if a1 is None else _vector(a1, n, "a1")
        T = float(duration)
        h = goal - start
        c = np.empty((6, n))
        c[0] = start
        c[1] = w0
        c[2] = 0.5 * b0
        c[3] = (20.0 * h - (8.0 * w1 + 12.0 * w0) * T - (3.0 * b0 - b1) * T**2) / (2.0 * T**3)
        c[4] = (-30.0 * h + (14.0 * w1 + 16.0 * w0) * T + (3.0 * b0 - 2.0 * b1) * T**2) / (
            2.0 * T**4
        )
        c[5] = (12.0 * h - 6.0 * (w1 + w0) * T + (b1 - b0) * T**2) / (2.0 * T**5)
        end = (goal, w1.copy(), b1.copy())
        for array in (c, *end):
            array.setflags(write=False)
        return cls(coefficients=c, duration=T, end=end)

    @property
    def size(self) -> int:
        """Number of components ``n``."""
        return int(self.coefficients.shape[1])

    def evaluate(self, tau: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(p, ṗ, p̈)`` at ``tau`` seconds after the start (clamped to ``[0, T]``; exactly
        the end values for ``tau ≥ T``). New arrays, shape ``(n,)``."""
        if tau >= self.duration:
            p1, v1, a1 = self.end
            return p1.copy(), v1.copy(), a1.copy()
        t = max(tau, 0.0)
        c = self.coefficients
        p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
        v = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])))
        a = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]))
        return p, v, a

    def position(self, tau: float) -> FloatArray:
        """``p`` only, at ``tau`` seconds after the start (clamped as :meth:`evaluate`)."""
        if tau >= self.duration:
            return self.end[0].copy()
        t = float(max(tau, 0.0))
        return np.array(
            [
                c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
                for c0, c1, c2, c3, c4, c5 in self._columns
            ]
        )

    def done(self, tau: float) -> bool:
        """Whether the segment has ended at ``tau`` seconds after its start."""
        return tau >= self.duration
