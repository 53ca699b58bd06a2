"""Holonomic omni-wheel drive: wheel rates ↔ body twist, and the odometry step.

A wheel ``i`` (:class:`~redundancy.model.description.WheelDescription`) has its centre ``p_i``
and its rolling direction ``d_i = axle_i × ẑ`` in the *vehicle frame* (x forward, y left,
z up). Its rollers let it slide freely along its axle, so only the component of the wheel
centre's velocity along ``d_i`` turns it:

    R_i · φ̇_i = d_i · (v + ω ẑ × p_i)
              = d_ix v_x + d_iy v_y + (p_ix d_iy − p_iy d_ix) ω

with ``(v_x, v_y)`` [m/s] the velocity of the vehicle-frame origin in the vehicle frame, ``ω``
[rad/s] the yaw rate and ``φ̇_i`` [rad/s] the wheel's rate (right-hand rule about its axle).
Stacked, ``φ̇ = J · (v_x, v_y, ω)`` with ``J`` of shape ``(n_wheels, 3)``. With at least three
wheels whose rows span the plane's twists, ``J`` has rank 3 and its left inverse
``J⁺ = (JᵀJ)⁻¹Jᵀ`` gives the least-squares body twist of any wheel rates (wheel rates outside
the range of ``J`` mean slip; ``J⁺`` spreads it in the least-squares sense).

SmartPal5 (X layout, axles pointing away from the footprint centre, ``J1`` front-left, ``J2``
rear-left, ``J3`` rear-right, ``J4`` front-right; radius 0.06 m) gives, per unit twist:

* pure forward ``v_x``: wheel rates ``(+, +, −, −) · v_x / (√2 R)``;
* pure leftward ``v_y``: ``(−, +, +, −) · v_y / (√2 R)``;
* pure yaw ``ω`` (counter-clockwise): all four negative, ``−(+ℓ_f, +ℓ_r, +ℓ_r, +ℓ_f)·ω/(√2 R)``
  with ``ℓ_f = 0.2 + 0.1305`` m for the front wheels and ``ℓ_r = 0.2 + 0.2695`` m for the rear
  ones: the footprint centre lies 0.0695 m behind the vehicle-frame origin (below the waist),
  so the rear wheels roll faster.

**Odometry step (midpoint rule).** Poses ``(x, y, θ)`` [m, m, rad] are the vehicle frame in
the odometry frame. One step from ``pose_from`` to ``pose_to`` is taken as a constant body
displacement at the midpoint heading ``θ_m = (θ_from + θ_to) / 2``:

    δb = (R(θ_m)ᵀ (x_to − x_from, y_to − y_from), θ_to − θ_from),   Δφ = J · δb

(:meth:`OmniDrive.wheel_increments`), and its inverse (:meth:`OmniDrive.integrate`):
``δb = J⁺ Δφ``, ``θ_to = θ_from + δb_θ``, ``θ_m = θ_from + δb_θ / 2``,
``(x, y)_to = (x, y)_from + R(θ_m) δb_xy``. Because ``J⁺J = I`` and both use the same ``θ_m``,
``integrate(p, wheel_increments(p, q)) == q`` to rounding (≈1e-15 m per step), so a
virtual → wheels → virtual round trip of a whole path is exact. The rule is second-order
accurate for a real path (error O(δθ²·δs) per step). θ is not wrapped; wheel angles are
continuous (unwrapped) joint angles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray

from ..model.description import RobotDescription, WheelDescription

__all__ = ["OmniDrive"]


_RANK_TOLERANCE = 1e-9


def _pose(values: npt.ArrayLike, what: str) -> FloatArray:
    pose = np.asarray(values, dtype=np.float64)
    if pose.shape != (3,):
        raise ValueError(f"{what}: expected a pose (x [m], y [m], θ [rad]), got shape {pose.shape}")
    return pose


class OmniDrive:
    """The kinematics of a vehicle on omni wheels (immutable after construction).

    Attributes:
        wheels: the wheels, in the order of every wheel vector of this class.
        jacobian: ``J``, shape ``(n_wheels, 3)``: wheel rates [rad/s] per body twist
            ``(v_x [m/s], v_y [m/s], ω [rad/s])`` in the vehicle frame (read-only).
        pseudo_inverse: ``J⁺ = (JᵀJ)⁻¹Jᵀ``, shape ``(3, n_wheels)`` (read-only).
    """

    def __init__(self, wheels: Sequence[WheelDescription]) -> None:
        """Build the drive from its wheels (vehicle frame, metres).

        Raises:
            ValueError: fewer than three wheels, a non-positive radius, or wheels whose rows do
                not span the three planar twists (rank < 3).
        """
        if len(wheels) < 3:
            raise ValueError(f"an omni drive needs at least 3 wheels, got {len(wheels)}")
        rows = []
        for wheel in wheels:
            if not wheel.radius > 0.0:
                raise ValueError(f"wheel {wheel.joint}: radius must be > 0, got {wheel.radius}")
            dx, dy, _ = wheel.rolling
            px, py, _ = wheel.position
            rows.append([dx / wheel.radius, dy / wheel.radius, (px * dy - py * dx) / wheel.radius])
        jacobian = np.array(rows, dtype=np.float64)
        singular = np.linalg.svd(jacobian, compute_uv=False)
        if singular[-1] <= _RANK_TOLERANCE * singular[0]:
            names = [w.joint for w in wheels]
            raise ValueError(f"wheels {names} do not span the planar twists (rank < 3)")
        pseudo_inverse: FloatArray = np.asarray(
            np.linalg.solve(jacobian.T @ jacobian, jacobian.T), dtype=np.float64
        )
        jacobian.setflags(write=False)
        pseudo_inverse.setflags(write=False)
        self.wheels: tuple[WheelDescription, ...] = tuple(wheels)
        self.jacobian: FloatArray = jacobian
        self.pseudo_inverse: FloatArray = pseudo_inverse

    @classmethod
    def from_robot(cls, robot: RobotDescription) -> OmniDrive:
        """The drive of ``robot.vehicle`` (its drive kind must be an omni drive, ``omni*``)."""
        vehicle = robot.vehicle
        kind = "fixed base" if vehicle is None else vehicle.drive_kind
        if vehicle is None or not kind.startswith("omni"):
            raise ValueError(f"{robot.name}: drive kind {kind!r} is not an omni-wheel drive")
        return cls(vehicle.wheels)

    @property
    def n_wheels(self) -> int:
        return len(self.wheels)

    @property
    def wheel_joints(self) -> tuple[str, ...]:
        """The wheels' joint names, in wheel order."""
        return tuple(w.joint for w in self.wheels)

    # ---------------------------------------------------------------- rates ↔ twist
    def wheel_rates(self, v_x: float, v_y: float, omega: float) -> FloatArray:
        """Wheel angular rates [rad/s], shape ``(n_wheels,)``, of the body twist ``v_x``,
        ``v_y`` [m/s] (vehicle-frame origin, vehicle frame) and ``omega`` [rad/s] (yaw)."""
        return self.jacobian @ np.array([v_x, v_y, omega], dtype=np.float64)

    def body_twist(self, wheel_rates: npt.ArrayLike) -> FloatArray:
        """The least-squares body twist ``(v_x [m/s], v_y [m/s], ω [rad/s])`` in the vehicle
        frame of wheel rates [rad/s] (the left inverse of :meth:`wheel_rates`)."""
        rates = np.asarray(wheel_rates, dtype=np.float64)
        if rates.shape != (self.n_wheels,):
            raise ValueError(f"expected {self.n_wheels} wheel rates, got shape {rates.shape}")
        result: FloatArray = self.pseudo_inverse @ rates
        return result

    # ------------------------------------------------------------------ odometry step
    def wheel_increments(self, pose_from: npt.ArrayLike, pose_to: npt.ArrayLike) -> FloatArray:
        """Wheel-angle increments [rad], shape ``(n_wheels,)``, that move the vehicle from
        ``pose_from`` to ``pose_to`` (odometry frame: x, y [m], θ [rad]) in one step, with the
        body displacement taken at the midpoint heading (see the module documentation)."""
        x0, y0, t0 = _pose(pose_from, "pose_from").tolist()
        x1, y1, t1 = _pose(pose_to, "pose_to").tolist()
        dx, dy, dtheta = x1 - x0, y1 - y0, t1 - t0  # in floats: the same as on the arrays
        heading = t0 + 0.5 * dtheta
        c, s = math.cos(heading), math.sin(heading)
        body = np.array([c * dx + s * dy, -s * dx + c * dy, dtheta])
        result: FloatArray = self.jacobian @ body
        return result

    def integrate(self, pose: npt.ArrayLike, wheel_increments: npt.ArrayLike) -> FloatArray:
        """The pose (x, y [m], θ [rad], odometry frame) reached from ``pose`` after the wheels
        turned by ``wheel_increments`` [rad]: the exact inverse of :meth:`wheel_increments`
        (least squares when the increments are not consistent, i.e. the wheels slipped)."""
        x0, y0, t0 = _pose(pose, "pose").tolist()
        return np.array(self.step_pose(x0, y0, t0, wheel_increments))

    def step_pose(
        self, x: float, y: float, theta: float, wheel_increments: npt.ArrayLike
    ) -> tuple[float, float, float]:
        """:meth:`integrate` from the pose ``x``, ``y`` [m], ``theta`` [rad] given as floats,
        the pose reached as floats (the same numbers)."""
        bx, by, dtheta = self.body_twist(wheel_increments).tolist()
        heading = theta + 0.5 * dtheta
        c, s = math.cos(heading), math.sin(heading)
        # in floats: the same operations as ``start + [c bx − s by, s bx + c by, δθ]``
        return x + (c * bx - s * by), y + (s * bx + c * by), theta + dtheta
