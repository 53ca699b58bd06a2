"""The ``Simulator`` component: the MuJoCo model of the robot behind the ports of spec §5.

The robot is the ``robot`` parameter (a shipped name or a robot file; default ``smartpal5``).
Ports (``TimedDoubleSeq``, real model, one value per real slot in the order of the robot
description's ``real_slots`` — SmartPal5: 23; ``ddq_ref_in`` is read in dynamic mode only):

===============  ====  ===============================================================
``q_ref_in``     in    joint targets [rad] (imposed in high-gain mode)
``dq_ref_in``    in    joint velocity targets [rad/s] (dynamic mode: feed-forward)
``ddq_ref_in``   in    joint acceleration targets [rad/s²] (dynamic mode: feed-forward)
``q_cur_out``    out   current joints of the simulated robot [rad]
``vehicle_out``  out   the simulated vehicle pose: x, y [mm], θ [deg] (odometry frame)
===============  ====  ===============================================================

Each cycle the component advances the engine (:class:`redundancy.sim.Simulator`) by
``period_s`` towards the newest ``q_ref_in`` and writes ``q_cur_out`` and ``vehicle_out``,
stamped ``now`` [s].
Velocities and accelerations are used only in the cycle they arrive (otherwise zero).

* **Before any ``q_ref_in``** it holds the initial configuration (the engine still steps, so
  that its time follows the system's and, in dynamic mode, gravity is held).
* **Bad input** (wrong length, NaN/Inf) is not applied: the last valid reference is held and
  a warning is logged at most once per second of system time.
* **The vehicle.** A base without a drive in the robot file (TIAGo++, PR2, TIAGo Pro) is in
  the real model (x, y [m], θ [rad]) and imposed like every joint; ``vehicle_out`` reports it.
  With a drive (SmartPal5), the wheels do not roll on a floor in the model (no contacts): the
  vehicle pose in the odometry frame is the odometry of the commanded wheel angles: each cycle
  the increments of the drive's wheel angles are integrated with the same omni-drive kinematics
  the controller uses (:class:`redundancy.kinematics.omni_drive.OmniDrive`) and set with
  :meth:`~redundancy.sim.Simulator.set_vehicle_pose` (velocity and acceleration by finite
  differences over the period, the dynamic mode's feed-forward). In high-gain mode the
  controller's odometry of ``q_cur_out`` is therefore the simulated pose exactly.
* **Initial configuration**: the parameters ``initial_q`` (the real values [rad, m]) and
  ``initial_vehicle_pose`` ((x [m], y [m], θ [rad]) in the odometry frame), or
  :meth:`SimulatorComponent.set_initial_state`; applied by :meth:`on_activated` (teleport).
* **Staleness.** Once ``q_ref_in`` has had a value, a reference whose newest value arrived
  more than ``max_age_s`` ago is stale: the simulator holds the last valid reference, without
  velocity or acceleration feed-forward (the robot stands still), and logs once per episode (a
  warning when it goes stale, an info line when a fresh one arrives). In-process the
  controller writes every cycle, so nothing changes there.
* **Rendering**: :meth:`SimulatorComponent.add_step_hook` registers a callable run after every
  step with ``now`` [s]; :attr:`SimulatorComponent.engine` is the engine to render.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray
from redundancy.kinematics.omni_drive import OmniDrive
from redundancy.model import DEFAULT_ROBOT, RobotDescription, load_robot
from redundancy.model.ports import PortLayout, validate
from redundancy.rtc import (
    Component,
    InPort,
    Parameter,
    ParameterError,
    TimedDoubleSeq,
    in_port,
    out_port,
    register_component,
)
from redundancy.sim import Simulator
from redundancy.sim.engine import Mode

from .controller_model import drive_of
from .input_guard import guard_in_ports
from .names import ComponentType
from .ports import port_catalog
from .staleness import StaleWatch, max_age_parameter

__all__ = ["MAX_TIMESTEP_S", "VEHICLE_LAYOUT", "SimulatorComponent", "StepHook"]

StepHook = Callable[[float], None]
"""Called after every simulator step with the cycle time ``now`` [s]."""

MAX_TIMESTEP_S = 0.001
"""Largest physics timestep [s]; the automatic timestep divides the period into such steps."""
WARN_INTERVAL_S = 1.0
_REST = (0.0, 0.0, 0.0)
VEHICLE_LAYOUT = PortLayout.of(
    "vehicle_out",
    "out",
    (("vehicle_x", "mm"), ("vehicle_y", "mm"), ("vehicle_theta", "deg")),
    doc="the simulated vehicle pose in the odometry frame",
)
"""The layout of ``vehicle_out``."""


def _mode(value: Any) -> str:
    if value not in ("high_gain", "dynamic"):
        raise ValueError(f"expected 'high_gain' or 'dynamic', got {value!r}")
    return str(value)


def _positive(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise ValueError(f"expected a positive number of seconds, got {value!r}")
    return float(value)


def _non_negative(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0:
        raise ValueError(f"expected 0 (automatic) or a positive number of seconds, got {value!r}")
    return float(value)


def _floats(n: int | None, what: str) -> Callable[[Any], tuple[float, ...]]:
    def convert(value: Any) -> tuple[float, ...]:
        if not isinstance(value, list | tuple):
            raise ValueError(f"expected a list of {what}, got {type(value).__name__}")
        if n is not None and len(value) not in (0, n):
            raise ValueError(f"expected {n} {what} (or an empty list), got {len(value)}")
        out = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"expected finite numbers, got {v!r}")
            out.append(float(v))
        return tuple(out)

    return convert


@register_component(ComponentType.SIMULATOR)
class SimulatorComponent(Component):
    """The MuJoCo simulator as a component (see the module documentation).

    Attributes:
        engine: the :class:`redundancy.sim.Simulator` (created by ``on_initialize``).
        vehicle_pose: the vehicle (x [m], y [m], θ [rad]) set on the engine at the last step.
        rejected_cycles: cycles whose ``q_ref_in`` (or ``dq``/``ddq``) was not applied.
        staleness: cycles held because ``q_ref_in`` was stale (``staleness.cycles``) and how
            many times it went stale (``staleness.episodes``).
    """

    robot = Parameter(str, DEFAULT_ROBOT, "robot description: a shipped name or a robot file")
    mode = Parameter(str, "high_gain", "'high_gain' (imposed joints) or 'dynamic'", convert=_mode)
    period_s = Parameter(float, 0.01, "step per cycle [s]", convert=_positive)
    timestep_s = Parameter(
        float,
        0.0,
        "physics timestep [s]; 0: the period split into ≤ 1 ms steps",
        convert=_non_negative,
    )
    initial_q = Parameter(
        tuple,
        (),
        "initial real joints [rad], one per real slot of the robot; empty: all zero",
        convert=_floats(None, "joint values"),
    )
    initial_vehicle_pose = Parameter(
        tuple,
        (0.0, 0.0, 0.0),
        "initial vehicle x [m], y [m], θ [rad] (odometry)",
        convert=_floats(3, "pose values"),
    )
    max_age_s = max_age_parameter("a q_ref_in older than this is stale: hold")

    q_ref_in = in_port(TimedDoubleSeq)
    dq_ref_in = in_port(TimedDoubleSeq)
    ddq_ref_in = in_port(TimedDoubleSeq)
    q_cur_out = out_port(TimedDoubleSeq)
    vehicle_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._loaded: dict[str, RobotDescription] = {}
        self._loaded_for = ""
        self._use(self.robot)
        self._engine: Simulator | None = None
        self._hooks: list[StepHook] = []
        self._velocity = self._acceleration = _REST
        self.vehicle_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.rejected_cycles = 0
        self.staleness = StaleWatch((self.q_ref_in,), self.logger, "holding the last reference")
        self._last_warning = -math.inf

    def _load(self, spec: str) -> RobotDescription:
        if spec not in self._loaded:
            self._loaded[spec] = load_robot(spec)
        return self._loaded[spec]

    def _use(self, spec: str) -> None:
        """Take the robot ``spec`` (a shipped name or a file): its layouts, drive, wheels."""
        robot = self._load(spec)
        self.description: RobotDescription = robot
        """The robot's description (the ``robot`` parameter's)."""
        self._loaded_for = spec
        self._layouts: dict[str, PortLayout] = dict(
            port_catalog(robot).ports(ComponentType.SIMULATOR)
        )
        guard_in_ports(self, self._layouts)
        self.drive = drive_of(robot)
        wheels = self.drive.wheels if self.drive is not None else ()
        self._wheels = np.array([self._real_slot_of(w.joint) for w in wheels], dtype=np.intp)
        self._q_hold = np.zeros(robot.n_real)
        self._wheel_ref = np.zeros(len(self._wheels))

    def _real_slot_of(self, joint: str) -> int:
        for slot in self.description.real_slots:
            if joint in slot.joints:
                return slot.index
        raise ValueError(f"wheel joint {joint!r} is in no real slot of {self.description.name}")

    # ------------------------------------------------------------------ public helpers
    @property
    def engine(self) -> Simulator:
        """The MuJoCo engine (after ``on_initialize``)."""
        if self._engine is None:
            raise RuntimeError(f"component {self.name!r} is not initialized: no engine yet")
        return self._engine

    def set_initial_state(
        self, q_real: npt.ArrayLike, vehicle_pose: tuple[float, float, float]
    ) -> None:
        """Set the configuration ``on_activated`` teleports to.

        Args:
            q_real: the real-model joint values [rad, m] (the description's ``real_slots``
                order; SmartPal5: waist lower/upper, arms, wheels, gripper, neck).
            vehicle_pose: (x [m], y [m], θ [rad]) in the odometry frame (a base with a drive;
                without one the base is in ``q_real``).
        """
        self.configure(
            {
                "initial_q": [float(v) for v in np.asarray(q_real, dtype=float).reshape(-1)],
                "initial_vehicle_pose": [float(v) for v in vehicle_pose],
            }
        )

    def add_step_hook(self, hook: StepHook) -> None:
        """Run ``hook(now)`` after every step (e.g. to render a video frame)."""
        self._hooks.append(hook)

    def remove_step_hook(self, hook: StepHook) -> None:
        """Stop running ``hook``."""
        self._hooks.remove(hook)

    def configure(self, values: Mapping[str, object]) -> None:
        """As :meth:`Component.configure`; ``initial_q`` must have one value per real slot of
        the robot (the one given with it, else the current one); a new ``robot`` is loaded now
        (a bad robot file is a :class:`ParameterError`)."""
        spec = values.get("robot", self.robot)
        try:
            robot = self._load(str(spec))
        except ValueError as error:  # RobotFileError: file, line, key
            raise ParameterError(f"{self.name}: robot: {error}") from None
        q = values.get("initial_q")
        if isinstance(q, list | tuple) and len(q) not in (0, robot.n_real):
            raise ParameterError(
                f"{self.name}: initial_q: expected {robot.n_real} joint values of "
                f"{robot.name} (or an empty list), got {len(q)}"
            )
        super().configure(values)
        if self.robot != self._loaded_for:
            self._use(self.robot)
            self._engine = None

    # ------------------------------------------------------------------ lifecycle
    def _timestep(self) -> float:
        if self.timestep_s > 0:
            return self.timestep_s
        return self.period_s / math.ceil(self.period_s / MAX_TIMESTEP_S - 1e-9)

    def on_initialize(self) -> None:
        self._engine = Simulator(
            self.description, timestep=self._timestep(), mode=cast(Mode, self.mode)
        )

    def on_activated(self) -> None:
        engine = self.engine
        wanted = self._timestep()
        if engine.mode != self.mode or not math.isclose(engine.timestep, wanted):
            mode = cast(Mode, self.mode)
            self._engine = engine = Simulator(self.description, timestep=wanted, mode=mode)
        q0 = np.array(self.initial_q, dtype=float) if self.initial_q else np.zeros(engine.n_real)
        x, y, theta = self.initial_vehicle_pose
        engine.reset(q=q0, vehicle_pose=(x, y, theta))
        self._q_hold = engine.q_cur()
        self._wheel_ref = self._q_hold[self._wheels].copy()
        self._velocity = self._acceleration = _REST
        self.vehicle_pose = (x, y, theta) if self.drive is not None else engine.vehicle_pose()
        self._last_warning = -math.inf
        self.staleness.reset()

    def on_execute(self, now: float) -> None:
        engine = self.engine
        q_ref, dq_ref, ddq_ref = self._reference(now)
        if self.drive is not None:
            self._move_vehicle(q_ref, self.drive)
        engine.step(q_ref, dq_ref, ddq_ref, self.period_s)
        if self.drive is None:  # the base (if any) is a real joint: as simulated
            self.vehicle_pose = engine.vehicle_pose()
        self.q_cur_out.write(TimedDoubleSeq(now, engine.q_cur()), now)
        x, y, theta = self.vehicle_pose
        vehicle = (float(x * 1e3), float(y * 1e3), math.degrees(theta))  # Python floats
        self.vehicle_out.write(TimedDoubleSeq.of_floats(now, vehicle), now)
        for hook in self._hooks:
            hook(now)

    # ------------------------------------------------------------------ one cycle
    def _reference(self, now: float) -> tuple[FloatArray, FloatArray | None, FloatArray | None]:
        """The reference of this step: the newest valid ``q_ref_in`` (else the held one), and
        ``dq``/``ddq`` if they arrived this cycle; the held one while it is stale."""
        if self.staleness.stale(now, self.max_age_s):
            return self._q_hold, None, None
        if not self.q_ref_in.is_new():
            return self._q_hold, None, None
        q = self._checked(self.q_ref_in, now)
        if q is None:
            return self._q_hold, None, None
        self._q_hold = q
        dq = self._checked(self.dq_ref_in, now) if self.dq_ref_in.is_new() else None
        if self._engine is not None and self._engine.mode == "high_gain":
            return q, dq, None  # accelerations have no effect on imposed joints
        ddq = self._checked(self.ddq_ref_in, now) if self.ddq_ref_in.is_new() else None
        return q, dq, ddq

    def _checked(self, port: InPort[TimedDoubleSeq], now: float) -> FloatArray | None:
        """The newest value of ``port`` as an array, or ``None`` (and a warning) if it is not
        one finite number per real slot."""
        sample = port.read()
        if sample is None:
            return None
        data = getattr(sample.value, "data", sample.value)
        try:  # the fast path: a sum of finite numbers is finite (an overflow takes the slow one)
            if len(data) == self.description.n_real and math.isfinite(sum(data)):
                return np.array(data, dtype=float)
        except TypeError:
            pass
        problem = validate(self._layouts[port.name], sample.value)
        self._reject(str(problem) if problem is not None else f"{port.name}: bad value", now)
        return None

    def _move_vehicle(self, q_ref: FloatArray, drive: OmniDrive) -> None:
        """Integrate the commanded wheel increments [rad] into the vehicle pose (odometry)."""
        wheels = q_ref[self._wheels]
        increments = wheels - self._wheel_ref
        if not increments.any() and self._velocity == _REST and self._acceleration == _REST:
            return  # at rest and staying there: the engine has this pose already
        self._wheel_ref = wheels
        x0, y0, t0 = self.vehicle_pose
        x, y, theta = drive.step_pose(float(x0), float(y0), float(t0), increments)
        rate = 1.0 / self.period_s
        vx, vy, w = (x - x0) * rate, (y - y0) * rate, (theta - t0) * rate
        ux, uy, uw = self._velocity
        velocity, acceleration = (vx, vy, w), ((vx - ux) * rate, (vy - uy) * rate, (w - uw) * rate)
        self.vehicle_pose, self._velocity, self._acceleration = (
            (x, y, theta),
            velocity,
            acceleration,
        )
        self.engine.set_vehicle_pose(x, y, theta, velocity=velocity, acceleration=acceleration)

    def _reject(self, reason: str, now: float) -> None:
        self.rejected_cycles += 1
        if now - self._last_warning >= WARN_INTERVAL_S:
            self.logger.warning(
                "t=%.3f s: reference not applied, holding the last one: %s", now, reason
            )
            self._last_warning = now
