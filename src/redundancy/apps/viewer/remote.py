"""A session attached to a sample system running in other processes, over DDS (``--distributed``).

:class:`RemoteSystemSession` starts nothing: it joins the DDS namespace of a running
distributed system (``redundancy run --distributed``, :func:`redundancy.apps.distributed.launch`
or ``redundancy component`` processes started by hand) as an *observer* and a *service
client*, as the launching process of ``run --distributed`` does
(:mod:`redundancy.apps.session.distributed`). Its transport hosts one component of its own, the
operator ("Viewer"), which owns nothing but a consumer of ``toRedundancy``.

What it reads (the newest value of each topic; every sample of the core's ``state_out``):

* ``RedundancySolutionCore/state_out`` — time, mode, type, HOLD, O, ``status_out``, the
  targets ``xyzR_in`` / ``redun_ref_in``, the current control points ``xyzR_out`` /
  ``redun_cur_out``, ``q_ref_out``, a rejected cycle and stale inputs
  (:func:`~redundancy.components.core_component.state_layout`); the tracking plot;
* ``Simulator/q_cur_out`` and ``Simulator/vehicle_out`` — the robot as simulated, drawn: the
  real joints [rad] (wheels, grippers) and, through the controller's real → virtual map
  (:class:`~redundancy.components.controller_model.JointMap`) with the simulated vehicle pose
  (x, y [mm], θ [deg]), the virtual model;
* ``SmartPalController/q_cur_out`` — the core's ``q_cur_in``: drawn instead when no
  simulator publishes (a real robot);
* ``Planner/phase_out`` — the phase (named from SCENARIO when it is the one the system
  plays), the scenario time, finished;
* ``<component>/_state`` — components in ERROR, and processes that left (no writer any more).

The topics are found by the system file's connections (what feeds the core's ``q_cur_in``,
the controller's ``q_cur_in``), so a system file with other component names works as well.

What it commands: the five ``RedundancyConfig`` operations, through a
:class:`~redundancy.rtc.RequiredService` ``Viewer.toRedundancy`` connected over the
transport to ``RedundancySolutionCore.toRedundancy`` (as
:func:`redundancy.rtc.dds.build_node` connects the planner's). A call blocks the caller up
to the service time-out (``REDUNDANCY_DDS_TIMEOUT_S``, default 1 s) and never raises: a
missing core or a time-out is a :class:`~redundancy.core.types.ReturnID` with id −1.

What it does not do (:attr:`can_teleoperate`, :attr:`can_control_run` are False):

* *teleoperation and the redundant-axis sliders*: the core's ``xyzR_in`` and
  ``redun_ref_in`` read the trajectory module's topics. A second writer on those topics would
  interleave its samples with the trajectory's every cycle (the core keeps the newest of
  either), and nothing would hold the scenario meanwhile; overriding them properly needs an
  operator component spliced into the system file (as the in-process session does);
* *play, pause, restart*: each process runs on its own real-time execution context; the
  scenario belongs to the processes, not to the viewer.

The redundant-axis mask and limits are not on any topic; :attr:`Snapshot.core` shows the
model's defaults, changed by the scenario's calls (when SCENARIO is the one the system
plays: checked against the planner's count of calls) and by the viewer's own accepted calls.
A core that starts afresh (its call counter goes back; a restarted core with a saved service
state counts on) starts again from the defaults.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.core import service_forms
from redundancy.core.types import LimitValue, ReturnCode, ReturnID
from redundancy.model.ports import PortLayout
from redundancy.rtc import (
    ConnectorPolicy,
    InPort,
    LiveClock,
    ProvidedService,
    RequiredService,
    SystemDescription,
    connect_service,
)

from .session import HISTORY_S, OPERATIONS, CoreState, History, Snapshot, ViewerSession, hand_errors

__all__ = [
    "POLL_S",
    "RUN_NOTE",
    "STALE_AFTER_S",
    "TELEOPERATION_NOTE",
    "VIEWER",
    "RemoteError",
    "RemoteSystemSession",
    "Topics",
    "find_topics",
]

logger = logging.getLogger("redundancy.viewer")

VIEWER = "Viewer"
"""The name of the viewer's component on the transport (owner of its ``toRedundancy``)."""
INTERFACE = "RedundancyConfig"
POLL_S = 0.02
"""Longest wait of the polling thread for new samples [s]."""
STALE_AFTER_S = 1.0
"""A topic whose newest sample is older than this is reported as missing [s]."""
STATE_FIFO = 1024
"""``state_out`` samples kept between two polls (every cycle feeds the tracking plot)."""
LIVENESS_EVERY_S = 0.25
"""How often the components' ``_state`` writers are counted [s]."""

TELEOPERATION_NOTE = (
    "Distributed system: teleoperation and the redundant-axis sliders are off. The core's "
    "xyzR_in and redun_ref_in read the trajectory module's topics; a second writer would "
    "interleave with it every cycle (see docs/viewer.md)."
)
RUN_NOTE = (
    "Distributed system: play, pause and restart are off (each process runs in real time on "
    "its own; the scenario belongs to the processes)."
)


class RemoteError(Exception):
    """The viewer cannot join the distributed system (DDS unusable, bad options or system
    file)."""


@dataclass(frozen=True)
class Topics:
    """Which out-ports (``'Component.port'``) the session reads; None: not in the system."""

    core: str
    service: str
    """The core's provided ``RedundancyConfig`` port (``toRedundancy``)."""
    state: str
    virtual: str | None
    """What feeds the core's ``q_cur_in`` (the controller's ``q_cur_out``)."""
    real: str | None
    """What feeds the controller's ``q_cur_in`` (the simulator's ``q_cur_out``)."""
    vehicle: str | None
    phase: str | None
    components: tuple[str, ...]


def _names_by_type(description: SystemDescription) -> dict[str, str]:
    names: dict[str, str] = {}
    for spec in description.components:
        names.setdefault(spec.type_name, spec.name)
    return names


def _feeding(description: SystemDescription, target: str) -> str | None:
    """The out-port (``'C.port'``) that the file connects to the in-port ``target``."""
    for connection in description.data_connections:
        if any(str(ref) == target for ref in connection.targets):
            return str(connection.source)
    return None


def find_topics(description: SystemDescription) -> Topics:
    """The topics of the sample system's roles in ``description`` (module documentation).

    Raises :class:`RemoteError` when the file has no ``RedundancySolutionCore``."""
    names = _names_by_type(description)
    core = names.get(ComponentType.CORE)
    if core is None:
        raise RemoteError(
            f"system {description.name!r} ({description.file}) has no RedundancySolutionCore "
            "component: nothing to attach to"
        )
    service = "toRedundancy"
    for connection in description.service_connections:
        if connection.provider.component == core:
            service = connection.provider.port
            break
    virtual = _feeding(description, f"{core}.q_cur_in")
    controller = virtual.partition(".")[0] if virtual is not None else None
    real = _feeding(description, f"{controller}.q_cur_in") if controller is not None else None
    simulator = names.get(ComponentType.SIMULATOR)
    if real is None and simulator is not None:
        real = f"{simulator}.q_cur_out"
    vehicle_owner = real.partition(".")[0] if real is not None else simulator
    planner = names.get(ComponentType.PLANNER)
    return Topics(
        core=core,
        service=service,
        state=f"{core}.state_out",
        virtual=virtual,
        real=real,
        vehicle=f"{vehicle_owner}.vehicle_out" if vehicle_owner is not None else None,
        phase=f"{planner}.phase_out" if planner is not None else None,
        components=tuple(spec.name for spec in description.components),
    )


class _ScenarioPhases:
    """The phases of the scenario the system is believed to play: names, and the calls that
    set the mask and the limits, checked against the planner's count of calls."""

    def __init__(self, scenario: str | None, robot: Any) -> None:
        self.names: list[str] = []
        self.calls: list[list[tuple[str, tuple[Any, ...]]]] = []
        self.cumulative: list[int] = []
        self.label = ""
        if scenario is None:
            return
        from redundancy.components.scenario import load_scenario
        from redundancy.components.scenario_plan import compile_plan

        plan = compile_plan(load_scenario(scenario, robot), robot)
        self.label = plan.scenario.name
        total = 0
        for phase in plan.phases:
            self.names.append(phase.name)
            self.calls.append([(call.operation, tuple(call.args)) for call in phase.calls])
            total += len(phase.calls)
            self.cumulative.append(total)

    def matches(self, index: int, calls: int) -> bool:
        """Whether the planner at phase ``index`` having made ``calls`` calls plays this
        scenario (as far as one can tell)."""
        if index < 0:
            return calls == 0
        return index < len(self.names) and self.cumulative[index] == calls


class RemoteSystemSession(ViewerSession):
    """The viewer attached to a distributed system over DDS (see the module documentation).

    Args:
        namespace: the system's DDS namespace (None: ``$REDUNDANCY_DDS_NAMESPACE``, else none).
        scenario: the scenario the system plays (names the phases; None: phase numbers only).
        system_file: the system file the processes were started from (default: the bundled
            ``sample_system.yaml``).
        domain_id: the DDS domain (None: ``$REDUNDANCY_DDS_DOMAIN``, ``$ROS_DOMAIN_ID``, 0).
        service_timeout_s: how long a call waits for the core (None: the environment's, 1 s).

    Raises :class:`RemoteError` (DDS unusable, bad options, a file without a core),
    ``SystemFileError`` and ``ScenarioError``."""

    kind = "distributed"
    can_command = True
    can_teleoperate = False
    can_control_run = False
    teleoperation_note = TELEOPERATION_NOTE
    run_note = RUN_NOTE

    def __init__(
        self,
        namespace: str | None = None,
        *,
        scenario: str | None = "default",
        system_file: str | Path | None = None,
        domain_id: int | None = None,
        service_timeout_s: float | None = None,
        robot: str | None = None,
    ) -> None:
        import redundancy.components  # noqa: F401  (registers the component types)
        from redundancy.apps import session as run_session
        from redundancy.apps.session import prepare
        from redundancy.components.controller_model import JointMap, drive_of
        from redundancy.components.core_component import STALE_BITS, state_layout
        from redundancy.core import RedundancySolutionCore
        from redundancy.model import DEFAULT_ROBOT, load_robot
        from redundancy.rtc import read_system_file
        from redundancy.rtc.dds import DdsOptions, DdsTransport, DdsUnavailable

        path = Path(system_file) if system_file is not None else run_session.SYSTEM_FILE
        given = {"robot": prepare.robot_spec(robot)} if robot is not None else None
        self.description = read_system_file(path, given)
        self.robot = load_robot(str(self.description.parameters.get("robot", DEFAULT_ROBOT)))
        self.topics = find_topics(self.description)
        self.period_s = float(self.description.period_s)
        self._phases = _ScenarioPhases(scenario, self.robot)
        ports = port_catalog(self.robot).ports(ComponentType.CORE)
        self._layout_xyzr: PortLayout = ports["xyzR_in"]
        self._state_layout = state_layout(self.robot)
        self._stale_bits = dict(STALE_BITS)
        self._joint_map = JointMap(self.robot, drive_of(self.robot))
        self._to_si = np.asarray(self.robot.to_si, dtype=np.float64)
        defaults = RedundancySolutionCore(period=self.period_s, robot=self.robot)
        self._default_mask = defaults.selection
        self._default_limits = defaults.default_limits_by_axis()
        self._mask: dict[str, bool] = self._default_mask
        self._limits: dict[str, LimitValue] = self._default_limits
        overrides: dict[str, Any] = {}
        if namespace is not None:
            overrides["namespace"] = namespace
        if domain_id is not None:
            overrides["domain_id"] = domain_id
        if service_timeout_s is not None:
            overrides["service_timeout_s"] = service_timeout_s
        try:
            options = DdsOptions.from_env(**overrides)
            self._transport = DdsTransport(LiveClock(time.monotonic), options, local=(VIEWER,))
        except (ValueError, DdsUnavailable) as error:
            raise RemoteError(f"cannot join the distributed system: {error}") from error
        self.namespace = options.namespace
        self.domain_id = options.domain_id
        where = f"namespace {self.namespace!r}" if self.namespace else "no namespace"
        self.title = f"{self.robot.name} distributed system · DDS {where}, domain {self.domain_id}"
        if self._phases.label:
            self.title += f" · {self._phases.label}"
        self._lock = threading.RLock()
        self._history = History(max(2, round(HISTORY_S / self.period_s)))
        try:
            self._subscribe(ConnectorPolicy.fifo(STATE_FIFO))
        except Exception:
            self._transport.close()
            raise
        self._started = time.monotonic()
        self._state: FloatArray | None = None
        self._state_at = -math.inf
        self._real: FloatArray | None = None
        self._vehicle: FloatArray | None = None
        self._virtual: FloatArray | None = None
        self._real_at = -math.inf
        self._phase: FloatArray | None = None
        self._phase_index = -1
        self._config_calls = 0.0
        self._errors: dict[str, str] = {}
        self._gone: set[str] = set()
        self._seen: set[str] = set()
        self._liveness_at = -math.inf
        self.failure: str | None = None
        self.bad_samples = 0
        """``state_out`` samples of a length other than the layout's (another robot?)."""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="viewer-dds", daemon=True)

    # ------------------------------------------------------------------ wiring
    def _subscribe(self, fifo: ConnectorPolicy) -> None:
        from redundancy.rtc.dds import STATE_PORT

        t, dds = self.topics, self._transport
        self._state_port = dds.observe(t.state, policy=fifo)
        self._ports: dict[str, InPort[Any]] = {}
        for role, path in (
            ("real", t.real),
            ("vehicle", t.vehicle),
            ("virtual", t.virtual),
            ("phase", t.phase),
        ):
            if path is not None:
                self._ports[role] = dds.observe(path)
        self._lifecycle = {name: dds.observe(f"{name}.{STATE_PORT}") for name in t.components}
        self.consumer: RequiredService[Any] = RequiredService("toRedundancy", INTERFACE, VIEWER)
        provider: ProvidedService[Any] = ProvidedService(t.service, INTERFACE, None, t.core)
        connect_service(self.consumer, provider, dds)

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> None:
        if not self._thread.is_alive() and not self._stop.is_set():
            self._thread.start()

    def close(self) -> None:
        self._stop.set()
        transport = self._transport
        transport.wake()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=5.0)
        with self._lock:
            transport.close()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._transport.wait(POLL_S)
                if self._stop.is_set():
                    break
                with self._lock:
                    self._take()
            except Exception as error:  # keep the page alive; show what went wrong
                if self._stop.is_set():
                    break
                if self.failure is None:
                    logger.exception("viewer: reading the distributed system failed")
                self.failure = f"{type(error).__name__}: {error}"
                time.sleep(0.5)

    def poll(self) -> None:
        """Take what has arrived now (the background thread does it continuously; tests and
        scripts may call it without :meth:`start`)."""
        with self._lock:
            self._transport.poll()
            self._take()

    # ------------------------------------------------------------------ reading
    def _take(self) -> None:
        """Copy what the ports received (poll thread, under the lock)."""
        layout = self._state_layout
        blocks, header = layout.blocks, layout.header
        for sample in self._state_port.read_all():
            values = np.asarray(sample.value.data, dtype=np.float64)
            if len(values) != len(layout):
                self.bad_samples += 1
                continue
            calls = float(values[header["config_calls"]])
            if calls < self._config_calls:  # the core was restarted: its defaults again
                self._mask, self._limits = self._default_mask, self._default_limits
            self._config_calls = calls
            self._state, self._state_at = values, sample.received
            self._history.append(
                float(values[header["time"]]),
                hand_errors(
                    self._layout_xyzr, values[blocks["xyzR_in"]], values[blocks["xyzR_out"]]
                ),
            )
        ports = self._ports
        if "real" in ports and (real := ports["real"].read()) is not None:
            self._real, self._real_at = np.asarray(real.value.data, dtype=np.float64), real.received
        if "vehicle" in ports and (vehicle := ports["vehicle"].read()) is not None:
            self._vehicle = np.asarray(vehicle.value.data, dtype=np.float64)
        if "virtual" in ports and (virtual := ports["virtual"].read()) is not None:
            self._virtual = np.asarray(virtual.value.data, dtype=np.float64)
        if "phase" in ports and (phase := ports["phase"].read()) is not None:
            self._on_phase(np.asarray(phase.value.data, dtype=np.float64))
        now = time.monotonic()
        if now - self._liveness_at >= LIVENESS_EVERY_S:
            self._liveness_at = now
            self._liveness()

    def _on_phase(self, values: FloatArray) -> None:
        """A ``phase_out`` value: apply the mask and limit calls of the phases begun since."""
        self._phase = values
        if len(values) < 4:
            return
        index, calls = int(values[0]), int(values[3])
        phases = self._phases
        if index > self._phase_index and phases.matches(index, calls):
            for k in range(max(0, self._phase_index + 1), index + 1):
                for operation, args in phases.calls[k]:
                    self._follow_call(operation, args)
        self._phase_index = max(self._phase_index, index)

    def _follow_call(self, operation: str, args: tuple[Any, ...]) -> None:
        """Keep the mask and limits of an accepted call (they are on no topic), in either form
        (the IDL structures of SmartPal5 or the named forms of any robot)."""
        if not args:
            return
        if operation == "select_redundancy":
            selection = service_forms.selection_from(self.robot, args[0])
            if not isinstance(selection, str):
                self._mask = selection
        elif operation == "set_redundant_axes_limit":
            limits = service_forms.limits_from(self.robot, self._limits, args[0])
            if not isinstance(limits, str):
                self._limits = limits

    def _liveness(self) -> None:
        """Components in ERROR (``_state`` code 3) and processes that left (no writer)."""
        from redundancy.rtc import ComponentState
        from redundancy.rtc.dds import STATE_CODES

        error_code = STATE_CODES[ComponentState.ERROR]
        for name, port in self._lifecycle.items():
            latest = port.latest
            writers = self._transport.matched_writers(port)
            if writers > 0:
                self._seen.add(name)
                self._gone.discard(name)
            elif name in self._seen:
                self._gone.add(name)
            if latest is not None and latest.value.data and latest.value.data[0] == error_code:
                self._errors[name] = "in ERROR (see its log)"
            else:
                self._errors.pop(name, None)

    def _block(self, name: str) -> FloatArray | None:
        """A port block of the newest ``state_out`` (None: none yet, or NaN: no value)."""
        if self._state is None:
            return None
        values = self._state[self._state_layout.blocks[name]]
        return None if np.all(np.isnan(values)) else values.copy()

    def _drawn_q(self) -> FloatArray | None:
        """The virtual model to draw (port units): the simulated robot, else the core's
        ``q_cur_in``."""
        real, vehicle = self._real, self._vehicle
        n = self.robot.n_real
        if real is not None and vehicle is not None and len(real) == n and len(vehicle) >= 3:
            pose = (vehicle[0] * 1e-3, vehicle[1] * 1e-3, math.radians(float(vehicle[2])))
            q_si = self._joint_map.virtual_of(real, pose)
            q: FloatArray = q_si / self._to_si
            return q
        if self._virtual is not None and len(self._virtual) == self.robot.n_slots:
            return self._virtual.copy()
        return None

    def _phase_text(self) -> tuple[str, float | None, bool]:
        phase = self._phase
        if phase is None or len(phase) < 4:
            return ("" if self.topics.phase is None else "waiting for the planner", None, False)
        index, scenario_s, finished = int(phase[0]), float(phase[1]), phase[2] >= 0.5
        if index < 0:
            text = "start-up"
        elif self._phases.matches(index, int(phase[3])):
            text = self._phases.names[index]
        else:
            text = f"phase {index}"
        return (text + (" · finished" if finished else ""), scenario_s, finished)

    def _problems(self, now: float) -> list[str]:
        problems = [f"{name}: {text}" for name, text in sorted(self._errors.items())]
        problems += [f"{name}: its process left" for name in sorted(self._gone)]
        core = self.topics.core
        if self._state is None:
            where = f"namespace {self.namespace!r}" if self.namespace else "no namespace"
            waited = now - self._started
            problems.append(
                f"waiting for {core} on DDS {where}, domain {self.domain_id} ({waited:.0f} s)"
            )
        else:
            age = now - self._state_at
            if age > STALE_AFTER_S:
                problems.append(f"{core}: no state_out for {age:.1f} s")
            stale = int(self._state[self._state_layout.header["stale"]])
            inputs = [port for port, bit in self._stale_bits.items() if stale & bit]
            if inputs:
                problems.append(f"{core}: stale inputs {', '.join(inputs)} (holding)")
        if self.topics.real is not None and self._real is not None:
            age = now - self._real_at
            if age > STALE_AFTER_S:
                problems.append(f"{self.topics.real}: no sample for {age:.1f} s")
        if self.bad_samples:
            problems.append(f"{self.bad_samples} state_out samples of an unexpected length")
        if self.failure:
            problems.append(f"viewer: {self.failure}")
        return problems

    def snapshot(self) -> Snapshot:
        with self._lock:
            now = time.monotonic()
            state = self._state
            header = self._state_layout.header
            core: CoreState | None = None
            frame = (0.0, 0.0, 0.0)
            status = None
            rejected = None
            time_s = 0.0
            if state is not None:
                frame = (
                    float(state[header["frame_x"]]) * 1e-3,
                    float(state[header["frame_y"]]) * 1e-3,
                    math.radians(float(state[header["frame_theta"]])),
                )
                core = CoreState(
                    int(state[header["mode"]]),
                    int(state[header["type"]]),
                    bool(state[header["hold_other_arm"]] >= 0.5),
                    self._mask,
                    self._limits,
                    frame,
                )
                status = np.array([state[header["converged"]], state[header["condition"]]])
                time_s = float(state[header["time"]])
                if state[header["rejected"]] >= 0.5:
                    rejected = "the core rejected its inputs in its latest cycle (see its log)"
            phase, scenario_s, finished = self._phase_text()
            return Snapshot(
                time_s=time_s,
                q_cur=self._drawn_q(),
                q_real=None if self._real is None else self._real.copy(),
                q_ref=self._block("q_ref_out"),
                xyzR_in=self._block("xyzR_in"),
                xyzR_out=self._block("xyzR_out"),
                redun_ref=self._block("redun_ref_in"),
                redun_cur=self._block("redun_cur_out"),
                status=status,
                frame_O=frame,
                core=core,
                playing=state is not None and now - self._state_at <= STALE_AFTER_S,
                phase=phase,
                scenario_s=scenario_s,
                finished=finished,
                rejected=rejected,
                problems=tuple(self._problems(now)),
            )

    def history(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        with self._lock:
            return self._history.arrays()

    # ------------------------------------------------------------------ commanding
    def call(self, operation: str, *args: object) -> ReturnID:
        if operation not in OPERATIONS:
            return ReturnID(
                ReturnCode.BAD_ARGUMENT,
                f"unknown operation {operation!r}; expected one of {', '.join(OPERATIONS)}",
            )
        try:
            reply = self.consumer.call(operation, *args)
        except Exception as error:  # no core, time-out, marshalling, closed transport
            return ReturnID(-1, f"{operation} failed: {type(error).__name__}: {error}")
        if not isinstance(reply, ReturnID):
            return ReturnID(-1, f"{operation}: unexpected reply {reply!r} (expected a ReturnID)")
        if reply.id == ReturnCode.OK:
            with self._lock:
                self._follow_call(operation, tuple(args))
        return reply

    def set_teleoperation(self, enabled: bool) -> None:
        """Not available over DDS (see the module documentation): ignored."""

    def set_hand_target(self, arm: int, pose_in_O: FloatArray) -> None:
        """Not available over DDS: ignored."""

    def set_redundant_override(self, enabled: bool) -> None:
        """Not available over DDS: ignored."""

    def set_redundant_targets(self, values: FloatArray) -> None:
        """Not available over DDS: ignored."""

    def play(self) -> None:
        """The processes run on their own: ignored."""

    def pause(self) -> None:
        """The processes run on their own: ignored."""

    def restart(self) -> None:
        """The processes run on their own: ignored."""
