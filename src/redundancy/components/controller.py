"""``SmartPalController``: the real ↔ virtual model conversion of the sample system (spec §5).

Ports (layouts from :func:`~redundancy.components.ports.port_catalog`, component
``SmartPalController``; all ``TimedDoubleSeq``):

* in ``q_cur_in`` — the real model's current joints [rad; m for prismatic joints], from the
  simulator (the robot file's ``real_joints``; SmartPal5: waist lower, upper, right J1–J7,
  left J1–J7, ODV wheels J1–J4, gripper, neck J1–J2);
* in ``q_arm_ref_in`` — the virtual model's targets (``q_cur_in`` of the redundancy module:
  base x, y [mm], θ, torso, arms, passthrough joints [deg, mm]), from its ``q_ref_out``;
* out ``q_ref_out``, ``dq_ref_out``, ``ddq_ref_out`` — the real model's targets [rad], target
  velocities [rad/s] and accelerations [rad/s²], to the simulator;
* out ``q_cur_out`` — the virtual model's current joints (mm, deg), to the redundancy module.

The conversion (pure, in :mod:`.controller_model`, from the robot description): degrees ↔
radians; coupled axes from the description's coefficients (SmartPal5's waist: real lower =
−ry/3, upper = 4·ry/3; read back as the net pitch ry = lower + upper); the base: where the
robot file describes a drive (SmartPal5's four omni wheels) x, y, θ ↔ the wheel angles
(odometry integrated from the measured wheel-angle increments; targets turned into wheel-angle
targets, see :mod:`redundancy.kinematics.omni_drive`), without one the base's x, y, θ are real
slots, one to one; the passthrough joints one to one; the dummies (SmartPal5's waist rx, rz,
neck J3) read 0 and are ignored as targets. The virtual model has no gripper: the robot
file's gripper slot (if any) targets the ``gripper_deg`` parameter, approached at no more than
the joint's velocity limit once the first target has arrived. With a drive, the odometry frame
starts with the vehicle at ``initial_vehicle_pose`` (x [m], y [m], θ [rad]) at each activation.

Cycle (once a valid ``q_cur_in`` has arrived; before that nothing is written):

* a new, valid ``q_cur_in`` updates the odometry and ``q_cur_out``;
* before any valid ``q_arm_ref_in`` the controller holds still: ``q_ref_out`` is the first
  ``q_cur_in`` received (latched, so that a robot sagging under gravity is not followed);
* afterwards ``q_ref_out`` is the conversion of the newest valid ``q_arm_ref_in`` (the last one
  is kept while none is new);
* ``dq_ref_out`` and ``ddq_ref_out`` are backward differences of successive ``q_ref_out`` over
  ``period_s`` (or, when it is 0, over the time between cycles), zero on the first cycle;
* all four ports are written every cycle, stamped with the cycle's time.

Staleness (``max_age_s``; an input is stale once it has had a value and its newest one arrived
longer ago than that, see :mod:`.staleness`): while ``q_arm_ref_in`` is stale the controller
holds the current joints (the real joints measured when it went stale, latched) instead of the
last target; while ``q_cur_in`` is stale it stops writing ``q_cur_out`` (the measurement is no
longer current: its readers see it go stale in turn) and keeps commanding. Each episode is
logged once. In-process every input is renewed every cycle, so nothing changes there.

Robustness: an input that :func:`~redundancy.model.ports.validate` rejects (wrong length,
NaN/Inf) is ignored for that cycle with a logged warning; the component keeps its last values
and never writes NaN. The controller does not clamp targets to joint limits: that is the
redundancy module's guarantee (spec Part B), and clamping here could create jumps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.rtc import TimedDoubleSeq, in_port, out_port

from ..model import DEFAULT_ROBOT, RobotDescription, load_robot
from ..model.ports import PortLayout, from_si, to_si, validate
from ..rtc import Component, InPort, Parameter, register_component
from .controller_model import ControllerCore
from .input_guard import guard_in_ports
from .names import ComponentType
from .ports import port_catalog
from .staleness import StaleWatch, max_age_parameter

__all__ = ["SmartPalController"]


COMPONENT = ComponentType.CONTROLLER


def _pose(value: Any) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise ValueError(f"expected [x m, y m, θ rad], got {value!r}")
    pose = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, int | float) or not math.isfinite(item):
            raise ValueError(f"expected 3 finite numbers [x m, y m, θ rad], got {value!r}")
        pose.append(float(item))
    return (pose[0], pose[1], pose[2])


def _non_negative(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"expected a number of seconds, got {value!r}")
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"expected a finite number ≥ 0 of seconds, got {value!r}")
    return float(value)


@register_component(COMPONENT)
class SmartPalController(Component):
    """Real ↔ virtual model conversion with odometry (module documentation)."""

    robot = Parameter(str, DEFAULT_ROBOT, "robot description: a shipped name or a robot file")
    period_s = Parameter(
        float,
        0.0,
        "period of the finite differences, s; 0: the time between successive cycles",
        convert=_non_negative,
    )
    initial_vehicle_pose = Parameter(
        tuple,
        (0.0, 0.0, 0.0),
        "vehicle pose in the odometry frame at activation: [x m, y m, θ rad]",
        convert=_pose,
    )
    gripper_deg = Parameter(float, 0.0, "gripper target, deg (the virtual model has no gripper)")
    max_age_s = max_age_parameter("an input older than this is stale")

    q_cur_in = in_port(TimedDoubleSeq)
    q_arm_ref_in = in_port(TimedDoubleSeq)
    q_ref_out = out_port(TimedDoubleSeq)
    dq_ref_out = out_port(TimedDoubleSeq)
    ddq_ref_out = out_port(TimedDoubleSeq)
    q_cur_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.core: ControllerCore | None = None
        """The pure core (built at initialisation, rebuilt at each activation)."""
        self._q_cur_virtual: FloatArray | None = None
        self._q_cur_real: FloatArray | None = None
        self._last_time: float | None = None
        self._time_stalled = False  # the last cycle saw no time pass (logged once)
        self._last_output: tuple[FloatArray, FloatArray, FloatArray] | None = None
        self.target_staleness = StaleWatch(
            (self.q_arm_ref_in,), self.logger, "holding the current joints"
        )
        """``q_arm_ref_in``'s staleness (``cycles``, ``episodes``)."""
        self.measurement_staleness = StaleWatch(
            (self.q_cur_in,), self.logger, "not writing q_cur_out"
        )
        """``q_cur_in``'s staleness (``cycles``, ``episodes``)."""

    # ------------------------------------------------------------------ lifecycle
    def on_initialize(self) -> None:
        self.description: RobotDescription = load_robot(self.robot)
        ports = port_catalog(self.description).ports(COMPONENT)
        self._layout_q_cur_in: PortLayout = ports["q_cur_in"]
        self._layout_q_arm_ref_in: PortLayout = ports["q_arm_ref_in"]
        self._layout_q_cur_out: PortLayout = ports["q_cur_out"]
        guard_in_ports(self, ports)
        self.core = self._build_core()  # checks the parameters now

    def on_activated(self) -> None:
        self.core = self._build_core()
        self._q_cur_virtual = None
        self._q_cur_real = None
        self._last_time = None
        self._last_output = None
        self.target_staleness.reset()
        self.measurement_staleness.reset()

    def _build_core(self) -> ControllerCore:
        robot = self.description
        free_targets: dict[int, float] = {}
        index = robot.gripper_slot  # the real slot whose target is gripper_deg
        if index is not None:
            joints = [robot.joints[j] for j in robot.real_slots[index].joints]
            lower = max(j.lower for j in joints)
            upper = min(j.upper for j in joints)
            target = math.radians(self.gripper_deg)
            if not lower <= target <= upper:
                raise ValueError(
                    f"{self.name}: gripper_deg = {self.gripper_deg} is outside the gripper's "
                    f"range {math.degrees(lower):.3f}° … {math.degrees(upper):.3f}°"
                )
            free_targets[index] = target
        return ControllerCore(robot, self.initial_vehicle_pose, free_targets)

    # ---------------------------------------------------------------------- cycle
    def on_execute(self, now: float) -> None:
        core = self.core
        assert core is not None, "on_execute before on_initialize"
        if self.q_cur_in.is_new():
            measured = self._valid(self.q_cur_in, self._layout_q_cur_in)
            if measured is not None:
                self._q_cur_real = to_si(self._layout_q_cur_in, measured)
                self._q_cur_virtual = core.measure(self._q_cur_real)
        if not core.started or self._q_cur_virtual is None:
            return
        target: FloatArray | None = None
        holding = self.target_staleness.since is not None
        if self.target_staleness.stale(now, self.max_age_s):
            if not holding and self._q_cur_real is not None:
                core.target = self._q_cur_real.copy()  # hold the current joints
                core.commanded = True
        elif self.q_arm_ref_in.is_new():
            value = self._valid(self.q_arm_ref_in, self._layout_q_arm_ref_in)
            if value is not None:
                target = to_si(self._layout_q_arm_ref_in, value)
        output = self._command(core, target, now)
        q, dq, ddq = output
        self.q_ref_out.write(TimedDoubleSeq(now, q), now)
        self.dq_ref_out.write(TimedDoubleSeq(now, dq), now)
        self.ddq_ref_out.write(TimedDoubleSeq(now, ddq), now)
        if not self.measurement_staleness.stale(now, self.max_age_s):
            virtual = from_si(self._layout_q_cur_out, self._q_cur_virtual)
            self.q_cur_out.write(TimedDoubleSeq(now, virtual), now)

    def _command(
        self, core: ControllerCore, target: FloatArray | None, now: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """This cycle's real targets, rates and accelerations (the last ones if anything is
        not finite)."""
        dt: float | None = None
        if self._last_time is not None:
            dt = self.period_s if self.period_s > 0.0 else now - self._last_time
            if not dt > 0.0:
                if not self._time_stalled:  # once per episode (a doubled cycle, a burst)
                    self.logger.warning(
                        "%s: time did not advance (dt = %g s): zero rates until it does",
                        self.name,
                        dt,
                    )
                self._time_stalled = True
                dt = None
            else:
                self._time_stalled = False
        self._last_time = now
        output = core.command(target, dt)
        result = (output.q, output.dq, output.ddq)
        if np.isfinite(np.concatenate(result)).all():
            self._last_output = result
            return result
        self.logger.warning("%s: non-finite targets: the last ones are kept", self.name)
        if self._last_output is None:  # cannot happen with validated inputs; never write NaN
            hold = core.hold if core.hold is not None else np.zeros(core.map.n_real)
            zero = np.zeros_like(hold)
            self._last_output = (hold.copy(), zero, zero.copy())
        return self._last_output

    def _valid(self, port: InPort[TimedDoubleSeq], layout: PortLayout) -> TimedDoubleSeq | None:
        """The new sample of ``port`` if ``validate`` accepts it, else ``None`` (a warning)."""
        sample = port.read()
        if sample is None:
            return None
        rejection = validate(layout, sample.value)
        if rejection is not None:
            self.logger.warning("%s: input ignored this cycle: %s", self.name, rejection)
            return None
        return sample.value
