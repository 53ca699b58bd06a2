"""In-process sessions: the sample system (as ``redundancy run`` builds it) and the core alone.

**The sample system** (:class:`SampleSystemSession`). The system is built by the functions of
:mod:`redundancy.apps.session` (system file, scenario, period and initial configuration exactly as
``redundancy run``), then one component is added: :class:`OperatorComponent` ("Viewer"), spliced
into the two target connections of spec §5.3 and bound to ``toRedundancy``::

    TrajectoryCalculation.xyzR_ref_out  → Viewer.xyzR_traj_in
    TrajectoryCalculation.redun_ref_out → Viewer.redun_traj_in
    Viewer.xyzR_ref_out   → RedundancySolutionCore.xyzR_in
    Viewer.redun_ref_out  → RedundancySolutionCore.redun_ref_in
    Viewer.toRedundancy   → RedundancySolutionCore.toRedundancy   (the panel's service calls)

It runs between the trajectory module and the core in the execution order, so it adds no delay.
Without an operator it passes the trajectory's values through unchanged. While the operator
teleoperates (hand gizmos → ``xyzR_in``) or overrides the redundant axes (sliders →
``redun_ref_in``) it writes the operator's values instead, and the *scenario is held*: the
Planner and the TrajectoryCalculation are not stepped, their clock stands still, so the
scenario neither issues service calls nor runs on underneath the operator. When the operator
lets go, the scenario resumes where it stood and the targets blend back from the operator's to
the trajectory's in :data:`~.session.HANDBACK_S` (quintic time law): no jump on ``xyzR_in``.

The system is stepped in real time by a :class:`~.session.RealTimeStepper`. *Pause* stops
every component (simulated time stands still); *restart* builds the system anew.

**The core alone** (:class:`CoreOnlySession`, ``--core-only``): the closed loop of the
high-gain sample system without its components (``q_ref_out`` is the next ``q_cur_in``, like
``examples/_common.py``), from the comfortable pose of ``redundancy demo``. The "scenario" is
a slow built-in motion of both hands (forward and up and back, 8 s period); the operator's
overrides work as above.
"""

from __future__ import annotations

import abc
import logging
import math
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.core import RedundancySolutionCore
from redundancy.core.types import ReturnCode, ReturnID
from redundancy.model import RobotDescription
from redundancy.model.ports import PortLayout, poses_from_port, poses_to_port
from redundancy.rtc import (
    Component,
    ComponentState,
    InPort,
    OutPort,
    RequiredService,
    System,
    TimedDoubleSeq,
    connect,
    connect_service,
    disconnect,
    in_port,
    out_port,
)

from .session import (
    HANDBACK_S,
    HISTORY_S,
    OPERATIONS,
    CoreState,
    History,
    RealTimeStepper,
    Snapshot,
    TargetOverride,
    ViewerSession,
    blend_hand_poses,
    hand_errors,
)

__all__ = ["CoreOnlySession", "OperatorComponent", "SampleSystemSession"]

logger = logging.getLogger("redundancy.viewer")

CORE = ComponentType.CORE
OPERATOR = "Viewer"
"""Name of the :class:`OperatorComponent` in the system."""
MOTION_PERIOD_S = 8.0
"""Period of the built-in hand motion of the core-only session [s]."""
MOTION_MM = (60.0, 0.0, 40.0)
"""Its amplitudes (forward, left, up) [mm]."""


def _linear(a: FloatArray, b: FloatArray, s: float) -> FloatArray:
    return a + s * (b - a)


def _array(value: Any) -> FloatArray | None:
    """The values of a sample / TimedDoubleSeq / sequence as an array (None stays None)."""
    if value is None:
        return None
    data = getattr(value, "data", value)
    return np.array(data, dtype=np.float64)


def _failure(operation: str, error: Exception) -> ReturnID:
    return ReturnID(-1, f"{operation} failed: {type(error).__name__}: {error}")


def _check_operation(operation: str) -> ReturnID | None:
    if operation not in OPERATIONS:
        return ReturnID(
            ReturnCode.BAD_ARGUMENT,
            f"unknown operation {operation!r}; expected one of {', '.join(OPERATIONS)}",
        )
    return None


def _reply(operation: str, reply: object) -> ReturnID:
    if isinstance(reply, ReturnID):
        return reply
    return ReturnID(-1, f"{operation}: unexpected reply {reply!r} (expected a ReturnID)")


def _core_state(core: RedundancySolutionCore) -> CoreState:
    o = core.original_frame
    return CoreState(
        int(core.mode),
        int(core.type),
        core.hold_other_arm,
        core.selection,
        core.limits_by_axis,
        (o.x, o.y, o.theta),
    )


class _Overrides:
    """The operator's two overrides (hands, redundant axes) over their port layouts."""

    def __init__(self, robot: RobotDescription, handback_s: float = HANDBACK_S) -> None:
        ports = port_catalog(robot).ports(CORE)
        self.xyzr: PortLayout = ports["xyzR_in"]
        self.redun: PortLayout = ports["redun_ref_in"]
        xyzr = self.xyzr

        def hands_blend(a: FloatArray, b: FloatArray, s: float) -> FloatArray:
            return blend_hand_poses(xyzr, a, b, s)

        self.hands = TargetOverride(hands_blend, handback_s)
        self.axes = TargetOverride(_linear, handback_s)

    @property
    def active(self) -> bool:
        """The operator holds the hands or the redundant axes."""
        return self.hands.active or self.axes.active

    def set_hand(self, arm: int, pose: FloatArray, current: FloatArray | None) -> None:
        """Set ``arm``'s target (4×4 in O, metres); starts teleoperation from ``current``."""
        hands = self.hands
        if not hands.active:
            hands.start(current)
        base = hands.value if hands.value is not None else current
        if base is None:
            return  # nothing known about the other hand yet
        poses = poses_from_port(self.xyzr, base)
        poses[arm] = np.asarray(pose, dtype=np.float64)
        hands.set(poses_to_port(self.xyzr, poses))

    def set_axes(self, values: FloatArray, current: FloatArray | None) -> None:
        axes = self.axes
        if not axes.active:
            axes.start(current)
        values = np.asarray(values, dtype=np.float64)
        if values.shape == (len(self.redun),):
            axes.set(values)


class OperatorComponent(Component):
    """The operator's component (see the module documentation): a pass-through of the
    trajectory's targets that the operator can override, and the panel's consumer of
    ``toRedundancy``.

    Ports: in ``xyzR_traj_in`` (24), ``redun_traj_in`` (8); out ``xyzR_ref_out`` (24) → the
    core's ``xyzR_in``, ``redun_ref_out`` (8) → ``redun_ref_in``; required service
    ``toRedundancy`` (``RedundancyConfig``)."""

    xyzR_traj_in = in_port(TimedDoubleSeq)
    redun_traj_in = in_port(TimedDoubleSeq)
    xyzR_ref_out = out_port(TimedDoubleSeq)
    redun_ref_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str, robot: RobotDescription) -> None:
        super().__init__(name)
        self.overrides = _Overrides(robot)
        self.to_redundancy: RequiredService[Any] = self.add_required_service(
            "toRedundancy", "RedundancyConfig"
        )

    def on_execute(self, now: float) -> None:
        o = self.overrides
        hands = o.hands.output(_newest(self.xyzR_traj_in), now)
        if hands is not None:
            self.xyzR_ref_out.write(TimedDoubleSeq(now, hands), now)
        axes = o.axes.output(_newest(self.redun_traj_in), now)
        if axes is not None:
            self.redun_ref_out.write(TimedDoubleSeq(now, axes), now)


def _newest(port: InPort[Any]) -> FloatArray | None:
    sample = port.read()
    return None if sample is None else _array(sample.value)


def _splice(
    system: System, target: InPort[Any], mux_in: InPort[Any], mux_out: OutPort[Any]
) -> None:
    """Route what feeds ``target`` into ``mux_in`` instead, and ``mux_out`` into ``target``."""
    connector = target.connector
    if connector is not None:
        source = connector.source
        others = [t for t in connector.targets if t is not target]
        policy = getattr(connector, "policy", None)
        disconnect(connector)
        if connector in system.connectors:
            system.connectors.remove(connector)
        system.connectors.append(connect(source, [*others, mux_in], policy, system.transport))
    system.connectors.append(connect(mux_out, target, None, system.transport))


@dataclass
class _Built:
    """One build of the sample system."""

    system: System
    context: Any
    core: Any  # RedundancySolutionCoreComponent
    planner: Any
    simulator: Any
    operator: OperatorComponent
    scenario_ids: frozenset[int]
    scenario_name: str
    lag_s: float = 0.0  # how far the scenario's clock is behind the system's


class _SteppedSession(ViewerSession):
    """A live in-process session stepped by a :class:`~.session.RealTimeStepper`: subclasses
    set ``_lock``, ``_stepper`` and ``_playing_at_start`` and implement ``_step``."""

    _lock: threading.RLock
    _stepper: RealTimeStepper
    _playing_at_start: bool
    _history: History

    @abc.abstractmethod
    def _step(self) -> None:
        """One step (called with ``_lock`` held)."""

    def step(self, n: int = 1) -> None:
        """Run ``n`` steps now (tests and scripts; safe while the background thread runs)."""
        for _ in range(n):
            with self._lock:
                self._step()

    def start(self) -> None:
        self._stepper.start(self._playing_at_start)

    def close(self) -> None:
        self._stepper.stop()

    def play(self) -> None:
        self._stepper.play()

    def pause(self) -> None:
        self._stepper.pause()

    def history(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        with self._lock:
            return self._history.arrays()

    @abc.abstractmethod
    def _call_core(self, operation: str, *args: object) -> Any:
        """Call ``operation`` on the core (with ``_lock`` held); may raise."""

    def call(self, operation: str, *args: object) -> ReturnID:
        bad = _check_operation(operation)
        if bad is not None:
            return bad
        with self._lock:
            try:
                reply = self._call_core(operation, *args)
            except Exception as error:
                return _failure(operation, error)
        return _reply(operation, reply)


class SampleSystemSession(_SteppedSession):
    """The sample system of ``redundancy run``, in this process, stepped in real time.

    Args:
        scenario: a bundled scenario name or a scenario file.
        period_s: control period [s] (None: the system file's).
        playing: start playing (else paused).
        system_file: the system file (None: the bundled ``sample_system.yaml``).

    Raises ``ScenarioError`` / ``SystemFileError`` for a bad scenario or system file."""

    kind = "inproc"

    def __init__(
        self,
        scenario: str = "default",
        period_s: float | None = None,
        playing: bool = True,
        system_file: str | None = None,
        robot: str | None = None,
    ) -> None:
        from redundancy.apps import session as run_session
        from redundancy.apps.session import prepare
        from redundancy.model import DEFAULT_ROBOT, load_robot
        from redundancy.rtc import read_system_file

        self._scenario = scenario
        self._period_override = period_s
        self._system_file = system_file
        self._robot_spec = prepare.robot_spec(robot) if robot is not None else None
        self._playing_at_start = playing
        path = Path(system_file) if system_file is not None else run_session.SYSTEM_FILE
        given = {"robot": self._robot_spec} if self._robot_spec is not None else None
        self._description = read_system_file(path, given)
        self.robot = load_robot(str(self._description.parameters.get("robot", DEFAULT_ROBOT)))
        self._layout_xyzr = port_catalog(self.robot).layout(CORE, "xyzR_in")
        self._lock = threading.RLock()
        self._built = self._build()
        self.period_s = float(self._built.context.period_s)
        self.title = f"{self.robot.name} sample system · {self._built.scenario_name}"
        self._history = History(max(2, round(HISTORY_S / self.period_s)))
        self._stepper = RealTimeStepper(self._step, self.period_s, self._lock, "viewer-system")

    # ------------------------------------------------------------------ building
    def _build(self) -> _Built:
        import redundancy.components  # noqa: F401  (registers the component types)
        from redundancy.apps import session as run_session
        from redundancy.apps.session import prepare
        from redundancy.apps.session.inprocess import InProcessSession
        from redundancy.components.planner import Planner
        from redundancy.components.scenario import load_scenario, scenario_path
        from redundancy.components.trajectory import TrajectoryCalculation

        options = run_session.RunOptions(
            scenario=self._scenario,
            out=None,
            period_s=self._period_override,
            video=False,
            log=False,
            plots=False,
            progress=False,
            system_file=(
                Path(self._system_file)
                if self._system_file is not None
                else run_session.SYSTEM_FILE
            ),
            robot=self._robot_spec,
        )
        scenario = load_scenario(options.scenario, self.robot)
        generated = scenario.file.startswith("<")  # a scenario generated for the robot
        path = Path(options.scenario) if generated else scenario_path(options.scenario)
        description = prepare.with_overrides(self._description, options, path)
        built = InProcessSession(options, scenario, description, logger.info)
        system: System = built.system
        core = built.core
        operator = OperatorComponent(OPERATOR, self.robot)
        system.add(operator)
        _splice(system, core.xyzR_in, operator.xyzR_traj_in, operator.xyzR_ref_out)
        _splice(system, core.redun_ref_in, operator.redun_traj_in, operator.redun_ref_out)
        connect_service(operator.to_redundancy, core.toRedundancy, system.transport)
        order = [c.name for c in system.components if c is not operator]
        order.insert(order.index(core.name), operator.name)
        system.set_order(order)
        operator.initialize()
        context = system.stepped(built.period_s)
        context.activate()
        scenario_ids = frozenset(
            id(c) for c in system.components if isinstance(c, Planner | TrajectoryCalculation)
        )
        return _Built(
            system, context, core, built.planner, built.simulator, operator, scenario_ids,
            scenario.name,
        )  # fmt: skip

    # ------------------------------------------------------------------ stepping
    def _step(self) -> None:
        """One step of every component (the scenario's held while the operator overrides)."""
        b = self._built
        ctx = b.context
        now = ctx.time_of_step(ctx.steps)
        ctx.clock.now = now
        hold = b.operator.overrides.active
        if hold:
            b.lag_s += ctx.period_s
        for component in ctx.components:
            if id(component) in b.scenario_ids:
                if not hold:
                    component.execute(now - b.lag_s)
            else:
                component.execute(now)
        ctx.steps += 1
        ctx.clock.now = ctx.time_of_step(ctx.steps)
        core = b.core
        x_in = core.xyzR_in.latest
        x_out = core.xyzR_out.last
        self._history.append(
            now,
            hand_errors(
                self._layout_xyzr,
                _array(x_in.value) if x_in is not None else None,
                _array(x_out.value) if x_out is not None else None,
            ),
        )

    def close(self) -> None:
        super().close()
        with self._lock:
            self._deactivate(self._built)

    @staticmethod
    def _deactivate(built: _Built) -> None:
        try:
            built.context.deactivate()
        except Exception:  # a component failing on the way out must not stop the viewer
            logger.exception("viewer: deactivating the system failed")

    def restart(self) -> None:
        with self._lock:
            old = self._built
            self._built = self._build()
            self._history.clear()
            self._deactivate(old)

    # ------------------------------------------------------------------ reading
    @property
    def core(self) -> RedundancySolutionCore:
        """The core of the running system (the ``toRedundancy`` implementation)."""
        engine: RedundancySolutionCore = self._built.core.core
        return engine

    @property
    def system(self) -> System:
        return self._built.system

    def snapshot(self) -> Snapshot:
        with self._lock:
            b = self._built
            core = b.core
            planner = b.planner
            last = core.last_output
            phase = planner.phase
            problems = [
                f"{c.name}: {c.last_error.message if c.last_error else 'in ERROR'}"
                for c in b.system.components
                if c.state is ComponentState.ERROR
            ]
            if self._stepper.failure:
                problems.append(f"viewer: {self._stepper.failure}")
            o = b.operator.overrides
            q_cur = core.q_cur_in.latest
            x_in = core.xyzR_in.latest
            r_ref = core.redun_ref_in.latest
            q_real = b.simulator.q_cur_out.last
            return Snapshot(
                time_s=float(b.context.now),
                q_cur=None if q_cur is None else _array(q_cur.value),
                q_real=None if q_real is None else _array(q_real.value),
                q_ref=None if core.q_ref_out.last is None else _array(core.q_ref_out.last.value),
                xyzR_in=None if x_in is None else _array(x_in.value),
                xyzR_out=None if core.xyzR_out.last is None else _array(core.xyzR_out.last.value),
                redun_ref=None if r_ref is None else _array(r_ref.value),
                redun_cur=(
                    None if core.redun_cur_out.last is None
                    else _array(core.redun_cur_out.last.value)
                ),
                status=None if core.status_out.last is None else _array(core.status_out.last.value),
                frame_O=_core_state(core.core).original_frame,
                core=_core_state(core.core),
                playing=self._stepper.playing,
                phase=("start-up" if phase is None else phase.name)
                + (" · finished" if planner.finished else ""),
                scenario_s=planner.scenario_time_s,
                finished=bool(planner.finished),
                teleoperating=o.hands.active,
                redundant_override=o.axes.active,
                rejected=None if last is None else last.error,
                problems=tuple(problems),
            )  # fmt: skip

    # ------------------------------------------------------------------ commanding
    def _call_core(self, operation: str, *args: object) -> Any:
        return self._built.operator.to_redundancy.call(operation, *args)

    def _current(self, target_in: InPort[Any], current_out: OutPort[Any]) -> FloatArray | None:
        """The core's latest input on ``target_in``, else its last output on ``current_out``."""
        sample = target_in.latest
        if sample is not None:
            return _array(sample.value)
        return None if current_out.last is None else _array(current_out.last.value)

    def _current_targets(self) -> FloatArray | None:
        core = self._built.core
        return self._current(core.xyzR_in, core.xyzR_out)

    def _current_axes(self) -> FloatArray | None:
        core = self._built.core
        return self._current(core.redun_ref_in, core.redun_cur_out)

    def set_teleoperation(self, enabled: bool) -> None:
        with self._lock:  # under the lock: a restart rebuilds the system
            now = float(self._built.context.now)
            self._built.operator.overrides.hands.switch(enabled, self._current_targets(), now)

    def set_hand_target(self, arm: int, pose_in_O: FloatArray) -> None:
        with self._lock:
            self._built.operator.overrides.set_hand(arm, pose_in_O, self._current_targets())

    def set_redundant_override(self, enabled: bool) -> None:
        with self._lock:
            now = float(self._built.context.now)
            self._built.operator.overrides.axes.switch(enabled, self._current_axes(), now)

    def set_redundant_targets(self, values: FloatArray) -> None:
        with self._lock:
            self._built.operator.overrides.set_axes(values, self._current_axes())


class CoreOnlySession(_SteppedSession):
    """The core alone in the closed loop ``q_ref_out`` → ``q_cur_in`` (module documentation).

    Args:
        period_s: control period [s].
        playing: start playing (else paused).
        implementation: the core's ("compiled" or "reference").
        robot: the robot (default: the default robot, SmartPal5)."""

    kind = "core-only"

    def __init__(
        self,
        period_s: float = 0.01,
        playing: bool = True,
        implementation: str = "compiled",
        robot: RobotDescription | None = None,
    ) -> None:
        from redundancy.model import load_robot

        self.robot = robot if robot is not None else load_robot()
        self.period_s = float(period_s)
        self.title = f"{self.robot.name} · core only (closed loop, built-in motion)"
        self._implementation = implementation
        self._playing_at_start = playing
        ports = port_catalog(self.robot).ports(CORE)
        self._layout_xyzr = ports["xyzR_in"]
        self._lock = threading.RLock()
        self._history = History(max(2, round(HISTORY_S / self.period_s)))
        self._build()
        self._stepper = RealTimeStepper(self._step, self.period_s, self._lock, "viewer-core")

    def _build(self) -> None:
        self.core = RedundancySolutionCore(self.period_s, self.robot, None, self._implementation)
        self._q = self.robot.home_port()  # the robot file's home, port units
        placeholder = np.zeros(len(self._layout_xyzr))
        for rows in self._layout_xyzr.rotation_index:
            placeholder[rows] = np.eye(3).reshape(9)
        first = self.core.execute(self._q, placeholder)
        if first.xyzR_out is None or first.redun_cur_out is None:
            raise RuntimeError(f"the core rejected the start pose: {first.error}")
        self._x0 = np.array(first.xyzR_out)
        self._r0 = np.array(first.redun_cur_out)
        self._overrides = _Overrides(self.robot)
        self._t = 0.0
        self._scenario_t = 0.0
        self._q_cur = self._q.copy()
        self._x_in: FloatArray | None = self._x0.copy()
        self._r_in: FloatArray | None = self._r0.copy()
        self._last = self.core.execute(self._q, self._x0, self._r0)
        self._history.clear()

    def _motion(self, t: float) -> FloatArray:
        """The built-in targets at scenario time ``t``: both hands forward and up and back."""
        w = 2.0 * math.pi / MOTION_PERIOD_S
        dx = MOTION_MM[0] * (1.0 - math.cos(w * t)) / 2.0
        dz = MOTION_MM[2] * (1.0 - math.cos(2.0 * w * t)) / 2.0
        x = self._x0.copy()
        for pos in self._layout_xyzr.position_index:
            x[pos] += (dx, 0.0, dz)
        return x

    def _step(self) -> None:
        now = self._t
        o = self._overrides
        if not o.active:
            self._scenario_t += self.period_s
        x_in = o.hands.output(self._motion(self._scenario_t), now)
        r_in = o.axes.output(self._r0, now)
        self._q_cur = self._q.copy()
        out = self.core.execute(self._q, x_in, r_in)
        self._x_in, self._r_in, self._last = x_in, r_in, out
        if out.q_ref_out is not None:
            self._q = np.array(out.q_ref_out)
        self._history.append(now, hand_errors(self._layout_xyzr, x_in, out.xyzR_out))
        self._t += self.period_s

    def restart(self) -> None:
        with self._lock:
            self._build()

    def snapshot(self) -> Snapshot:
        with self._lock:
            out = self._last
            o = self._overrides
            state = _core_state(self.core)
            problems = (f"viewer: {self._stepper.failure}",) if self._stepper.failure else ()
            return Snapshot(
                time_s=self._t,
                q_cur=self._q_cur.copy(),
                q_ref=None if out.q_ref_out is None else np.array(out.q_ref_out),
                xyzR_in=None if self._x_in is None else self._x_in.copy(),
                xyzR_out=None if out.xyzR_out is None else np.array(out.xyzR_out),
                redun_ref=None if self._r_in is None else self._r_in.copy(),
                redun_cur=None if out.redun_cur_out is None else np.array(out.redun_cur_out),
                status=np.array(out.status_out),
                frame_O=state.original_frame,
                core=state,
                playing=self._stepper.playing,
                phase="built-in motion" + (" · held" if o.active else ""),
                scenario_s=self._scenario_t,
                teleoperating=o.hands.active,
                redundant_override=o.axes.active,
                rejected=out.error,
                problems=problems,
            )

    def _call_core(self, operation: str, *args: object) -> Any:
        return getattr(self.core, operation)(*args)

    def set_teleoperation(self, enabled: bool) -> None:
        with self._lock:
            self._overrides.hands.switch(enabled, self._x_in, self._t)

    def set_hand_target(self, arm: int, pose_in_O: FloatArray) -> None:
        with self._lock:
            self._overrides.set_hand(arm, pose_in_O, self._x_in)

    def set_redundant_override(self, enabled: bool) -> None:
        with self._lock:
            self._overrides.axes.switch(enabled, self._r_in, self._t)

    def set_redundant_targets(self, values: FloatArray) -> None:
        with self._lock:
            self._overrides.set_axes(values, self._r_in)
