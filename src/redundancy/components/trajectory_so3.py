"""SO(3) helpers of the trajectory module: exponential, logarithm, right Jacobian, and the body
angular velocity and acceleration of a rotation ``R(t) = R₀ · exp(r(t))``.

Conventions: ``hat(w)`` is the skew matrix with ``hat(w) x = w × x``; a rotation vector ``r``
[rad] has angle ``θ = |r|`` and axis ``r / θ``; angular velocities are in the **body** frame of
``R(t)`` (``Rᵀ Ṙ = hat(ω)``), rad/s, and accelerations rad/s².

With the right Jacobian ``J_r(r) = I − a(θ) hat(r) + b(θ) hat(r)²``, ``a = (1 − cos θ)/θ²``,
``b = (θ − sin θ)/θ³``:

    ω = J_r(r) ṙ,
    ω̇ = J_r(r) r̈ − (a'/θ)(r·ṙ) (r × ṙ) + (b'/θ)(r·ṙ) r × (r × ṙ) + b ṙ × (r × ṙ).

At ``r = 0`` these reduce to ``ω = ṙ`` and ``ω̇ = r̈`` exactly, which is what lets a new
segment start from the current rotation with the current angular velocity and acceleration.
The scalar functions use their Taylor series for small θ (no cancellation).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray

__all__ = [
    "body_rates",
    "exp_so3",
    "hat",
    "log_so3",
    "orthonormalize",
    "right_jacobian",
]


_SERIES_BELOW = 0.1  # rad: Taylor series of the scalar functions below this angle
_SERIES_TERMS = 7
_NEAR_PI = 1e-5  # sin θ below this (θ near π): axis from the symmetric part


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a × b`` for 3-vectors (``np.cross`` is slow for a single pair)."""
    ax, ay, az = a.tolist()
    bx, by, bz = b.tolist()
    return np.array([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])


def hat(w: npt.ArrayLike) -> FloatArray:
    """The skew-symmetric matrix of a 3-vector: ``hat(w) @ x == np.cross(w, x)``."""
    x, y, z = np.asarray(w, dtype=np.float64)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _series_coefficients(first: int, derivative: bool) -> tuple[float, ...]:
    """Coefficients ``c_j`` of ``Σ_j c_j θ^{2j}`` for ``Σ_k (−1)^k θ^{2k} / (2k + first)!``, or,
    with ``derivative``, for its d/dθ divided by θ."""
    if derivative:
        return tuple(
            (-1) ** k * 2 * k / math.factorial(2 * k + first) for k in range(1, _SERIES_TERMS)
        )
    return tuple((-1) ** k / math.factorial(2 * k + first) for k in range(_SERIES_TERMS))


_SERIES = {
    (first, derivative): _series_coefficients(first, derivative)
    for first in (1, 2, 3)
    for derivative in (False, True)
}


def _series(theta2: float, first: int, derivative: bool) -> float:
    """Σ_k (−1)^k θ^{2k} / (2k + first)!, or for ``derivative`` its d/dθ divided by θ
    (Horner's scheme in θ²)."""
    total = 0.0
    for c in reversed(_SERIES[first, derivative]):
        total = total * theta2 + c
    return total


def _a(theta: float) -> float:
    """(1 − cos θ) / θ²."""
    if theta < _SERIES_BELOW:
        return _series(theta * theta, 2, False)
    half = math.sin(0.5 * theta)
    return 2.0 * half * half / (theta * theta)


def _b(theta: float) -> float:
    """(θ − sin θ) / θ³."""
    if theta < _SERIES_BELOW:
        return _series(theta * theta, 3, False)
    return (theta - math.sin(theta)) / theta**3


def _da_over_theta(theta: float) -> float:
    """a'(θ) / θ = (θ sin θ − 2 (1 − cos θ)) / θ⁴."""
    if theta < _SERIES_BELOW:
        return _series(theta * theta, 2, True)
    return (theta * math.sin(theta) - 2.0 * (1.0 - math.cos(theta))) / theta**4


def _db_over_theta(theta: float) -> float:
    """b'(θ) / θ = (θ (1 − cos θ) − 3 (θ − sin θ)) / θ⁵."""
    if theta < _SERIES_BELOW:
        return _series(theta * theta, 3, True)
    return (theta * (1.0 - math.cos(theta)) - 3.0 * (theta - math.sin(theta))) / theta**5


def exp_so3(r: npt.ArrayLike) -> FloatArray:
    """The rotation matrix of the rotation vector ``r`` [rad] (Rodrigues' formula)."""
    v = np.asarray(r, dtype=np.float64)
    theta = math.sqrt(float(v.dot(v)))  # what np.linalg.norm computes for a vector
    x, y, z = v.tolist()
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])  # hat(v)
    # sin θ / θ
    sinc = _series(theta * theta, 1, False) if theta < _SERIES_BELOW else math.sin(theta) / theta
    a = _a(theta)
    # I + sinc K + a K²: K² by NumPy (its BLAS rounding), the rest element by element in
    # floats, the same operations in the same order as on the arrays
    (k00, k01, k02), (k10, k11, k12), (k20, k21, k22) = (K @ K).tolist()
    result: FloatArray = np.array(
        [
            [1.0 + sinc * 0.0 + a * k00, 0.0 + sinc * -z + a * k01, 0.0 + sinc * y + a * k02],
            [0.0 + sinc * z + a * k10, 1.0 + sinc * 0.0 + a * k11, 0.0 + sinc * -x + a * k12],
            [0.0 + sinc * -y + a * k20, 0.0 + sinc * x + a * k21, 1.0 + sinc * 0.0 + a * k22],
        ]
    )
    return result


def log_so3(R: npt.ArrayLike) -> FloatArray:
    """The rotation vector [rad] of a rotation matrix, angle in ``[0, π]`` (robust near 0 and
    π; at exactly π either of the two opposite vectors)."""
    M = np.asarray(R, dtype=np.float64)
    w = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])  # sin θ · axis
    s = float(np.linalg.norm(w))
    c = 0.5 * (float(np.trace(M)) - 1.0)
    theta = math.atan2(s, c)
    if c < 0.0 and s < _NEAR_PI:
        # θ near π: (R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ
        outer = (0.5 * (M + M.T) - c * np.eye(3)) / (1.0 - c)
        k = int(np.argmax(np.diag(outer)))
        axis = outer[k] / math.sqrt(max(outer[k, k], 1e-300))
        axis /= np.linalg.norm(axis)
        if float(np.dot(axis, w)) < 0.0:
            axis = -axis
        result: FloatArray = theta * axis
        return result
    if s < 1e-300:
        return np.zeros(3)
    return (theta / s) * w


def right_jacobian(r: npt.ArrayLike) -> FloatArray:
    """``J_r(r)``: ``d/dt exp(r) = exp(r) hat(J_r(r) ṙ)``."""
    v = np.asarray(r, dtype=np.float64)
    theta = float(np.linalg.norm(v))
    K = hat(v)
    result: FloatArray = np.eye(3) - _a(theta) * K + _b(theta) * (K @ K)
    return result


def body_rates(
    r: npt.ArrayLike, dr: npt.ArrayLike, ddr: npt.ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Body angular velocity ω [rad/s] and acceleration ω̇ [rad/s²] of ``R₀ · exp(r(t))``
    given ``r``, ``ṙ``, ``r̈`` (see the module documentation)."""
    v = np.asarray(r, dtype=np.float64)
    dv = np.asarray(dr, dtype=np.float64)
    ddv = np.asarray(ddr, dtype=np.float64)
    theta = float(np.linalg.norm(v))
    J = right_jacobian(v)
    omega: FloatArray = J @ dv
    rate = float(np.dot(v, dv))  # θ θ̇
    r_x_dr = _cross(v, dv)
    alpha: FloatArray = (
        J @ ddv
        - _da_over_theta(theta) * rate * r_x_dr
        + _db_over_theta(theta) * rate * _cross(v, r_x_dr)
        + _b(theta) * _cross(dv, r_x_dr)
    )
    return omega, alpha


def orthonormalize(R: npt.ArrayLike) -> FloatArray:
    """The rotation nearest to ``R`` (polar decomposition by SVD, determinant +1)."""
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=np.float64))
    D = np.eye(3)
    D[2, 2] = math.copysign(1.0, float(np.linalg.det(U @ Vt)))
    result: FloatArray = U @ D @ Vt
    return result
