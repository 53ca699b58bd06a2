"""The ``RedundancySolutionCore`` component: the core of spec §2 behind its ports and service.

Ports (``TimedDoubleSeq``, port units: mm and degree; layouts in
:func:`redundancy.components.ports.port_catalog` under ``"RedundancySolutionCore"``):

=================  ====  =============================================================
``q_cur_in``       in    current virtual-model joints (23)
``xyzR_in``        in    control-point targets in the original frame O (24)
``redun_ref_in``   in    redundant-axis targets (8); may stay empty (modes 1, 2 need it)
``q_ref_out``      out   target virtual-model joints (23)
``xyzR_out``       out   current control points in O (24)
``redun_cur_out``  out   current redundant axes (8)
``status_out``     out   [converged flag, σmin/σmax]
``state_out``      out   the cycle as the core saw it (observers, ``run --distributed``):
                         :data:`STATE_LAYOUT`
``toRedundancy``   svc   provided, interface ``RedundancyConfig``: the
                         :class:`~redundancy.core.RedundancySolutionCore` object itself
=================  ====  =============================================================

Every cycle with a ``q_cur_in`` value the component calls
:meth:`~redundancy.core.RedundancySolutionCore.execute` once and writes its outputs, stamped
with the cycle time ``now`` [s]. ``q_ref_out`` is written only when the core has a command
(``None`` before any valid cycle, spec Part B). ``out.error`` (a rejected cycle) is logged as a
warning at most once per ``warn_interval_s`` of system time, with the count of the cycles
rejected meanwhile.

**Start-up.** The trajectory module starts its interpolation from the current control points
(``xyzR_out``), so the core must publish them before it receives its first ``xyzR_in``. Until
then each cycle takes the current control points of ``q_cur_in``
(:meth:`~redundancy.core.RedundancySolutionCore.current_values`, no cycle run) as the targets
of its one :meth:`execute`: its ``q_ref_out`` is ``q_cur_in`` (every controlled error is zero,
so the step is zero, up to rounding) and its ``status_out`` is honest. The robot does not move
during start-up, and the core's command history holds only commands that were sent. That
first cycle also latches held poses and elbow angles at the current configuration.

**Staleness.** An input whose newest value arrived more than ``max_age_s`` ago
(:meth:`~redundancy.rtc.InPort.age`; ``q_cur_in`` always, ``xyzR_in`` and ``redun_ref_in``
once they have had a value) is treated as missing: the core skips resolution, re-writes its
last ``q_ref_out``, ``xyzR_out`` and ``redun_cur_out`` (the robot holds still), writes
``status_out`` with ``converged`` 0 and logs once per episode (a warning when an input goes
stale, with its age; an info line when all are fresh again, with how long they were missing).
The next fresh value ends the episode. In-process every input is renewed every cycle, so
nothing changes there.

**Foreign writers.** Every in-port is guarded by its layout (:mod:`.input_guard`): over DDS a
sample that does not fit it (wrong length, NaN, a value beyond its plausible range, 10⁶
numbers) is refused before it reaches the port, counted (``refused_samples``, ``state_out``'s
``refused``) and logged once per episode; the port keeps its last good value (which then ages
and goes stale like a missing input). In-process the core still rejects such a cycle itself.

**State.** ``state_out`` is written every cycle the core runs (also while it holds): the cycle
time, the core's mode, type and HOLD flag, the number of ``RedundancyConfig`` operations it
has served (:attr:`ObservedCore.config_calls`), whether the cycle was rejected or held on
stale inputs, how many in-port samples were refused so far (``refused``: samples from another
process that do not fit the port's layout, :mod:`.input_guard`), the original frame O,
``status_out``, and the values of the cycle: the control points and their targets, the
redundant axes and their targets, the command (NaN where there is none). It is what the run's
metrics need, in one sample per cycle, so that an observer in another process computes them as
in-process (``docs/sample-system.md``).

**Saved service state.** With ``state_file`` set, the component writes the core's service
state (:meth:`~redundancy.core.RedundancySolutionCore.service_state`: mode, type, HOLD, mask,
limits, offsets, O, and the count of calls served) to that file after every accepted
``RedundancyConfig`` call, and restores it in ``on_initialize`` when the file exists: a core
process restarted in a running system continues with the configuration the planner set
(``redundancy run --distributed`` uses ``logs/RedundancySolutionCore.state.json``). Held
control points are latched again where the robot is. A file that is corrupt (not JSON, larger
than 1 MB, nested too deep) or hostile (a value a service call would refuse, an O beyond the
plausible vehicle range, a field of the wrong type) is refused as a whole: the core starts with
the defaults and logs a warning that says so and why.

**Warm-up.** ``on_initialize`` runs a start-up cycle on a scratch core, so that the
compiled cycle is loaded (≈ 0.5 s from numba's cache in a fresh process) before the first
real one, not in it (parameter ``warm_up``).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from redundancy.arrays import FloatArray
from redundancy.core import CycleOutput, RedundancySolutionCore
from redundancy.core.types import (
    LimitValue,
    RedundantAxesMask,
    RedundantLimit,
    ReturnCode,
    ReturnID,
)
from redundancy.model import DEFAULT_ROBOT, RobotDescription, load_robot
from redundancy.model.ports import PortLayout
from redundancy.rtc import (
    Component,
    InPort,
    OutPort,
    Parameter,
    ParameterError,
    TimedDoubleSeq,
    in_port,
    out_port,
    register_component,
)

from .input_guard import guard_in_ports
from .names import ComponentType
from .ports import port_catalog
from .staleness import StaleWatch, max_age_parameter

__all__ = [
    "INTERFACE",
    "STALE_BITS",
    "STATE_HEADER",
    "ObservedCore",
    "RedundancySolutionCoreComponent",
    "StateLayout",
    "state_layout",
]


INTERFACE = "RedundancyConfig"
MAX_STATE_FILE_BYTES = 1 << 20
"""A saved service state is about 2 kB; a larger file is refused unread."""
MAX_CONFIG_CALLS = 2**53
"""A ``config_calls`` beyond it (or negative, or not a number) restores as 0."""
"""The interface name of the ``toRedundancy`` service port (spec §2)."""

STALE_BITS = {"q_cur_in": 1, "xyzR_in": 2, "redun_ref_in": 4}
"""``state_out``'s ``stale`` field: the sum of the bits of the inputs held as stale."""

STATE_HEADER: tuple[tuple[str, str], ...] = (
    ("time", "s"),
    ("mode", "-"),
    ("type", "-"),
    ("hold_other_arm", "flag"),
    ("config_calls", "-"),
    ("rejected", "flag"),
    ("stale", "-"),
    ("refused", "-"),
    ("frame_x", "mm"),
    ("frame_y", "mm"),
    ("frame_theta", "deg"),
    ("converged", "flag"),
    ("condition", "-"),
    ("min_distance", "mm"),
    ("closest_link_a", "-"),
    ("closest_link_b", "-"),
    ("collision_limited", "flag"),
)
"""The first fields of ``state_out`` (name, unit); the port blocks follow (:data:`STATE_BLOCKS`).

``min_distance`` is the cycle's smallest self-collision distance (NaN before a cycle, inf for
a robot without collision pairs), ``closest_link_a``/``closest_link_b`` the indices of the
closest pair's links in ``robot.collision.links`` (−1: none), ``collision_limited`` whether
the collision constraint bound the step."""

STATE_BLOCKS = ("xyzR_out", "xyzR_in", "redun_cur_out", "redun_ref_in", "q_ref_out")
"""The port values of a cycle in ``state_out``, in this order, after :data:`STATE_HEADER`."""


@dataclass(frozen=True)
class StateLayout:
    """Where things are in a ``state_out`` value.

    Attributes:
        layout: the port layout (every field with its unit; block fields are prefixed with the
            port's name: ``xyzR_in.right_x``).
        header: field name → index for :data:`STATE_HEADER`.
        blocks: port name → the slice of its values (:data:`STATE_BLOCKS`).
    """

    layout: PortLayout
    header: dict[str, int]
    blocks: dict[str, slice]

    def __len__(self) -> int:
        return len(self.layout)


def state_layout(robot: RobotDescription | None = None) -> StateLayout:
    """The layout of ``state_out`` for ``robot`` (default SmartPal5)."""
    ports = port_catalog(robot if robot is not None else load_robot()).ports(ComponentType.CORE)
    fields: list[tuple[str, str]] = list(STATE_HEADER)
    blocks: dict[str, slice] = {}
    for name in STATE_BLOCKS:
        start = len(fields)
        fields += [(f"{name}.{field}", str(unit)) for field, unit in ports[name].items()]
        blocks[name] = slice(start, len(fields))
    layout = PortLayout.of(
        "state_out",
        "out",
        fields,
        doc="the core's cycle: time, mode, type, HOLD, config calls, rejected, stale, refused "
        "in-port samples, O, status, then xyzR_out, xyzR_in, redun_cur_out, redun_ref_in, "
        "q_ref_out",
    )
    return StateLayout(layout, {name: k for k, (name, _) in enumerate(STATE_HEADER)}, blocks)


def _positive(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise ValueError(f"expected a positive number of seconds, got {value!r}")
    return float(value)


class ObservedCore(RedundancySolutionCore):
    """The core, counting the ``RedundancyConfig`` operations it serves.

    :attr:`config_calls` counts every call of the five operations (by their IDL or Python
    names, accepted or not) since the object was created, or since the saved state it was
    restored from (:meth:`service_state` includes it); ``state_out`` reports it, which tells an
    observer in another process which cycles followed which call. :attr:`on_change` is called
    after every accepted call (the component saves the state then).
    """

    config_calls: int = 0
    on_change: Callable[[], None] | None = None

    def _served(self, reply: ReturnID) -> ReturnID:
        self.config_calls += 1
        if reply.id == 0 and self.on_change is not None:
            self.on_change()
        return reply

    def select_mode(self, mode: int, type: int, is_hold_other_arm: bool) -> ReturnID:
        return self._served(super().select_mode(mode, type, is_hold_other_arm))

    def select_redundancy(self, redundancy: RedundantAxesMask | Mapping[str, bool]) -> ReturnID:
        return self._served(super().select_redundancy(redundancy))

    def set_control_point_offset(self, type: int, offset: Any) -> ReturnID:
        return self._served(super().set_control_point_offset(type, offset))

    def set_redundant_axes_limit(
        self, limit: RedundantLimit | Mapping[str, tuple[float, float] | LimitValue]
    ) -> ReturnID:
        return self._served(super().set_redundant_axes_limit(limit))

    def reset_original_frame(self) -> ReturnID:
        return self._served(super().reset_original_frame())

    selectMode = select_mode
    selectRedundancy = select_redundancy
    setControlPointOffset = set_control_point_offset
    setRedundantAxesLimit = set_redundant_axes_limit
    resetOriginalFrame = reset_original_frame

    def service_state(self) -> dict[str, Any]:
        return {**super().service_state(), "config_calls": self.config_calls}

    def restore_service_state(self, state: Mapping[str, Any]) -> ReturnID:
        reply = super().restore_service_state(state)
        if reply.id == 0:
            calls = state.get("config_calls", 0)
            plausible = isinstance(calls, int | float) and 0 <= calls <= MAX_CONFIG_CALLS
            self.config_calls = int(calls) if plausible else 0
        return reply


_StateBlock = tuple["InPort[Any] | None", "OutPort[Any] | None", int, tuple[float, ...]]
"""A ``state_out`` block's source (an in-port or an out-port), its size and its NaN filler."""


@register_component(ComponentType.CORE)
class RedundancySolutionCoreComponent(Component):
    """The redundancy module as a component (see the module documentation).

    Attributes:
        core: the :class:`RedundancySolutionCore` (an :class:`ObservedCore`); also the
            ``toRedundancy`` implementation.
        last_output: the :class:`CycleOutput` of the latest cycle (``None`` before any).
        rejected_cycles: cycles whose inputs the core rejected (``out.error`` set).
        bootstrap_cycles: cycles run before the first ``xyzR_in`` (start-up, see above).
        staleness: cycles held because an input was stale (``staleness.cycles``) and how
            many times the inputs went stale (``staleness.episodes``).
        warm_up_s: how long the warm-up of ``on_initialize`` took [s] (0 without one).
    """

    robot = Parameter(str, DEFAULT_ROBOT, "robot description: a shipped name or a robot file")
    period_s = Parameter(float, 0.01, "control period [s]: the core's dt", convert=_positive)
    warn_interval_s = Parameter(
        float, 1.0, "least system time between two rejection warnings [s]", convert=_positive
    )
    max_age_s = max_age_parameter("an input whose newest value is older than this is stale")
    warm_up = Parameter(bool, True, "run a scratch cycle in on_initialize (load the code)")
    state_file = Parameter(
        str,
        "",
        "save the service state here after every accepted call and restore it at start "
        "(a restarted process continues the configuration); empty: off",
    )

    q_cur_in = in_port(TimedDoubleSeq)
    xyzR_in = in_port(TimedDoubleSeq)
    redun_ref_in = in_port(TimedDoubleSeq)
    q_ref_out = out_port(TimedDoubleSeq)
    xyzR_out = out_port(TimedDoubleSeq)
    redun_cur_out = out_port(TimedDoubleSeq)
    status_out = out_port(TimedDoubleSeq)
    state_out = out_port(TimedDoubleSeq)

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.core: ObservedCore = ObservedCore(period=self.period_s)
        self.toRedundancy = self.add_provided_service("toRedundancy", INTERFACE, self.core)
        self._robot_for = self.robot
        self._use(self.core)
        self._in_ports_guarded = (self.q_cur_in, self.xyzR_in, self.redun_ref_in)
        ports: dict[str, InPort[Any] | OutPort[Any]] = {
            "xyzR_out": self.xyzR_out,
            "xyzR_in": self.xyzR_in,
            "redun_cur_out": self.redun_cur_out,
            "redun_ref_in": self.redun_ref_in,
            "q_ref_out": self.q_ref_out,
        }
        self._state_sources = [(name, ports[name]) for name in STATE_BLOCKS]
        self.last_output: CycleOutput | None = None
        self.rejected_cycles = 0
        self.bootstrap_cycles = 0
        self.warm_up_s = 0.0
        self._suppressed = 0
        self._last_warning = -np.inf
        self.staleness = StaleWatch(
            (self.q_cur_in, self.xyzR_in, self.redun_ref_in),
            self.logger,
            "keeping the last command",
        )
        """The inputs' staleness: ``cycles`` held, ``episodes``."""

    def _use(self, core: ObservedCore) -> None:
        """Serve ``core`` (of the ``robot`` parameter's robot): layouts, guards, state layout."""
        self.core = core
        self.toRedundancy.implementation = core
        self.layouts = port_catalog(core.robot).ports(ComponentType.CORE)
        guard_in_ports(self, self.layouts)
        self.state_layout = state_layout(core.robot)
        blocks = self.state_layout.blocks
        self._state_sizes = {name: blocks[name].stop - blocks[name].start for name in blocks}
        self._state_missing = {name: (math.nan,) * n for name, n in self._state_sizes.items()}
        self._placeholder = self._placeholder_targets()
        self._link_index = {link: float(k) for k, link in enumerate(core.robot.collision.links)}
        self._state_plan: tuple[_StateBlock, ...] | None = None
        """``_state_sources`` with their block sizes and NaN fillers (made at the first
        ``state_out`` of this robot)."""

    def configure(self, values: Mapping[str, object]) -> None:
        """As :meth:`Component.configure`; a new ``robot`` builds the core of that robot now
        (before the ports are connected; a bad robot file is a :class:`ParameterError`)."""
        spec = values.get("robot")
        robot: RobotDescription | None = None
        if isinstance(spec, str) and spec != self._robot_for:
            try:
                robot = load_robot(spec)
            except ValueError as error:  # RobotFileError: file, line, key
                raise ParameterError(f"{self.name}: robot: {error}") from None
        super().configure(values)
        if robot is not None:
            self._robot_for = self.robot
            self._use(ObservedCore(period=self.period_s, robot=robot))

    def _placeholder_targets(self) -> np.ndarray:
        """Valid ``xyzR_in`` values (identity rotations at the origin) for the first start-up
        call, whose command is discarded."""
        layout = self.layouts["xyzR_in"]
        values = np.zeros(len(layout))
        for rows in layout.rotation_index:
            values[rows] = np.eye(3).reshape(9)
        return values

    # ------------------------------------------------------------------ lifecycle
    def on_initialize(self) -> None:
        self.core.period = self.period_s
        if self.warm_up:
            self._warm_up()
        if self.state_file:
            self._restore_state(Path(self.state_file))
            self.core.on_change = self._save_state

    # ------------------------------------------------------------------ saved service state
    def _restore_state(self, path: Path) -> None:
        """Continue with the configuration a previous process of this core saved (if any)."""
        if not path.is_file():
            return
        try:
            if path.stat().st_size > MAX_STATE_FILE_BYTES:
                raise ValueError(f"larger than {MAX_STATE_FILE_BYTES} bytes")
            state = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError) as error:
            self.logger.warning(
                "%s: cannot read %s (%s): starting with the defaults", self.name, path, error
            )
            return
        try:
            reply = self.core.restore_service_state(state) if isinstance(state, dict) else None
        except Exception as error:  # a hostile file must not stop the core: the defaults
            reply = ReturnID(ReturnCode.BAD_ARGUMENT, f"{type(error).__name__}: {error}")
        if reply is None or reply.id != 0:
            why = reply.comment if reply is not None else "not a JSON object"
            self.logger.warning(
                "%s: %s rejected (%s): starting with the defaults", self.name, path, why
            )
            return
        core = self.core
        self.logger.info(
            "%s: restored the service state of %s: mode %s, type %s, HOLD %s, O at "
            "(%.4f m, %.4f m, %.4f rad), %d calls served before",
            self.name, path, core.mode.name, core.type.name, core.hold_other_arm,
            core.original_frame.x, core.original_frame.y, core.original_frame.theta,
            core.config_calls,
        )  # fmt: skip

    def _save_state(self) -> None:
        """Write the service state to ``state_file`` (atomically: a reader never sees half)."""
        path = Path(self.state_file)
        partial = path.with_name(path.name + ".partial")
        try:
            partial.write_text(json.dumps(self.core.service_state()), encoding="utf-8")
            partial.replace(path)
        except OSError as error:
            self.logger.warning(
                "%s: cannot save the service state to %s: %s", self.name, path, error
            )

    def _warm_up(self) -> None:
        """A start-up cycle on a scratch core (the component's own core is untouched): loads
        the compiled code now rather than in the first real cycle (``current_values`` also
        loads the kinematics that report the values of a delayed loop)."""
        started = time.perf_counter()
        scratch = RedundancySolutionCore(period=self.period_s, robot=self.core.robot)
        q = np.zeros(self.core.robot.n_slots)
        current = scratch.current_values(q)
        scratch.execute(q, current[0] if current is not None else self._placeholder, None)
        self.warm_up_s = time.perf_counter() - started
        self.logger.debug("%s: warmed up in %.3f s", self.name, self.warm_up_s)

    def on_activated(self) -> None:
        self.core.period = self.period_s  # the parameter may have changed since on_initialize
        self._suppressed = 0
        self._last_warning = -np.inf
        self.staleness.reset()

    def on_execute(self, now: float) -> None:
        q_sample = self.q_cur_in.read()
        if q_sample is None:
            return  # nothing to resolve yet: the robot's state is unknown
        stale = self.staleness.stale(now, self.max_age_s)
        if stale:
            self._hold(now, sum(STALE_BITS[port.name] for port in stale))
            return
        q_cur = q_sample.value
        x_sample = self.xyzR_in.read()
        r_sample = self.redun_ref_in.read()
        redun_ref = r_sample.value if r_sample is not None else None
        if x_sample is not None:
            out = self.core.execute(q_cur, x_sample.value, redun_ref)
        else:
            out = self._bootstrap(q_cur, redun_ref)
        self.last_output = out
        self._write(out, now)
        self._write_state(now, out.status_out, 1.0 if out.error is not None else 0.0, 0)

    # ------------------------------------------------------------------ staleness
    def _hold(self, now: float, stale: int) -> None:
        """A cycle on stale inputs: no resolution; the last outputs again, not converged."""
        last = self.last_output
        condition = float(last.status_out[1]) if last is not None else 0.0
        status = np.array([0.0, condition])
        held = (
            replace(last, status_out=status, error=None)
            if last is not None
            else CycleOutput(None, None, None, status)
        )
        self._write(held, now)
        self._write_state(now, status, 0.0, stale)

    def _write_state(self, now: float, status: FloatArray, rejected: float, stale: int) -> None:
        """``state_out`` of this cycle (see the module documentation): a tuple of the header and
        the blocks' ``data`` (NaN where a port has no value of the block's length)."""
        core = self.core
        frame = core.original_frame
        data: tuple[float, ...] = (
            float(now),
            float(core.mode),
            float(core.type),
            1.0 if core.hold_other_arm else 0.0,
            float(core.config_calls),
            float(rejected),
            float(stale),
            float(self._refused()),
            frame.x * 1e3,
            frame.y * 1e3,
            math.degrees(frame.theta),
            float(status[0]),
            float(status[1]),
            *self._collision_fields(),
        )
        plan = self._state_plan
        if plan is None:
            plan = self._state_plan = tuple(
                (
                    source if isinstance(source, InPort) else None,
                    source if isinstance(source, OutPort) else None,
                    self._state_sizes[name],
                    self._state_missing[name],
                )
                for name, source in self._state_sources
            )
        for reader, writer, size, missing in plan:
            if reader is not None:
                sample = reader.latest
                value = sample.value if sample is not None else None
            else:
                value = writer.last_value if writer is not None else None
            values = value.data if value is not None else None
            data += values if values is not None and len(values) == size else missing
        self.state_out.write(TimedDoubleSeq.of_floats(now, data), now)

    def _refused(self) -> int:
        """Samples the guards of the three inputs have refused so far."""
        q_cur, xyzR, redun = self._in_ports_guarded
        return q_cur.refused + xyzR.refused + redun.refused

    def _collision_fields(self) -> tuple[float, float, float, float]:
        """min_distance [mm], the closest pair's link indices, collision_limited (0/1)."""
        last = self.last_output
        if last is None:
            return (math.nan, -1.0, -1.0, 0.0)
        links = self._link_index  # robot.collision.links, by name (computed once)
        pair = last.closest_pair
        a, b = (links[pair[0]], links[pair[1]]) if pair else (-1.0, -1.0)
        return (float(last.min_distance_mm), a, b, 1.0 if last.collision_limited else 0.0)

    def _bootstrap(self, q_cur: TimedDoubleSeq, redun_ref: TimedDoubleSeq | None) -> CycleOutput:
        """One start-up cycle: hold the current control points (see the module docs)."""
        self.bootstrap_cycles += 1
        current = self.core.current_values(q_cur)
        if current is None:  # q_cur_in is bad: the cycle rejects it and says why
            return self.core.execute(q_cur, self._placeholder, redun_ref)
        return self.core.execute(q_cur, current[0], redun_ref)

    def _write(self, out: CycleOutput, now: float) -> None:
        if out.q_ref_out is not None:
            self.q_ref_out.write(TimedDoubleSeq(now, out.q_ref_out), now)
        if out.xyzR_out is not None:
            self.xyzR_out.write(TimedDoubleSeq(now, out.xyzR_out), now)
        if out.redun_cur_out is not None:
            self.redun_cur_out.write(TimedDoubleSeq(now, out.redun_cur_out), now)
        self.status_out.write(TimedDoubleSeq(now, out.status_out), now)
        if out.error is not None:
            self._warn(out.error, now)

    def _warn(self, error: str, now: float) -> None:
        self.rejected_cycles += 1
        if now - self._last_warning < self.warn_interval_s:
            self._suppressed += 1
            return
        more = f" ({self._suppressed} more rejected cycles since the last warning)"
        self.logger.warning(
            "t=%.3f s: cycle rejected: %s%s", now, error, more if self._suppressed else ""
        )
        self._last_warning = now
        self._suppressed = 0
