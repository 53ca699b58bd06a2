"""Damped least squares with damping that varies smoothly with the smallest singular value.

For a task Jacobian J (m × k) with singular values σ₁ ≥ … ≥ σ_r, the damped pseudo-inverse is

    J^# = V diag(σᵢ / (σᵢ² + λ²)) Uᵀ,

with the damping (Nakamura–Hanafusa / Chiaverini)

    λ² = λ_max² (1 − (σ_min/ε)²)   if σ_min < ε,   else 0.

λ² is continuous in σ_min (and so in the configuration): there is no switching that could make
the joints chatter. Far from singularities (σ_min ≥ ε) the solution is the exact minimum-norm one.
Defaults: ε = 0.04, λ_max = 0.04 (Jacobian entries in m/rad and rad/rad, SI).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DampedInverse", "Damping", "damped_inverse"]


@dataclass(frozen=True)
class Damping:
    """Damping law parameters: ``threshold`` ε and ``max_damping`` λ_max (SI)."""

    threshold: float = 0.04
    max_damping: float = 0.04

    def lambda_sq(self, sigma_min: float) -> float:
        """λ² for the smallest singular value ``sigma_min``."""
        if sigma_min >= self.threshold:
            return 0.0
        ratio = sigma_min / self.threshold
        return self.max_damping**2 * (1.0 - ratio * ratio)


@dataclass(frozen=True)
class DampedInverse:
    """A damped pseudo-inverse with its SVD facts (``condition`` = σ_min/σ_max, 0 when J = 0)."""

    pinv: np.ndarray  # k × m
    sigma: np.ndarray
    condition: float
    lambda_sq: float


def damped_inverse(J: np.ndarray, damping: Damping) -> DampedInverse:
    """Damped pseudo-inverse of ``J`` (m × k). The smallest singular value is the m-th one
    (rows ≤ columns for every task stack of this solver); fewer nonzero columns than rows
    (e.g. collision rows, whose columns of the vehicle and of joints moving both links are
    exactly 0) bound the rank below m: σ_min = 0 exactly, not the rounding noise the SVD
    gives for it."""
    m, k = J.shape
    if m == 0 or k == 0:
        return DampedInverse(np.zeros((k, m)), np.zeros(0), 1.0 if m == 0 else 0.0, 0.0)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = float(s[-1]) if int(np.count_nonzero(np.any(J != 0.0, axis=0))) >= m else 0.0
    sigma_max = float(s[0])
    lam = damping.lambda_sq(sigma_min)
    denom = s * s + lam
    with np.errstate(divide="ignore", invalid="ignore"):
        gain = np.where(denom > 1e-24, s / denom, 0.0)
    pinv = (Vt.T * gain) @ U.T
    condition = sigma_min / sigma_max if sigma_max > 0 else 0.0
    return DampedInverse(pinv, s, condition, lam)
