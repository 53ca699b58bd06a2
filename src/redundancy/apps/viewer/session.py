"""What the viewer talks to: a :class:`ViewerSession`, and what it reads from one.

The scene and the operator panel never touch components, ports or files. They read a
:class:`Snapshot` (the latest port values, in port units: mm and degree) and the tracking-error
history, and they act through the session's methods: a service operation of ``toRedundancy``,
teleoperation targets, play / pause / restart. Three sessions exist:

* :class:`~redundancy.apps.viewer.inproc.SampleSystemSession` — the sample system in this
  process (as ``redundancy run`` builds it), stepped in real time;
* :class:`~redundancy.apps.viewer.inproc.CoreOnlySession` — the core alone in a closed loop
  (``--core-only``), the fallback without MuJoCo and the sample components;
* :class:`~redundancy.apps.viewer.replay.ReplaySession` — a recorded run (``log.mcap``);
* :class:`~redundancy.apps.viewer.remote.RemoteSystemSession` — a sample system running in
  other processes (``--distributed``): the latest values of the subscribed DDS topics in
  :meth:`ViewerSession.snapshot`, the service through the transport's request/reply in
  :meth:`ViewerSession.call`; no teleoperation and no play / pause / restart
  (:attr:`ViewerSession.can_teleoperate`, :attr:`ViewerSession.can_control_run`).

:class:`TargetOverride` is the teleoperation logic the in-process sessions share: it passes the
scenario's targets through, or replaces them by the operator's, and when the operator lets go
blends back to the scenario's targets (quintic time law) so that ``xyzR_in`` never jumps.
"""

from __future__ import annotations

import abc
import logging
import math
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from redundancy.arrays import FloatArray
from redundancy.components.quintic import quintic_blend
from redundancy.core.types import LimitValue, ReturnID
from redundancy.model import RobotDescription
from redundancy.model.ports import PortLayout

__all__ = [
    "HANDBACK_S",
    "HISTORY_S",
    "OPERATIONS",
    "CoreState",
    "History",
    "RealTimeStepper",
    "Snapshot",
    "TargetOverride",
    "ViewerSession",
    "blend_hand_poses",
    "hand_errors",
]

logger = logging.getLogger("redundancy.viewer")

OPERATIONS = (
    "select_mode",
    "select_redundancy",
    "set_control_point_offset",
    "set_redundant_axes_limit",
    "reset_original_frame",
)
"""The five operations of ``RedundancyConfig`` (Python names; spec §2)."""

HANDBACK_S = 1.0
"""When the operator lets go, the targets blend back to the scenario's over this time [s]."""
HISTORY_S = 10.0
"""The tracking-error history covers this much of the latest time [s]."""


@dataclass(frozen=True)
class CoreState:
    """The service state of the core: what the five operations set."""

    mode: int
    type: int
    hold_other_arm: bool
    redundancy: dict[str, bool]
    """Which redundant axes mode 0 may use, by axis name (``robot.redundant_names``)."""
    limits: dict[str, LimitValue]
    """The redundant axes' ranges by axis name, port units."""
    original_frame: tuple[float, float, float]
    """O in the odometry frame: x, y [m], θ [rad]."""


@dataclass(frozen=True)
class Snapshot:
    """The latest values, port units (mm, degree) unless said otherwise; None = not yet known.

    ``q_cur``: virtual model (``q_cur_in``, 23); ``q_real``: real model (simulator's
    ``q_cur_out``, rad) or None; ``xyzR_in`` / ``xyzR_out``: control-point targets / current
    control points in O (24); ``redun_ref`` / ``redun_cur``: redundant axes (8); ``status``:
    ``status_out`` (converged, σmin/σmax); ``frame_O``: O in the odometry frame (x, y [m],
    θ [rad])."""

    time_s: float
    q_cur: FloatArray | None = None
    q_real: FloatArray | None = None
    q_ref: FloatArray | None = None
    xyzR_in: FloatArray | None = None
    xyzR_out: FloatArray | None = None
    redun_ref: FloatArray | None = None
    redun_cur: FloatArray | None = None
    status: FloatArray | None = None
    frame_O: tuple[float, float, float] = (0.0, 0.0, 0.0)
    core: CoreState | None = None
    playing: bool = False
    phase: str = ""
    scenario_s: float | None = None
    finished: bool = False
    teleoperating: bool = False
    redundant_override: bool = False
    rejected: str | None = None
    """Why the core rejected its latest inputs (None when it accepted them)."""
    problems: tuple[str, ...] = ()
    """Components in ERROR and similar, for the status readout."""


@dataclass
class History:
    """Tracking error over the latest :data:`HISTORY_S`: time [s], and per hand the distance
    between target and control point [mm] (NaN while the hand has no target)."""

    length: int
    time: deque[float] = field(default_factory=deque)
    right_mm: deque[float] = field(default_factory=deque)
    left_mm: deque[float] = field(default_factory=deque)

    def __post_init__(self) -> None:
        self.time = deque(maxlen=self.length)
        self.right_mm = deque(maxlen=self.length)
        self.left_mm = deque(maxlen=self.length)

    def append(self, t: float, errors: tuple[float, float]) -> None:
        self.time.append(t)
        self.right_mm.append(errors[0])
        self.left_mm.append(errors[1])

    def clear(self) -> None:
        self.time.clear()
        self.right_mm.clear()
        self.left_mm.clear()

    def arrays(self, stride: int = 1) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(time, right, left) as arrays, every ``stride``-th sample (the newest included)."""
        t = np.array(self.time, dtype=np.float64)
        r = np.array(self.right_mm, dtype=np.float64)
        left = np.array(self.left_mm, dtype=np.float64)
        if stride > 1 and len(t):
            keep = np.arange(len(t) - 1, -1, -stride)[::-1]
            return t[keep], r[keep], left[keep]
        return t, r, left


def hand_errors(
    layout: PortLayout, target: FloatArray | None, current: FloatArray | None
) -> tuple[float, float]:
    """Distance between target and current control point of each hand [mm] (NaN if unknown)."""
    if target is None or current is None:
        return (math.nan, math.nan)
    index = layout.position_index
    d = np.linalg.norm(target[index] - current[index], axis=1)
    return (float(d[0]), float(d[1]))


def blend_hand_poses(layout: PortLayout, a: FloatArray, b: FloatArray, s: float) -> FloatArray:
    """The hand poses ``a`` → ``b`` (xyzR values) at ``s`` ∈ [0, 1]: positions linearly,
    rotations along the geodesic R_a · exp(s · log(R_aᵀ R_b))."""
    out = np.array(b, dtype=np.float64)
    for pos, rot in zip(layout.position_index, layout.rotation_index, strict=True):
        out[pos] = a[pos] + s * (b[pos] - a[pos])
        Ra, Rb = a[rot].reshape(3, 3), b[rot].reshape(3, 3)
        rel = Rotation.from_matrix(Ra.T @ Rb).as_rotvec()
        R = Ra @ Rotation.from_rotvec(s * rel).as_matrix()
        out[rot] = np.asarray(R, dtype=np.float64).reshape(9)
    return out


class TargetOverride:
    """One target port (``xyzR_in`` or ``redun_ref_in``): the scenario's value, or the
    operator's while :attr:`active`, with a blend back when the operator lets go.

    ``blend(a, b, s)`` interpolates two port values (poses: geodesic; axes: linear)."""

    def __init__(
        self, blend: Callable[[FloatArray, FloatArray, float], FloatArray], handback_s: float
    ) -> None:
        self._blend = blend
        self.handback_s = handback_s
        self.active = False
        self.value: FloatArray | None = None
        self.last: FloatArray | None = None
        self._from: FloatArray | None = None
        self._since = 0.0

    def start(self, initial: FloatArray | None) -> None:
        """The operator takes over, starting from ``initial`` (port values)."""
        if not self.active:
            self.active = True
            self._from = None
            start = initial if initial is not None else self.last
            self.value = None if start is None else np.array(start, dtype=np.float64)

    def stop(self, now: float) -> None:
        """The operator lets go: blend from the last output back to the scenario's values."""
        if self.active:
            self.active = False
            self._from = None if self.last is None else self.last.copy()
            self._since = now

    def switch(self, enabled: bool, initial: FloatArray | None, now: float) -> None:
        """:meth:`start` from ``initial`` when ``enabled``, else :meth:`stop` at ``now`` [s]."""
        if enabled:
            self.start(initial)
        else:
            self.stop(now)

    def set(self, value: FloatArray) -> None:
        """The operator's value (used while :attr:`active`)."""
        self.value = np.array(value, dtype=np.float64)

    def output(self, upstream: FloatArray | None, now: float) -> FloatArray | None:
        """The port value for this cycle (None: write nothing)."""
        if self.active and self.value is not None:
            out: FloatArray | None = self.value
        elif self._from is not None and upstream is not None:
            s = (now - self._since) / self.handback_s if self.handback_s > 0 else 1.0
            if s >= 1.0:
                self._from = None
                out = upstream
            else:
                out = self._blend(self._from, upstream, quintic_blend(s))
        else:
            out = upstream
        if out is not None:
            self.last = out
        return out


class ViewerSession(abc.ABC):
    """What the viewer reads and commands (see the module documentation).

    Attributes: ``robot`` (the description), ``kind`` ("inproc", "core-only", "replay",
    "distributed"), ``title`` (for the page), ``can_command`` (service calls and
    teleoperation possible), ``can_teleoperate`` (the hand gizmos and the redundant-axis
    sliders, with ``can_command``), ``can_control_run`` (play / pause / restart),
    ``teleoperation_note`` / ``run_note`` (shown in the panel when those are off: why),
    ``period_s`` (control period [s])."""

    robot: RobotDescription
    kind: str = ""
    title: str = ""
    can_command: bool = True
    can_teleoperate: bool = True
    can_control_run: bool = True
    teleoperation_note: str = ""
    run_note: str = ""
    period_s: float = 0.01

    # ------------------------------------------------------------------ lifecycle
    @abc.abstractmethod
    def start(self) -> None:
        """Start stepping (or playing back) in the background."""

    @abc.abstractmethod
    def close(self) -> None:
        """Stop the background work; the session cannot be restarted afterwards."""

    # ------------------------------------------------------------------ reading
    @abc.abstractmethod
    def snapshot(self) -> Snapshot:
        """The latest values (a consistent copy)."""

    @abc.abstractmethod
    def history(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Tracking error over the latest :data:`HISTORY_S`: (time [s], right [mm], left [mm])."""

    # ------------------------------------------------------------------ commanding
    @abc.abstractmethod
    def call(self, operation: str, *args: object) -> ReturnID:
        """Call a ``toRedundancy`` operation (:data:`OPERATIONS`; port units) and return its
        :class:`ReturnID`. Never raises: a failure is a ReturnID with a non-zero id."""

    @abc.abstractmethod
    def set_teleoperation(self, enabled: bool) -> None:
        """Feed ``xyzR_in`` from the operator's hand targets (True) or from the scenario."""

    @abc.abstractmethod
    def set_hand_target(self, arm: int, pose_in_O: FloatArray) -> None:
        """The operator's target of ``arm`` (0 right, 1 left): 4×4 in O, metres."""

    @abc.abstractmethod
    def set_redundant_override(self, enabled: bool) -> None:
        """Feed ``redun_ref_in`` from the operator's values (True) or from the scenario."""

    @abc.abstractmethod
    def set_redundant_targets(self, values: FloatArray) -> None:
        """The operator's ``redun_ref_in`` (8 values, port units)."""

    @abc.abstractmethod
    def play(self) -> None:
        """Run (in real time)."""

    @abc.abstractmethod
    def pause(self) -> None:
        """Stop the clock: nothing moves until :meth:`play`."""

    @abc.abstractmethod
    def restart(self) -> None:
        """Start the scenario (or the replay) again from its beginning."""

    def seek(self, time_s: float) -> None:  # noqa: B027  (optional: replay only)
        """Jump to ``time_s`` (replays only; others ignore it)."""

    @property
    def duration_s(self) -> float | None:
        """Length of a replay [s]; None for a live session."""
        return None


class RealTimeStepper:
    """Calls ``step()`` at ``period_s`` of wall time in a background thread while playing,
    like :class:`~redundancy.rtc.RealTimeExecutionContext`: steps that fall more than
    ``max_lag_s`` behind are dropped (the schedule restarts) instead of run in a burst.

    ``lock`` is held around every step; take it to act between two steps."""

    def __init__(
        self,
        step: Callable[[], None],
        period_s: float,
        lock: threading.RLock,
        name: str = "viewer-stepper",
        max_lag_s: float = 0.1,
    ) -> None:
        self._step = step
        self.period_s = period_s
        self.lock = lock
        self.max_lag_s = max_lag_s
        self._playing = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.steps = 0
        self.dropped_s = 0.0
        self.failure: str | None = None

    @property
    def playing(self) -> bool:
        return self._playing.is_set()

    def start(self, playing: bool = True) -> None:
        if playing:
            self._playing.set()
        self._thread.start()

    def play(self) -> None:
        self._playing.set()

    def pause(self) -> None:
        self._playing.clear()

    def stop(self) -> None:
        self._stop.set()
        self._playing.set()  # wake a paused loop
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=5.0)

    def _run(self) -> None:
        period = self.period_s
        while not self._stop.is_set():
            if not self._playing.wait(timeout=0.1):
                continue
            anchor, done = time.monotonic(), 0
            while self._playing.is_set() and not self._stop.is_set():
                due = math.floor((time.monotonic() - anchor) / period) + 1
                if (due - done) * period > self.max_lag_s:  # too late: restart the schedule
                    self.dropped_s += (due - done - 1) * period
                    anchor, done, due = time.monotonic(), 0, 1
                while done < due and not self._stop.is_set():
                    try:
                        with self.lock:
                            self._step()
                    except Exception as error:  # a bug in a session: report, stop stepping
                        logger.exception("viewer: stepping failed")
                        self.failure = f"{type(error).__name__}: {error}"
                        self._playing.clear()
                        break
                    done += 1
                    self.steps += 1
                wait = anchor + done * period - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
