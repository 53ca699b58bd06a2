"""Rotations as URDF writes them."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["rpy_matrix"]


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The rotation R = Rz(yaw) · Ry(pitch) · Rx(roll) of URDF's fixed-axis ``rpy`` = (roll,
    pitch, yaw) [rad]: about x, then y, then z, all fixed axes."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])  # fmt: skip
