"""Playing back a recorded run: the ``log.mcap`` that ``redundancy run`` writes.

The log's layout is the one of :mod:`redundancy.apps.report.mcap_log` (a rosbag2 MCAP file):
one channel per out-port, topic ``"/<namespace>/<component>/<port>"``,
``std_msgs/msg/Float64MultiArray`` in CDR (the values from byte 20, port units), the stamp as
``log_time`` [ns]; channel metadata ``readers`` names the in-ports the out-port fed; the
planner's phases as JSON in the ``std_msgs/msg/String`` channel ``/<namespace>/Planner/phase``;
the run's metadata (``scenario``, ``control_period_s``) as the metadata record ``run``. Logs of
earlier versions (topics ``"<component>/<port>"``, phases on a JSON channel) play as well.
Topics are matched without their namespace.

What the viewer shows is found by the in-port each channel fed (``readers``), so a log of a
system with other component names plays as well, with the sample system's topics as the
fallback:

========== ========================================= ======================================
shown       channel that fed …                        fallback topic
========== ========================================= ======================================
q_cur       ``RedundancySolutionCore.q_cur_in``       ``SmartPalController/q_cur_out``
xyzR_in     ``RedundancySolutionCore.xyzR_in``        ``TrajectoryCalculation/xyzR_ref_out``
redun_ref   ``RedundancySolutionCore.redun_ref_in``   ``TrajectoryCalculation/redun_ref_out``
q_real      ``SmartPalController.q_cur_in``           ``Simulator/q_cur_out``
xyzR_out, redun_cur, status, q_ref: the out-ports of that name of the core
========== ========================================= ======================================

The original frame O is not a port value; it is recovered at every instant from the vehicle
pose in odometry (``q_cur``) and in O (``redun_cur``): T_odom_O = T_odom_vehicle · T_O_vehicle⁻¹.

Playback runs on the wall clock (play / pause / restart / seek); a replay cannot command
anything (:attr:`ReplaySession.can_command` is False).
"""

from __future__ import annotations

import json
import math
import struct
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from redundancy.apps.report.mcap_log import decode_string, decode_values
from redundancy.arrays import FloatArray
from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.core.types import ReturnID
from redundancy.model import RobotDescription, load_robot

from .geometry import planar_transform
from .session import HISTORY_S, Snapshot, ViewerSession, hand_errors

__all__ = ["ROLES", "Recording", "ReplayError", "ReplaySession", "read_recording"]


ROLES: dict[str, tuple[str | None, str]] = {
    # role: (in-port it fed, fallback topic)
    "q_cur": ("RedundancySolutionCore.q_cur_in", "SmartPalController/q_cur_out"),
    "xyzR_in": ("RedundancySolutionCore.xyzR_in", "TrajectoryCalculation/xyzR_ref_out"),
    "redun_ref": ("RedundancySolutionCore.redun_ref_in", "TrajectoryCalculation/redun_ref_out"),
    "q_real": ("SmartPalController.q_cur_in", "Simulator/q_cur_out"),
    "xyzR_out": (None, "RedundancySolutionCore/xyzR_out"),
    "redun_cur": (None, "RedundancySolutionCore/redun_cur_out"),
    "status": (None, "RedundancySolutionCore/status_out"),
    "q_ref": (None, "RedundancySolutionCore/q_ref_out"),
}
"""How each value the viewer shows is found in a log (module documentation)."""
PHASE_TOPIC = "Planner/phase"
STRING = "std_msgs/msg/String"


class ReplayError(Exception):
    """A log that cannot be played (missing, not MCAP, nothing to show)."""


@dataclass
class Series:
    """The messages of one channel: stamps [s] and values (one row per message)."""

    topic: str
    time: FloatArray
    values: FloatArray

    def at(self, t: float) -> FloatArray | None:
        """The newest value stamped at or before ``t`` (None before the first)."""
        k = int(np.searchsorted(self.time, t, side="right")) - 1
        return None if k < 0 else self.values[k]


@dataclass
class Recording:
    """What a log holds for the viewer: a :class:`Series` per role, the phases
    (start [s], label), the run's metadata, and the time span [s]."""

    path: Path
    series: dict[str, Series]
    phases: list[tuple[float, str]] = field(default_factory=list)
    metadata: dict[str, str] = field(default_factory=dict)
    start_s: float = 0.0
    end_s: float = 0.0


def _relative(topic: str) -> str:
    """``"<component>/<port>"`` of a topic ``"/<namespace>/<component>/<port>"`` (or of an
    earlier version's ``"<component>/<port>"``)."""
    return "/".join(topic.strip("/").split("/")[-2:])


def _phase_label(payload: dict[str, Any]) -> str:
    name = str(payload.get("name", f"phase {payload.get('index', '?')}"))
    mode, kind = payload.get("mode"), payload.get("type")
    if mode is None or kind is None:
        return name
    return f"{name} (mode {mode}, {kind})"


def read_recording(source: str | Path) -> Recording:
    """Read a run's log: ``source`` is its folder (``DIR/log.mcap``) or the ``.mcap`` file."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    path = Path(source)
    if path.is_dir():
        path = path / "log.mcap"
    if not path.is_file():
        raise ReplayError(f"{path}: no such file (expected the log.mcap of `redundancy run`)")
    rows: dict[int, tuple[list[float], list[tuple[float, ...]]]] = {}
    topics: dict[int, str] = {}
    readers: dict[int, list[str]] = {}
    phases: list[tuple[float, str]] = []
    metadata: dict[str, str] = {}
    try:
        with path.open("rb") as stream:
            reader = make_reader(stream)
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                t = message.log_time * 1e-9
                name = _relative(channel.topic)
                if channel.message_encoding == "json":  # logs of earlier versions
                    if name == PHASE_TOPIC:
                        phases.append((t, _phase_label(json.loads(message.data))))
                    continue
                if channel.message_encoding != "cdr":
                    continue
                if schema is not None and schema.name == STRING:
                    if name == PHASE_TOPIC:
                        phases.append((t, _phase_label(json.loads(decode_string(message.data)))))
                    continue
                if channel.id not in rows:
                    rows[channel.id] = ([], [])
                    topics[channel.id] = name
                    text = dict(channel.metadata).get("readers", "")
                    readers[channel.id] = [r.strip() for r in text.split(",") if r.strip()]
                stamps, values = rows[channel.id]
                stamps.append(t)
                values.append(decode_values(message.data))
        with path.open("rb") as stream:
            for record in make_reader(stream).iter_metadata():
                if record.name == "run":
                    metadata.update(record.metadata)
    except (McapError, ValueError, OSError, struct.error) as error:
        raise ReplayError(f"{path}: not a readable MCAP log: {error}") from error
    series: dict[str, Series] = {}
    for role, (fed, fallback) in ROLES.items():
        found = [cid for cid in rows if fed is not None and fed in readers[cid]]
        found = found or [cid for cid in rows if topics[cid] == fallback]
        if not found:
            continue
        cid = found[0]
        stamps, values = rows[cid]
        lengths = {len(v) for v in values}
        if len(lengths) != 1:
            continue  # a channel whose messages change length is not a port of known layout
        series[role] = Series(topics[cid], np.array(stamps), np.array(values, dtype=np.float64))
    if "q_cur" not in series and "xyzR_out" not in series:
        raise ReplayError(
            f"{path}: no robot state in the log (channels: {sorted(topics.values())})"
        )
    starts = [s.time[0] for s in series.values() if len(s.time)]
    ends = [s.time[-1] for s in series.values() if len(s.time)]
    return Recording(path, series, phases, metadata, min(starts), max(ends))


def _robot_of(recording: Recording) -> RobotDescription:
    """The robot a log was written for (its metadata ``robot_file``), else the default one."""
    path = recording.metadata.get("robot_file", "")
    if path and Path(path).is_file():
        return load_robot(path)
    return load_robot()


class ReplaySession(ViewerSession):
    """Plays a :class:`Recording` on the wall clock (see the module documentation)."""

    kind = "replay"
    can_command = False

    def __init__(
        self,
        source: str | Path,
        robot: RobotDescription | None = None,
        playing: bool = True,
        speed: float = 1.0,
    ) -> None:
        self.recording = read_recording(source)
        rec = self.recording
        self.robot = robot if robot is not None else _robot_of(rec)
        period = rec.metadata.get("control_period_s")
        try:
            self.period_s = float(period) if period is not None else 0.01
        except ValueError:
            self.period_s = 0.01
        scenario = Path(rec.metadata.get("scenario", "")).stem or "run"
        self.title = f"{self.robot.name} replay · {scenario} · {rec.path}"
        self.speed = speed
        self._lock = threading.Lock()
        self._position = rec.start_s
        self._anchor: float | None = None  # wall clock when playing started, None when paused
        self._playing_at_start = playing
        ports = port_catalog(self.robot).ports(ComponentType.CORE)
        self._layout_xyzr = ports["xyzR_out"]
        self._layout_redun = ports["redun_cur_out"]
        r = self.robot
        self._q_vehicle = [r.index(n) for n in r.base_names]
        self._q_scale = [r.slots[i].to_si for i in self._q_vehicle]
        self._r_vehicle = [self._layout_redun.index(n) for n in r.base_names]
        self._r_scale = [float(self._layout_redun.scale_to_si[i]) for i in self._r_vehicle]
        self._errors = self._tracking_errors()

    def _tracking_errors(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        s = self.recording.series
        out, target = s.get("xyzR_out"), s.get("xyzR_in")
        if out is None or target is None:
            return (np.zeros(0), np.zeros(0), np.zeros(0))
        right, left = np.full(len(out.time), math.nan), np.full(len(out.time), math.nan)
        for k, t in enumerate(out.time):
            right[k], left[k] = hand_errors(self._layout_xyzr, target.at(t), out.values[k])
        return (out.time.copy(), right, left)

    # ------------------------------------------------------------------ clock
    @property
    def duration_s(self) -> float:
        return self.recording.end_s - self.recording.start_s

    def _now(self) -> float:
        rec = self.recording
        t = self._position
        if self._anchor is not None:
            t += (time.monotonic() - self._anchor) * self.speed
        if t >= rec.end_s:
            t = rec.end_s
        return t

    def start(self) -> None:
        if self._playing_at_start:
            self.play()

    def close(self) -> None:
        self.pause()

    def play(self) -> None:
        with self._lock:
            if self._anchor is None:
                if self._now() >= self.recording.end_s:
                    self._position = self.recording.start_s
                self._anchor = time.monotonic()

    def pause(self) -> None:
        with self._lock:
            self._position = self._now()
            self._anchor = None

    def restart(self) -> None:
        with self._lock:
            self._position = self.recording.start_s
            if self._anchor is not None:
                self._anchor = time.monotonic()

    def seek(self, time_s: float) -> None:
        rec = self.recording
        with self._lock:
            self._position = min(rec.end_s, max(rec.start_s, rec.start_s + float(time_s)))
            if self._anchor is not None:
                self._anchor = time.monotonic()

    # ------------------------------------------------------------------ reading
    def _original_frame(
        self, q: FloatArray | None, redun: FloatArray | None
    ) -> tuple[float, float, float]:
        if q is None or redun is None:
            return (0.0, 0.0, 0.0)
        odom = [float(q[i]) * f for i, f in zip(self._q_vehicle, self._q_scale, strict=True)]
        in_O = [float(redun[i]) * f for i, f in zip(self._r_vehicle, self._r_scale, strict=True)]
        T = planar_transform(*odom) @ np.linalg.inv(planar_transform(*in_O))
        return (float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0]))

    def snapshot(self) -> Snapshot:
        with self._lock:
            t = self._now()
            playing = self._anchor is not None and t < self.recording.end_s
        rec = self.recording

        def at(role: str) -> FloatArray | None:
            series = rec.series.get(role)
            value = None if series is None else series.at(t)
            return None if value is None else value.copy()

        q_cur, redun_cur = at("q_cur"), at("redun_cur")
        phase = ""
        for start, label in rec.phases:
            if start <= t + 1e-9:
                phase = label
        finished = t >= rec.end_s
        return Snapshot(
            time_s=t - rec.start_s,
            q_cur=q_cur,
            q_real=at("q_real"),
            q_ref=at("q_ref"),
            xyzR_in=at("xyzR_in"),
            xyzR_out=at("xyzR_out"),
            redun_ref=at("redun_ref"),
            redun_cur=redun_cur,
            status=at("status"),
            frame_O=self._original_frame(q_cur, redun_cur),
            core=None,
            playing=playing,
            phase=(phase or "start-up") + (" · end of the log" if finished else ""),
            scenario_s=t - rec.start_s,
            finished=finished,
        )

    def history(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        with self._lock:
            t = self._now()
        times, right, left = self._errors
        lo = int(np.searchsorted(times, t - HISTORY_S, side="left"))
        hi = int(np.searchsorted(times, t, side="right"))
        start = self.recording.start_s
        return (times[lo:hi] - start, right[lo:hi], left[lo:hi])

    # ------------------------------------------------------------------ commanding
    def call(self, operation: str, *args: object) -> ReturnID:
        return ReturnID(-1, f"{operation}: a replay is read-only")

    def set_teleoperation(self, enabled: bool) -> None:
        """A replay cannot be teleoperated (ignored)."""

    def set_hand_target(self, arm: int, pose_in_O: FloatArray) -> None:
        """Ignored in a replay."""

    def set_redundant_override(self, enabled: bool) -> None:
        """Ignored in a replay."""

    def set_redundant_targets(self, values: FloatArray) -> None:
        """Ignored in a replay."""
