"""``TrajectoryCalculation``: quintic interpolation of the final targets of the planner (spec §5).

Ports (layouts from :func:`~redundancy.components.ports.port_catalog`, component
``TrajectoryCalculation``; all ``TimedDoubleSeq``):

* in ``xyzR_cur_in`` (24: right then left hand, x, y, z [mm] and R row-major, frame O) and
  ``redun_cur_in`` (8: vehicle x, y [mm], θ, waist rx, ry, rz, right and left elbow [deg]) —
  the current values, from the redundancy module;
* in ``xyzR_R_final_in``, ``xyzR_L_final_in`` (13: x, y, z [mm], R row-major, time [s]),
  ``odv_final_in`` (x, y [mm], θ [deg], time), ``relbow_final_in``, ``lelbow_final_in``
  (angle [deg], time), ``waist_final_in`` (rx, ry, rz [deg], time) — the final targets;
* out ``xyzR_ref_out`` (24) and ``redun_ref_out`` (8) — the references for the redundancy
  module (``xyzR_in``, ``redun_ref_in``), written every cycle once started;
* out ``plan_flag_out`` (1: ``time`` [s], seconds since the start (below) on the execution
  context's clock; 0.0 at the cycle of the start) — the planner's synchronisation trigger,
  written every cycle from the start on: the scenario's clock runs only once the loop through
  the redundancy module is closed (in another process, that module may start later than this
  one).

Behaviour:

* **Start.** Nothing is written to the reference ports until both current values have arrived
  (valid) once. At that cycle they are captured and become the references of every channel,
  held (not followed: following the measured value would let the references drift with the
  robot's tracking error).
* **A new final target** (a new sample on its port, ``is_new()``) starts a quintic to the
  target at rest. A channel that is moving continues from its current reference, velocity and
  acceleration; a channel at rest first restarts from the newest measured value (``xyzR_cur_in``
  / ``redun_cur_in``), so the motion starts from the current value (spec §5) even where the
  robot has drifted from the old reference (an arm carried by the vehicle, a frame reset); over the
  target's ``time`` (see :mod:`.trajectory_channels`): no jump in position, velocity or
  acceleration. Hand positions and rotations share the time law; rotations follow the SO(3)
  geodesic from rest. The vehicle x, y, θ, the elbows and waist ry are interpolated likewise
  (θ and the elbow angles as plain numbers: a target of 170° from −170° turns through 0°).
  The dummy axes (waist rx, rz: slots of kind ``dummy`` in the robot description) pass
  through: their target value is output at once.
* Targets that arrive before the start wait on their ports and are applied at the start.
* **Bad targets** are ignored, with a logged warning, and the channel keeps its motion: a value
  that :func:`~redundancy.model.ports.validate` rejects (length, NaN/Inf, a rotation not
  orthonormal within 1e-6 or a reflection) or a ``time`` ≤ 0 (a robot must never be asked to
  jump). A positive time below ``min_time_s`` is raised to ``min_time_s`` (warning).
* Bad current values before the start are ignored with a warning (the start waits).
* Each activation starts afresh: the current values are captured again and the clock of
  ``plan_flag_out`` restarts at 0 at the new start.

Units: SI inside (m, rad, s); port units only at the ports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray
from redundancy.rtc import TimedDoubleSeq, in_port, out_port

from ..model import DEFAULT_ROBOT, RobotDescription, SlotKind, load_robot
from ..model.ports import (
    PortLayout,
    final_target_to_pose,
    from_si,
    poses_from_port,
    to_si,
    validate,
)
from ..rtc import Component, InPort, Parameter, register_component
from .input_guard import guard_in_ports
from .names import ComponentType
from .ports import port_catalog
from .trajectory_channels import AxisGroup, TrajectoryGenerator

__all__ = ["AXIS_TARGET_PORTS", "HAND_TARGET_PORTS", "TrajectoryCalculation"]


COMPONENT = ComponentType.TRAJECTORY
HAND_TARGET_PORTS = {"xyzR_R_final_in": "right", "xyzR_L_final_in": "left"}
"""Final-target port of each hand → the pose's name in the hand-pose layouts."""
AXIS_TARGET_PORTS = ("odv_final_in", "relbow_final_in", "lelbow_final_in", "waist_final_in")
"""Final-target ports of the redundant axes (their fields name the axes, then ``time``)."""


def _non_negative(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0.0:
        raise ValueError(f"expected a number ≥ 0 (seconds), got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number of seconds, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class _HandTarget:
    port: InPort[TimedDoubleSeq]
    layout: PortLayout
    pose: int  # index among the hand-pose layout's poses


@dataclass(frozen=True)
class _AxisTarget:
    port: InPort[TimedDoubleSeq]
    layout: PortLayout
    group: int  # index among the generator's groups
    values: npt.NDArray[np.intp]  # positions of the target values in the port (all but time)


class _Kept:
    """Port values of a settled generator's references, and which generator state they are."""

    __slots__ = ("generator", "revision", "values")

    def __init__(
        self, generator: TrajectoryGenerator, revision: int, values: tuple[float, ...]
    ) -> None:
        self.generator = generator
        self.revision = revision
        self.values = values

    def valid(self, generator: TrajectoryGenerator, revision: int) -> bool:
        return self.generator is generator and self.revision == revision


@register_component(COMPONENT)
class TrajectoryCalculation(Component):
    """Quintic interpolation from the current references to each new final target (module
    documentation)."""

    robot = Parameter(str, DEFAULT_ROBOT, "robot description: a shipped name or a robot file")
    min_time_s = Parameter(
        float,
        0.1,
        "shortest interpolation time, s; a positive target time below it is raised to it",
        convert=_non_negative,
    )

    xyzR_cur_in = in_port(TimedDoubleSeq)
    redun_cur_in = in_port(TimedDoubleSeq)
    xyzR_R_final_in = in_port(TimedDoubleSeq)
    xyzR_L_final_in = in_port(TimedDoubleSeq)
    odv_final_in = in_port(TimedDoubleSeq)
    relbow_final_in = in_port(TimedDoubleSeq)
    lelbow_final_in = in_port(TimedDoubleSeq)
    waist_final_in = in_port(TimedDoubleSeq)
    xyzR_ref_out = out_port(TimedDoubleSeq)
    redun_ref_out = out_port(TimedDoubleSeq)
    plan_flag_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.generator: TrajectoryGenerator | None = None
        """The pure core, once the current values are captured (``None`` before)."""
        self._started_at: float | None = None  # the cycle both current values had come
        self._current_poses_value: TimedDoubleSeq | None = None  # port units, converted
        self._current_axes_value: TimedDoubleSeq | None = None  # when needed (a rebase)
        self._kept_poses: _Kept | None = None  # the references while they are settled
        self._kept_axes: _Kept | None = None  # (``_references``)
        self._hands: list[_HandTarget] = []
        self._axes: list[_AxisTarget] = []
        self._groups: list[AxisGroup] = []

    # ------------------------------------------------------------------ lifecycle
    def on_initialize(self) -> None:
        description = load_robot(self.robot)
        catalog = port_catalog(description)
        ports = catalog.ports(COMPONENT)
        self._layout_poses_cur = ports["xyzR_cur_in"]
        self._layout_axes_cur = ports["redun_cur_in"]
        self._layout_poses_out = ports["xyzR_ref_out"]
        self._layout_axes_out = ports["redun_ref_out"]
        self._layout_flag = ports["plan_flag_out"]
        out = self._layout_poses_out
        self._pose_slots = [
            (rotation.tolist(), position.tolist())
            for rotation, position in zip(out.rotation_index, out.position_index, strict=True)
        ]  # where each pose's rotation (row-major) and position go on xyzR_ref_out
        self._pose_scale: list[float] = out.scale_from_si.tolist()
        guard_in_ports(self, ports)
        pose_names = self._layout_poses_out.pose_names
        self._hands = [
            _HandTarget(self.in_ports[name], ports[name], pose_names.index(arm))
            for name, arm in HAND_TARGET_PORTS.items()
        ]
        self._groups = []
        self._axes = []
        for name in AXIS_TARGET_PORTS:
            layout = ports[name]
            fields = [f for f in layout.fields if f != "time"]
            group = AxisGroup(
                name=name,
                indices=tuple(self._layout_axes_out.index(f) for f in fields),
                passthrough=tuple(_is_dummy(description, f) for f in fields),
            )
            self._axes.append(
                _AxisTarget(self.in_ports[name], layout, len(self._groups), layout.indices(fields))
            )
            self._groups.append(group)

    def on_activated(self) -> None:
        self.generator = None
        self._started_at = None
        self._current_poses_value = None
        self._current_axes_value = None
        self._kept_poses = self._kept_axes = None

    # ---------------------------------------------------------------------- cycle
    def on_execute(self, now: float) -> None:
        self._capture()
        generator = self.generator
        if generator is not None:
            if self._started_at is None:
                self._started_at = now
            for hand in self._hands:
                self._hand_target(generator, hand, now)
            for axes in self._axes:
                self._axis_target(generator, axes, now)
            pose_values, axes_values = self._references(generator, now)
            self.xyzR_ref_out.write(TimedDoubleSeq.of_floats(now, pose_values), now)
            self.redun_ref_out.write(TimedDoubleSeq.of_floats(now, axes_values), now)
            flag = (float(now - self._started_at),)
            self.plan_flag_out.write(TimedDoubleSeq.of_floats(now, flag), now)

    def _references(
        self, generator: TrajectoryGenerator, now: float
    ) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The port values of the generator's sample at ``now`` (poses, axes). While no pose
        (axis) moves they do not change until the generator's poses (axes) do (its
        ``pose_revision``, ``axes_revision``): the values of the first settled cycle are kept
        and given again."""
        kept = self._kept_poses
        revision = generator.pose_revision
        if kept is not None and kept.valid(generator, revision) and generator.poses_settled(now):
            poses = kept.values
        else:
            poses = self._pose_values(generator.pose_parts(now))
            settled = generator.poses_settled(now)
            self._kept_poses = _Kept(generator, revision, poses) if settled else None
        kept = self._kept_axes
        revision = generator.axes_revision
        if kept is not None and kept.valid(generator, revision) and generator.axes_settled(now):
            axes = kept.values
        else:
            axes = tuple(from_si(self._layout_axes_out, generator.sample_axes(now)).tolist())
            settled = generator.axes_settled(now)
            self._kept_axes = _Kept(generator, revision, axes) if settled else None
        return poses, axes

    def _pose_values(self, parts: list[tuple[FloatArray, FloatArray]]) -> tuple[float, ...]:
        """``poses_to_port`` of the poses given as (rotation, position) pairs, in floats: each
        value its SI value times the port's scale, as on the arrays."""
        scale = self._pose_scale
        values = [0.0 * s for s in scale]
        for (rotation, position), (rotation_slots, position_slots) in zip(
            parts, self._pose_slots, strict=True
        ):
            for j, v in zip(rotation_slots, rotation.reshape(9).tolist(), strict=True):
                values[j] = v * scale[j]
            for j, v in zip(position_slots, position.tolist(), strict=True):
                values[j] = v * scale[j]
        return tuple(values)

    @property
    def _current_poses(self) -> FloatArray | None:
        """The newest valid current poses (SI, ``(k, 4, 4)``), ``None`` before any."""
        value = self._current_poses_value
        return None if value is None else poses_from_port(self._layout_poses_cur, value)

    @property
    def _current_axes(self) -> FloatArray | None:
        """The newest valid current redundant axes (SI), ``None`` before any."""
        value = self._current_axes_value
        return None if value is None else to_si(self._layout_axes_cur, value)

    def _capture(self) -> None:
        """Keep the newest valid current values; when both have arrived once, they become the
        held references of a new generator. Later, a channel at rest restarts from them when it
        gets a new target."""
        poses = self._valid(self.xyzR_cur_in, self._layout_poses_cur, "current value")
        if poses is not None:
            self._current_poses_value = poses
        axes = self._valid(self.redun_cur_in, self._layout_axes_cur, "current value")
        if axes is not None:
            self._current_axes_value = axes
        if self.generator is None:
            current_poses, current_axes = self._current_poses, self._current_axes
            if current_poses is not None and current_axes is not None:
                self.generator = TrajectoryGenerator(current_poses, current_axes, self._groups)

    def _valid(
        self, port: InPort[TimedDoubleSeq], layout: PortLayout, what: str
    ) -> TimedDoubleSeq | None:
        """The new sample of ``port`` if one has come and it is a valid value of ``layout``, else
        ``None`` (and a warning when it is not valid)."""
        if not port.is_new():
            return None
        sample = port.read()
        if sample is None:
            return None
        value = sample.value
        rejection = validate(layout, value)
        if rejection is not None:
            self.logger.warning("%s: %s ignored: %s", self.name, what, rejection)
            return None
        return value

    def _duration(self, port: str, time: float) -> float | None:
        if not time > 0.0:
            self.logger.warning(
                "%s: target on %s ignored: time %g s ≤ 0 (a robot is never asked to jump)",
                self.name,
                port,
                time,
            )
            return None
        if time < self.min_time_s:
            self.logger.warning(
                "%s: target on %s: time %g s raised to min_time_s = %g s",
                self.name,
                port,
                time,
                self.min_time_s,
            )
            return self.min_time_s
        return time

    def _hand_target(self, generator: TrajectoryGenerator, hand: _HandTarget, now: float) -> None:
        value = self._valid(hand.port, hand.layout, "final target")
        if value is None:
            return
        transform, time = final_target_to_pose(hand.layout, value)
        duration = self._duration(hand.port.name, time)
        if duration is not None:
            current = self._current_poses
            if current is not None:
                generator.rebase_pose(now, hand.pose, current[hand.pose])
            generator.retarget_pose(now, hand.pose, transform, duration)

    def _axis_target(self, generator: TrajectoryGenerator, axes: _AxisTarget, now: float) -> None:
        value = self._valid(axes.port, axes.layout, "final target")
        if value is None:
            return
        si = to_si(axes.layout, value)
        duration = self._duration(axes.port.name, float(si[axes.layout.index("time")]))
        if duration is not None:
            current = self._current_axes
            if current is not None:
                generator.rebase_axes(now, axes.group, current)
            generator.retarget_axes(now, axes.group, si[axes.values], duration)


def _is_dummy(robot: RobotDescription, axis_name: str) -> bool:
    """Whether the redundant axis ``axis_name`` is a dummy virtual slot (drives nothing)."""
    for axis in robot.redundant:
        if axis.name == axis_name:
            return axis.slot is not None and robot.slots[axis.slot].kind == SlotKind.DUMMY
    raise KeyError(f"{robot.name}: no redundant axis {axis_name!r}")
