"""The hand-target planner of the sample system (spec §5, ``Planner``): plays a scenario file.

Ports (spec §5; layouts in :func:`~redundancy.components.ports.port_catalog` under ``"Planner"``),
all :class:`~redundancy.model.ports.TimedDoubleSeq`:

* in ``flag_arm_in`` — the trajectory module's synchronisation trigger: its clock [s]
  (seconds since it started, once the loop through the redundancy module was closed). This is
  the planner's only sense of time: the scenario plays on it.
  When that clock goes back (the trajectory module was restarted), the scenario continues
  from where it was: it has paused while no clock value arrived;
* out ``plan_rarm_out``, ``plan_larm_out`` — final control-point target of a hand, 13 values:
  x, y, z [mm] in the original frame O, rotation row-major, interpolation time [s];
* out ``plan_odv_out`` — the base's final target in O: x, y [mm], θ [deg], time [s] (a fixed
  base: the time only);
* out ``plan_relbow_out``, ``plan_lelbow_out`` — elbow angle ψ [deg], time [s];
* out ``plan_waist_out`` — the torso axes (SmartPal5: waist rx (dummy), ry, rz (dummy) [deg]),
  time [s];
* out ``phase_out`` — the planner's progress, for observers (``run --distributed``): phase index
  (−1 before the first), the trajectory's clock it acted on [s], finished (1/0), service calls
  made so far, calls rejected so far (:data:`PHASE_LAYOUT`); written every cycle that has a
  clock value;
* required service ``toRedundancy`` (interface ``RedundancyConfig``) — the service operations of
  the redundancy module, called with their Python names (``select_mode`` …).

When the trajectory's clock reaches a phase's start, the planner makes that phase's service calls
in order (``select_mode``, then ``select_redundancy``, ``set_control_point_offset``,
``set_redundant_axes_limit``, ``reset_original_frame`` as the phase needs them), checks every
``ReturnID`` (a rejected call is logged as an error and kept in :attr:`Planner.rejected`; so is
a call that no provider served — over DDS, a core process that is restarting: id −1), then
writes the phase's final targets once. The timeline is compiled when the component initializes
(:func:`~redundancy.components.scenario_plan.compile_plan`) and every phase's targets are
checked with :func:`~redundancy.ik.solve_ik`
(:func:`~redundancy.components.scenario_reach.check_reach`), so a bad scenario file — or one
with a target out of reach — stops the system before anything runs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from redundancy.rtc import TimedDoubleSeq, in_port, out_port

from ..core.types import RedundantAxesMask, RedundantLimit, ReturnID
from ..model import DEFAULT_ROBOT, load_robot
from ..model.ports import PortLayout, validate
from ..rtc import Component, Parameter, RequiredService, ServiceUnavailable, register_component
from ..rtc.ports import OutPort
from .input_guard import guard_in_ports
from .names import ComponentType
from .ports import port_catalog
from .scenario import Scenario, load_scenario
from .scenario_plan import TARGET_PORTS, Plan, PlannedPhase, ServiceCall, compile_plan
from .scenario_reach import check_reach

__all__ = ["PHASE_LAYOUT", "PhaseRecord", "Planner", "RedundancyConfig", "RejectedCall"]

TIME_EPSILON_S = 1e-9
"""A phase starts when the trajectory's clock is within this of its start time [s]."""
PHASE_LAYOUT = PortLayout.of(
    "phase_out",
    "out",
    (
        ("phase", "-"),
        ("scenario_s", "s"),
        ("finished", "flag"),
        ("calls", "-"),
        ("rejected", "-"),
    ),
    doc="the planner's progress: phase index (-1 before the first), the trajectory's clock, "
    "finished, service calls made and rejected so far",
)
"""The layout of ``phase_out``."""


class RedundancyConfig(Protocol):
    """The ``RedundancyConfig`` operations the planner calls (Python names; port units)."""

    def select_mode(self, mode: int, type: int, is_hold_other_arm: bool) -> ReturnID: ...

    def select_redundancy(self, redundancy: RedundantAxesMask | Mapping[str, bool]) -> ReturnID: ...

    def set_control_point_offset(self, type: int, offset: Any) -> ReturnID: ...

    def set_redundant_axes_limit(
        self, limit: RedundantLimit | Mapping[str, tuple[float, float]]
    ) -> ReturnID: ...

    def reset_original_frame(self) -> ReturnID: ...


@dataclass(frozen=True)
class RejectedCall:
    """A service call whose ``ReturnID.id`` was not 0 (or whose reply was not a ReturnID)."""

    phase: int
    call: ServiceCall
    id: int
    comment: str
    now: float


@dataclass(frozen=True)
class PhaseRecord:
    """When a phase started: ``scenario_s`` on the trajectory's clock, ``now`` on the system
    clock [s]; ``targets_now`` when its targets were written (None while pending)."""

    phase: PlannedPhase
    scenario_s: float
    now: float
    targets_now: float | None = None


@register_component(ComponentType.PLANNER)
class Planner(Component):
    """Plays a scenario on the trajectory module's clock (see the module documentation).

    Attributes for the run app: :attr:`plan` (the compiled timeline), :attr:`phase` (the phase
    playing: index, name, function, type, mode, start_s), :attr:`records` (when each phase
    started), :attr:`finished`, :attr:`scenario_time_s`, :attr:`rejected`."""

    robot = Parameter(str, DEFAULT_ROBOT, "robot description: a shipped name or a robot file")
    scenario = Parameter(
        str,
        "default",
        "scenario file path, or a bundled scenario name (default, short; on a robot other "
        "than SmartPal5: the scenario generated for it)",
    )

    flag_arm_in = in_port(TimedDoubleSeq)
    plan_rarm_out = out_port(TimedDoubleSeq)
    plan_larm_out = out_port(TimedDoubleSeq)
    plan_odv_out = out_port(TimedDoubleSeq)
    plan_relbow_out = out_port(TimedDoubleSeq)
    plan_lelbow_out = out_port(TimedDoubleSeq)
    plan_waist_out = out_port(TimedDoubleSeq)
    phase_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str = "Planner") -> None:
        super().__init__(name)
        self.to_redundancy: RequiredService[RedundancyConfig] = self.add_required_service(
            "toRedundancy", "RedundancyConfig"
        )
        self._flag_layout = port_catalog().layout(ComponentType.PLANNER, "flag_arm_in")
        guard_in_ports(self, {"flag_arm_in": self._flag_layout})
        self._outs: dict[str, OutPort[TimedDoubleSeq]] = {
            port: self.out_ports[port] for port in TARGET_PORTS
        }
        self.plan: Plan | None = None
        """The compiled timeline (None before ``on_initialize``)."""
        self._loaded_for: str | None = None  # the scenario parameter the plan was loaded for
        self.records: list[PhaseRecord] = []
        self.rejected: list[RejectedCall] = []
        self.scenario_time_s: float | None = None
        """The trajectory's clock at the newest ``flag_arm_in`` [s] (None before any)."""
        self.calls = 0
        """Service calls made since the scenario started."""
        self.clock_restarts = 0
        """How many times the trajectory's clock went back (its module restarted)."""
        self._clock_offset = 0.0  # scenario time - trajectory clock [s]
        self._last_clock: float | None = None
        self._next = 0
        self._pending: tuple[PlannedPhase, float] | None = None  # delayed targets, call time

    # --------------------------------------------------------------------- lifecycle
    def on_initialize(self) -> None:
        """Load, check and compile the scenario (a
        :class:`~redundancy.components.scenario.ScenarioError` stops the system)."""
        self.load(self._read())

    def _read(self) -> Scenario:
        return load_scenario(self.scenario, load_robot(self.robot))

    def load(self, scenario: Scenario) -> None:
        """Play ``scenario`` (already checked, for its robot) from the next activation. Its
        targets are checked for reach first
        (:func:`~redundancy.components.scenario_reach.check_reach`): a phase out of reach is a
        :class:`~redundancy.components.scenario.ScenarioError`."""
        self.plan = check_reach(scenario, compile_plan(scenario))
        self._loaded_for = self.scenario
        self._restart()

    def on_activated(self) -> None:
        """Start the scenario from its beginning (reloading it if the ``scenario`` parameter
        changed since it was loaded)."""
        if not self.to_redundancy.connected:
            raise ServiceUnavailable(
                f"{self.name}.toRedundancy (RedundancyConfig) is not connected: the scenario's "
                "service calls have no provider"
            )
        if self.plan is None or self._loaded_for != self.scenario:
            self.load(self._read())
        self._restart()

    def on_reset(self) -> None:
        self._restart()

    def _restart(self) -> None:
        self._next = 0
        self._pending = None
        self.records = []
        self.rejected = []
        self.scenario_time_s = None
        self.calls = 0
        self.clock_restarts = 0
        self._clock_offset = 0.0
        self._last_clock = None

    # ------------------------------------------------------------------------ state
    @property
    def phase(self) -> PlannedPhase | None:
        """The phase playing (the last one started), None before the first."""
        return self.records[-1].phase if self.records else None

    @property
    def phase_index(self) -> int:
        """Index of :attr:`phase`, −1 before the first."""
        return self.records[-1].phase.index if self.records else -1

    @property
    def finished(self) -> bool:
        """True once the trajectory's clock has passed the end of the last phase."""
        if self.plan is None or self.scenario_time_s is None:
            return False
        done = self._next >= len(self.plan.phases) and self._pending is None
        return done and self.scenario_time_s >= self.plan.total_duration_s - TIME_EPSILON_S

    # ------------------------------------------------------------------------ cycle
    def on_execute(self, now: float) -> None:
        samples = self.flag_arm_in.read_all()
        if not samples or self.plan is None:
            return
        flag = samples[-1].value
        problem = validate(self._flag_layout, flag)
        if problem is not None or not isinstance(flag, TimedDoubleSeq):
            self.logger.warning("%s: ignoring flag_arm_in: %s", self.name, problem or flag)
            return
        t = self._scenario_clock(float(flag.data[0]))
        self.scenario_time_s = t
        if self._pending is not None and t > self._pending[1] + TIME_EPSILON_S:
            phase, _ = self._pending
            self._pending = None
            self._write(phase, now)
        phases = self.plan.phases
        while self._next < len(phases) and t >= phases[self._next].start_s - TIME_EPSILON_S:
            if self._pending is not None:  # a second phase is due before the first's targets
                self._write(self._pending[0], now)
                self._pending = None
            phase = phases[self._next]
            self._next += 1
            self._start(phase, t, now)
        phase_values = (  # Python floats: no conversion needed
            float(self.phase_index),
            float(t),
            1.0 if self.finished else 0.0,
            float(self.calls),
            float(len(self.rejected)),
        )
        self.phase_out.write(TimedDoubleSeq.of_floats(now, phase_values), now)

    def _scenario_clock(self, raw: float) -> float:
        """The scenario's time [s] for the trajectory's clock ``raw`` [s]: ``raw`` plus an
        offset that grows when the clock goes back (the trajectory module was restarted and
        counts from 0 again), so that the scenario continues where it was (paused for as long
        as no clock value arrived) instead of replaying or waiting."""
        last = self._last_clock
        self._last_clock = raw
        if last is not None and raw < last - TIME_EPSILON_S and self.scenario_time_s is not None:
            self._clock_offset = self.scenario_time_s - raw
            self.clock_restarts += 1
            self.logger.warning(
                "%s: the trajectory's clock went back from %.3f s to %.3f s (restarted?): "
                "the scenario continues at %.3f s",
                self.name,
                last,
                raw,
                self.scenario_time_s,
            )
        return raw + self._clock_offset

    def _start(self, phase: PlannedPhase, t: float, now: float) -> None:
        self.logger.info(
            "%s: phase %d %r (function %d, %s, mode %d) at t=%.3f s",
            self.name,
            phase.index,
            phase.name,
            phase.function,
            phase.type.name,
            int(phase.mode),
            t,
        )
        self.records.append(PhaseRecord(phase, t, now))
        for call in phase.calls:
            self._call(phase, call, now)
        if phase.writes_delayed:
            self._pending = (phase, t)
        else:
            self._write(phase, now)

    def _call(self, phase: PlannedPhase, call: ServiceCall, now: float) -> None:
        self.calls += 1
        try:
            reply = self.to_redundancy.call(call.operation, *call.args)
        except ServiceUnavailable as error:  # the provider is gone (a restarting process)
            reply = ReturnID(-1, f"not served: {error}")
        rid, comment = getattr(reply, "id", None), getattr(reply, "comment", "")
        if isinstance(rid, int) and rid == 0:
            return
        if not isinstance(rid, int):
            rid, comment = -1, f"unexpected reply {reply!r} (expected a ReturnID)"
        self.rejected.append(RejectedCall(phase.index, call, rid, str(comment), now))
        self.logger.error(
            "%s: phase %d %r: %s rejected (id %d): %s",
            self.name,
            phase.index,
            phase.name,
            call,
            rid,
            comment,
        )

    def _write(self, phase: PlannedPhase, now: float) -> None:
        for port, values in phase.writes:
            self._outs[port].write(TimedDoubleSeq(now, values), now)
        for k in range(len(self.records) - 1, -1, -1):
            if self.records[k].phase is phase:
                rec = self.records[k]
                self.records[k] = PhaseRecord(rec.phase, rec.scenario_s, rec.now, now)
                break
