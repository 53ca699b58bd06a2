"""The pure core of the trajectory module: channels that follow quintic segments.

No ports, no units: SI values (m, rad) and times in seconds on the caller's clock.

* :class:`LinearChannel` — a vector (a hand position, the vehicle x, y, θ, an elbow angle, the
  waist pitch). A new target at time ``t₀`` starts a :class:`~.quintic.Quintic` from the
  channel's state at ``t₀`` (position, velocity, acceleration of the running segment) to the
  target at rest: no jump in position, velocity or acceleration.
* :class:`RotationChannel` — a rotation ``R(t) = R₀ · exp(r(t))`` with ``R₀`` the channel's
  rotation at ``t₀`` and ``r`` a quintic of the rotation vector from 0 to
  ``log(R₀ᵀ R_target)``. From rest every component of ``r`` follows the same time law, so
  ``r(t)`` stays on the line from 0 to the target vector and ``R(t)`` on the SO(3) geodesic
  (constant relative axis). Retargeted while turning, ``r`` starts with ``ṙ(0) = ω`` and
  ``r̈(0) = ω̇`` (body frame of ``R₀``), which matches the angular velocity and acceleration
  exactly because the exponential's right Jacobian is the identity at 0 and its first-order
  term does not act on ``ṙ`` (see :mod:`.trajectory_so3`). *Approximation*: each component of
  ``r`` then gets its own quintic, so the path bends from the old motion into the target and is
  not a geodesic; it ends exactly at the target, at rest.
* :class:`TrajectoryGenerator` — the hand poses and the redundant axes of the trajectory
  module, grouped as the final-target ports group them (:class:`AxisGroup`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray, IndexArray

from .quintic import Quintic
from .trajectory_so3 import body_rates, exp_so3, log_so3, orthonormalize

__all__ = ["AxisGroup", "LinearChannel", "RotationChannel", "TrajectoryGenerator"]


class LinearChannel:
    """A vector of ``n`` values following quintic segments (see the module documentation)."""

    def __init__(self, value: npt.ArrayLike) -> None:
        """Hold ``value`` (shape ``(n,)``) at rest until the first target."""
        hold = np.array(value, dtype=np.float64, ndmin=1)
        self._hold = hold
        self._segment: Quintic | None = None
        self._start = 0.0

    @property
    def size(self) -> int:
        return int(self._hold.shape[0])

    @property
    def target(self) -> FloatArray:
        """Where the channel is going (the held value before any target)."""
        return (self._hold if self._segment is None else self._segment.end[0]).copy()

    def moving(self, now: float) -> bool:
        """Whether a segment is still running at ``now``."""
        return self._segment is not None and not self._segment.done(now - self._start)

    def value(self, now: float) -> FloatArray:
        """``p`` at ``now`` [s] (a new array)."""
        if self._segment is None:
            return self._hold.copy()
        return self._segment.position(now - self._start)

    def state(self, now: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(p, ṗ, p̈)`` at ``now`` [s]."""
        if self._segment is None:
            zero = np.zeros(self.size)
            return self._hold.copy(), zero, zero.copy()
        return self._segment.evaluate(now - self._start)

    def retarget(self, now: float, target: npt.ArrayLike, duration: float) -> None:
        """Go to ``target`` (shape ``(n,)``), arriving at rest ``duration`` seconds after
        ``now``, from the state at ``now``. Raises ``ValueError`` for a bad duration or shape."""
        p, v, a = self.state(now)
        self._segment = Quintic.between(p, target, duration, v0=v, a0=a)
        self._start = now


class RotationChannel:
    """A rotation following quintic segments of its rotation vector (module documentation)."""

    def __init__(self, rotation: npt.ArrayLike) -> None:
        """Hold ``rotation`` (3×3, orthonormalised) at rest until the first target."""
        self._base = orthonormalize(rotation)
        self._segment: Quintic | None = None
        self._start = 0.0
        self._end: FloatArray | None = None

    def moving(self, now: float) -> bool:
        """Whether a segment is still running at ``now``."""
        return self._segment is not None and not self._segment.done(now - self._start)

    def rotation(self, now: float) -> FloatArray:
        """``R`` at ``now`` (a new array; cached once the segment has ended)."""
        if self._segment is None:
            return self._base.copy()
        tau = now - self._start
        if self._segment.done(tau):
            if self._end is None:
                self._end = self._base @ exp_so3(self._segment.end[0])
            return self._end.copy()
        result: FloatArray = self._base @ exp_so3(self._segment.position(tau))
        return result

    def state(self, now: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(R, ω, ω̇)`` at ``now``: the rotation, and its body angular velocity [rad/s] and
        acceleration [rad/s²]."""
        if self._segment is None:
            return self._base.copy(), np.zeros(3), np.zeros(3)
        r, dr, ddr = self._segment.evaluate(now - self._start)
        omega, alpha = body_rates(r, dr, ddr)
        return self.rotation(now), omega, alpha

    def retarget(self, now: float, target: npt.ArrayLike, duration: float) -> None:
        """Turn to ``target`` (3×3 rotation), arriving at rest ``duration`` seconds after
        ``now``, from the rotation, angular velocity and acceleration at ``now``."""
        rotation, omega, alpha = self.state(now)
        base = orthonormalize(rotation)
        goal = log_so3(base.T @ orthonormalize(target))
        self._segment = Quintic.between(np.zeros(3), goal, duration, v0=omega, a0=alpha)
        self._base = base
        self._start = now
        self._end = None


@dataclass(frozen=True)
class AxisGroup:
    """Redundant axes that share one final-target port (the vehicle, an elbow, the waist).

    Attributes:
        name: the group's name (its final-target port).
        indices: positions of the group's values in the axes vector, in the port's order.
        passthrough: per value, ``True`` for a dummy axis: its target is taken as it is, at
            once (it drives nothing), instead of being interpolated.
    """

    name: str
    indices: tuple[int, ...]
    passthrough: tuple[bool, ...]

    def __post_init__(self) -> None:
        if len(self.indices) != len(self.passthrough):
            raise ValueError(f"axis group {self.name}: indices and passthrough differ in length")


class TrajectoryGenerator:
    """Hand poses and redundant axes following quintic segments (SI, times in seconds).

    Args:
        poses: the initial poses, shape ``(k, 4, 4)`` (metres), held until their targets.
        axes: the initial redundant axes, shape ``(n,)`` (m, rad), held until their targets.
        groups: how the axes are targeted; an axis in no group is held for ever.
    """

    def __init__(
        self, poses: npt.ArrayLike, axes: npt.ArrayLike, groups: Sequence[AxisGroup]
    ) -> None:
        transforms = np.asarray(poses, dtype=np.float64)
        if transforms.ndim != 3 or transforms.shape[1:] != (4, 4):
            raise ValueError(f"poses: expected shape (k, 4, 4), got {transforms.shape}")
        self._positions = [LinearChannel(T[:3, 3]) for T in transforms]
        self._rotations = [RotationChannel(T[:3, :3]) for T in transforms]
        self._axes = np.array(axes, dtype=np.float64, ndmin=1)
        self.groups: tuple[AxisGroup, ...] = tuple(groups)
        self.pose_revision = 0
        """Counts the changes of the poses' segments or held values (a retarget, a rebase):
        while it stays the same and :meth:`poses_settled` holds, :meth:`sample_poses` returns
        the same values."""
        self.axes_revision = 0
        """The same for the axes (:meth:`axes_settled`, :meth:`sample_axes`)."""
        self._group_channels: list[tuple[IndexArray, IndexArray, LinearChannel]] = []
        for group in self.groups:
            index = np.array(group.indices, dtype=np.intp)
            if index.size and (index.min() < 0 or index.max() >= self._axes.shape[0]):
                raise ValueError(f"axis group {group.name}: index outside the axes vector")
            moving = index[~np.array(group.passthrough, dtype=bool)]
            self._group_channels.append((index, moving, LinearChannel(self._axes[moving])))

    @property
    def n_poses(self) -> int:
        return len(self._positions)

    def poses_settled(self, now: float) -> bool:
        """Whether no pose is moving at ``now``: every segment has ended (or none was started),
        so :meth:`sample_poses` gives the same values at every later time until the next change
        (:attr:`pose_revision`)."""
        return not (
            any(channel.moving(now) for channel in self._positions)
            or any(channel.moving(now) for channel in self._rotations)
        )

    def axes_settled(self, now: float) -> bool:
        """Whether no axis is moving at ``now`` (as :meth:`poses_settled`, for
        :meth:`sample_axes` and :attr:`axes_revision`)."""
        return not any(channel.moving(now) for _, _, channel in self._group_channels)

    def retarget_pose(self, now: float, k: int, target: npt.ArrayLike, duration: float) -> None:
        """Move pose ``k`` to ``target`` (4×4, metres) in ``duration`` seconds from ``now``:
        position and rotation with the same start and duration."""
        T = np.asarray(target, dtype=np.float64)
        if T.shape != (4, 4):
            raise ValueError(f"pose target: expected shape (4, 4), got {T.shape}")
        self.pose_revision += 1
        self._positions[k].retarget(now, T[:3, 3], duration)
        self._rotations[k].retarget(now, T[:3, :3], duration)

    def rebase_pose(self, now: float, k: int, current: npt.ArrayLike) -> bool:
        """If pose ``k`` is at rest at ``now``, restart it from ``current`` (4×4, metres, the
        measured pose): a new target then starts from the current value (spec §5), not from a
        reference the robot has drifted away from. Returns whether it was rebased."""
        if self._positions[k].moving(now) or self._rotations[k].moving(now):
            return False
        T = np.asarray(current, dtype=np.float64)
        self.pose_revision += 1
        self._positions[k] = LinearChannel(T[:3, 3])
        self._rotations[k] = RotationChannel(T[:3, :3])
        return True

    def rebase_axes(self, now: float, group: int, current: npt.ArrayLike) -> bool:
        """If the axes of ``groups[group]`` are at rest at ``now``, restart them from the
        measured axes vector ``current`` (shape ``(n,)``, SI). Returns whether they were."""
        index, moving, channel = self._group_channels[group]
        if channel.moving(now):
            return False
        values = np.asarray(current, dtype=np.float64)
        self.axes_revision += 1
        self._group_channels[group] = (index, moving, LinearChannel(values[moving]))
        return True

    def retarget_axes(self, now: float, group: int, values: npt.ArrayLike, duration: float) -> None:
        """Move the axes of ``groups[group]`` to ``values`` (port order of the group, SI) in
        ``duration`` seconds from ``now``; dummy axes take their value at once."""
        index, _, channel = self._group_channels[group]
        target = np.asarray(values, dtype=np.float64)
        if target.shape != (index.shape[0],):
            raise ValueError(
                f"axis group {self.groups[group].name}: expected {index.shape[0]} values, "
                f"got shape {target.shape}"
            )
        passthrough = np.array(self.groups[group].passthrough, dtype=bool)
        self.axes_revision += 1
        channel.retarget(now, target[~passthrough], duration)
        self._axes[index[passthrough]] = target[passthrough]

    def sample(self, now: float) -> tuple[FloatArray, FloatArray]:
        """The references at ``now``: poses ``(k, 4, 4)`` and axes ``(n,)`` (new arrays)."""
        return self.sample_poses(now), self.sample_axes(now)

    def sample_poses(self, now: float) -> FloatArray:
        """The pose references at ``now``, shape ``(k, 4, 4)`` (a new array)."""
        poses = np.zeros((self.n_poses, 4, 4))
        for k, (rotation, position) in enumerate(self.pose_parts(now)):
            poses[k, :3, :3] = rotation
            poses[k, :3, 3] = position
            poses[k, 3, 3] = 1.0
        return poses

    def pose_parts(self, now: float) -> list[tuple[FloatArray, FloatArray]]:
        """Each pose reference at ``now`` as its rotation (3×3) and position (3, metres)."""
        return [
            (rotation.rotation(now), position.value(now))
            for rotation, position in zip(self._rotations, self._positions, strict=True)
        ]

    def sample_axes(self, now: float) -> FloatArray:
        """The axes references at ``now``, shape ``(n,)`` (a new array)."""
        axes = self._axes.copy()
        for _, moving, channel in self._group_channels:
            axes[moving] = channel.value(now)
        return axes
