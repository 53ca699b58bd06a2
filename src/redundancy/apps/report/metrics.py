"""The per-phase figures of a run: tracking error, hold drift, convergence, limit violations.

The definitions (also in ``docs/sample-system.md``), for the cycles of one phase (from the
cycle its planner phase starts to the cycle before the next one starts):

* **controlled quantities** of a cycle follow the core's state in that cycle (mode, type T,
  HOLD): the control points of T in modes 0 and 2 (against the trajectory's ``xyzR_ref_out``,
  which is the core's ``xyzR_in``), and in modes 1 and 2 the redundant axes of T — vehicle x, y,
  θ, waist ry and T's elbow angles — against ``redun_ref_out`` (the core's ``redun_ref_in``).
  Errors: the distance of the positions [mm] (vehicle: of (x, y)); the rotation angle of
  R_refᵀ·R [deg]; the difference of each redundant angle [deg] (of the elbow angles ψ modulo
  360°; vehicle θ is not wrapped: a full turn is an error).
* **held control points**: the other arm in mode 0 with HOLD (function 3), the control points
  of T in mode 1 (function 4). Their *drift* is the distance [mm] and rotation angle [deg] of
  the control point, in the odometry frame, from its pose at the first cycle of the hold (the
  phase's first cycle, or the cycle the core's state changed).
* **at rest**: the references (``xyzR_ref_out`` and ``redun_ref_out``) no longer change: from
  the cycle of their last change in the phase to its end (``rest_s`` long). The **final
  window** is the phase's last :data:`FINAL_WINDOW_S`; it must lie at rest (the motion must be
  over before the phase ends).
* ``max_tracking_error_*``: the largest error of the controlled quantities in the final
  window: the spec's tolerances hold at rest, once the loop has converged.
  ``settle_time_s``: from the references' last change to the cycle after which every
  controlled error stays within tolerance (None if never). ``max_moving_error_*``: the largest
  error over the whole phase, lag of the loop included (the core's command reaches the
  simulator two cycles later).
* ``max_hold_drift_*`` over the whole phase (spec: ≤ 0.5 mm while moving), ``rest_hold_drift_*``
  over the final window (spec: within the convergence tolerance).
* ``converged_fraction``: the share of the phase's cycles with ``status_out[0] == 1``.
* ``limit_violations``: (cycle, coordinate) pairs where ``q_ref_out`` lies outside the robot
  model's range of an active coordinate, or moved faster than its velocity limit since the
  previous cycle's ``q_ref_out`` (what the robot is asked to do; vehicle x, y: the norm of the
  planar speed, ranges in the odometry frame). Tolerance 1e-9 (SI) on ranges, 1e-6 relative
  on speeds.
* ``min_distance_mm``: the smallest self-collision distance of the robot's collision pairs
  over the phase (the core's ``state_out``; None without collision pairs).
* ``passed``: the final window is at rest, its tracking error is within the core's
  convergence tolerance (0.1 mm, 0.01°), the held control points drifted at most 0.5 mm over
  the phase and at most the convergence tolerance in the final window, no limit violation,
  no rejected cycle, and the robot kept clear of itself: its smallest self-collision distance
  at least the core's ``collision_safe_distance`` − 1 mm (19 mm).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from redundancy.arrays import BoolArray, FloatArray
from redundancy.core import CoreConfig, Mode, RightLeft
from redundancy.model import RobotDescription
from redundancy.model.ports import PortLayout

__all__ = [
    "FINAL_WINDOW_S",
    "HOLD_MOVING_TOLERANCE_MM",
    "CycleErrors",
    "PhaseInfo",
    "PhaseResult",
    "RunData",
    "Tolerances",
    "cycle_errors",
    "evaluate_phases",
    "rotation_angle_deg",
]


FINAL_WINDOW_S = 0.1
"""The final part of a phase where the tracking tolerances are checked [s]."""
HOLD_MOVING_TOLERANCE_MM = 0.5
"""Spec Part B: a held control point drifts at most this much while the robot moves [mm]."""
_REFERENCE_STILL = 1e-9  # port units: a reference that changed by less has not moved
_RANGE_TOLERANCE = 1e-9  # SI
_SPEED_TOLERANCE = 1e-6  # relative


@dataclass(frozen=True)
class Tolerances:
    """What ``passed`` requires (port units)."""

    position_mm: float
    angle_deg: float
    hold_moving_mm: float = HOLD_MOVING_TOLERANCE_MM
    min_distance_mm: float = 19.0  # the core's d_safe − 1 mm

    @classmethod
    def of_core(cls, config: CoreConfig | None = None) -> Tolerances:
        """The core's convergence tolerances (spec Part B: 0.1 mm, 0.01°)."""
        c = config if config is not None else CoreConfig()
        return cls(
            position_mm=c.position_tolerance * 1e3,
            angle_deg=math.degrees(c.angle_tolerance),
            min_distance_mm=c.collision_safe_distance * 1e3 - 1.0,
        )


@dataclass(frozen=True)
class PhaseInfo:
    """A planner phase: ``name``, motion ``function`` (1–5, or None), ``type`` (RIGHT, LEFT,
    DUAL), ``mode`` (0, 1, 2) and the time it started [s]."""

    name: str
    function: int | None
    type: str
    mode: int
    start_s: float


@dataclass
class PhaseResult:
    """The figures of one phase (see the module documentation); ``None``: not applicable."""

    name: str
    function: int | None
    type: str
    mode: int
    max_tracking_error_mm: float | None
    max_tracking_error_deg: float | None
    max_hold_drift_mm: float | None
    converged_fraction: float
    limit_violations: int
    passed: bool
    start_s: float
    end_s: float
    rest_s: float
    settle_time_s: float | None
    max_moving_error_mm: float | None
    max_moving_error_deg: float | None
    max_hold_drift_deg: float | None
    rest_hold_drift_mm: float | None
    rest_hold_drift_deg: float | None
    rejected_cycles: int
    failures: list[str] = field(default_factory=list)
    min_distance_mm: float | None = None

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (floats rounded to 1 nm / 1e-6 degree)."""
        out = asdict(self)
        for key, value in out.items():
            if isinstance(value, float):
                out[key] = round(value, 6)
        return out


@dataclass(frozen=True)
class RunData:
    """Per-cycle arrays of a run, port units (mm, degree) unless stated.

    Attributes:
        time: cycle times [s], (N,).
        phase: index into the phase list of each cycle, −1 before the first, (N,).
        core_state: the core's (mode, type, HOLD) in each cycle, (N, 3).
        xyzr_out, xyzr_ref: control points and their targets, (N, 24).
        redun_cur, redun_ref: redundant axes and their targets, (N, 8).
        q_ref: the core's commands, (N, 23) (NaN before the first).
        status: ``status_out``, (N, 2).
        rejected: 1.0 where the core rejected the cycle's inputs, (N, 1).
        frame: the original frame O in the odometry frame (x [m], y [m], θ [rad]), (N, 3).
        min_distance: the smallest self-collision distance of each cycle [mm], (N,) (empty:
            not recorded; inf: no collision pairs).
    """

    time: FloatArray
    phase: npt.NDArray[np.int64]
    core_state: FloatArray
    xyzr_out: FloatArray
    xyzr_ref: FloatArray
    redun_cur: FloatArray
    redun_ref: FloatArray
    q_ref: FloatArray
    status: FloatArray
    rejected: FloatArray
    frame: FloatArray
    min_distance: FloatArray = field(default_factory=lambda: np.zeros(0))


# ------------------------------------------------------------------------------ geometry
def _rotations(xyzr: FloatArray, layout: PortLayout, arm: int) -> FloatArray:
    return xyzr[:, layout.rotation_index[arm]].reshape(-1, 3, 3)


def rotation_angle_deg(a: FloatArray, b: FloatArray) -> FloatArray:
    """Rotation angle of aᵀ·b [deg] for stacks of 3×3 rotations (NaN-safe)."""
    relative = np.einsum("nji,njk->nik", a, b)
    trace = np.trace(relative, axis1=1, axis2=2)
    skew = relative - relative.transpose(0, 2, 1)
    sine = 0.5 * np.linalg.norm(skew.reshape(-1, 9), axis=1) / math.sqrt(2.0)
    angle: FloatArray = np.degrees(np.arctan2(sine, 0.5 * (trace - 1.0)))
    return angle


def _in_odometry(
    xyzr: FloatArray, frame: FloatArray, layout: PortLayout, arm: int
) -> tuple[FloatArray, FloatArray]:
    """Positions [mm] (N, 3) and rotations (N, 3, 3) of one control point in odometry."""
    c, s = np.cos(frame[:, 2]), np.sin(frame[:, 2])
    rz = np.zeros((len(frame), 3, 3))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, -s, s, c, 1.0
    p = xyzr[:, layout.position_index[arm]]
    position = np.einsum("nij,nj->ni", rz, p)
    position[:, 0] += frame[:, 0] * 1e3
    position[:, 1] += frame[:, 1] * 1e3
    return position, np.einsum("nij,njk->nik", rz, _rotations(xyzr, layout, arm))


def _wrap_deg(x: FloatArray) -> FloatArray:
    return (x + 180.0) % 360.0 - 180.0


# ------------------------------------------------------------------------------- masks
def _arms_of(kind: float) -> tuple[int, ...]:
    t = RightLeft(int(kind))
    return (0, 1) if t == RightLeft.DUAL else (int(t),)


def _cycle_roles(state: FloatArray) -> tuple[BoolArray, BoolArray, BoolArray, FloatArray]:
    """Per cycle and arm: tracked control point, held control point, arm in T; per cycle:
    redundant axes tracked. Shapes (N, 2), (N, 2), (N,), (N, 2)."""
    clean = np.nan_to_num(state, nan=-1.0)
    kinds, inverse = np.unique(clean, axis=0, return_inverse=True)
    roles = np.zeros((len(kinds), 7))  # tracked ×2, held ×2, redundant, in T ×2
    for k, (mode_value, kind, hold) in enumerate(kinds):
        if mode_value < 0:
            continue
        mode = Mode(int(mode_value))
        arms = list(_arms_of(kind))
        others = [a for a in (0, 1) if a not in arms]
        roles[k, [5 + a for a in arms]] = 1.0
        if mode == Mode.CP:
            roles[k, arms] = 1.0
            if hold > 0.5:
                roles[k, [2 + a for a in others]] = 1.0
        elif mode == Mode.REDUNDANT:
            roles[k, [2 + a for a in arms]] = 1.0
            roles[k, 4] = 1.0
        else:
            roles[k, arms] = 1.0
            roles[k, 4] = 1.0
    per_cycle = roles[inverse.reshape(-1)] > 0.5
    return per_cycle[:, 0:2], per_cycle[:, 2:4], per_cycle[:, 4], per_cycle[:, 5:7].astype(float)


def _redundant_errors(
    data: RunData, robot: RobotDescription, arms_per_cycle: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Errors of the redundant axes of T: the largest translation error [mm] (the base's (x, y)
    distance; prismatic torso axes), (N,); the largest angle error among the other moving axes
    (θ, revolute torso axes; SmartPal5: θ, waist ry) and T's elbows [deg], (N,)."""
    idx = {a.name: a.index for a in robot.redundant}
    err = data.redun_cur - data.redun_ref
    n = len(data.redun_cur)
    base = robot.base_names
    moving = [robot.redundant[idx[name]] for name in robot.redundant_coordinates]
    lengths = [np.abs(err[:, a.index]) for a in moving if a.unit == "mm" and a.name not in base]
    if base:
        lengths.append(np.hypot(err[:, idx[base[0]]], err[:, idx[base[1]]]))
    mm = np.max(np.stack(lengths), axis=0) if lengths else np.zeros(n)
    angles = [np.abs(err[:, a.index]) for a in moving if a.unit == "deg"]  # unwrapped
    for k, arm in enumerate(robot.arms):
        if f"{arm}_elbow" in idx:
            elbow = np.abs(_wrap_deg(err[:, idx[f"{arm}_elbow"]]))
            angles.append(np.where(arms_per_cycle[:, k] > 0.5, elbow, 0.0))
    return mm, (np.max(np.stack(angles), axis=0) if angles else np.zeros(n))


def _rest_start(data: RunData, start: int, stop: int) -> int:
    """The cycle (absolute index) from which the references stay still until ``stop``."""
    refs = np.concatenate(
        (np.nan_to_num(data.xyzr_ref[start:stop]), np.nan_to_num(data.redun_ref[start:stop])),
        axis=1,
    )
    moved = np.flatnonzero(np.any(np.abs(np.diff(refs, axis=0)) > _REFERENCE_STILL, axis=1))
    return start + (int(moved[-1]) + 1 if moved.size else 0)


def _settle_time(within: BoolArray, rest: int, stop: int, period_s: float) -> float | None:
    """From ``rest`` to the cycle after which ``within`` stays true until ``stop`` [s]."""
    outside = np.flatnonzero(~within[rest:stop])
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    return None if rest + last + 1 >= stop else (last + 1) * period_s


def _limit_violations(q_ref: FloatArray, robot: RobotDescription, period_s: float) -> FloatArray:
    """Violations per cycle, (N,): coordinates outside their range or too fast."""
    lower, upper, velocity = robot.active_limits
    active = list(robot.active)
    q = q_ref[:, active] * robot.to_si[active]
    finite = np.isfinite(q)
    outside = finite & ((q < lower - _RANGE_TOLERANCE) | (q > upper + _RANGE_TOLERANCE))
    count = outside.sum(axis=1).astype(float)
    step = np.zeros_like(q)
    step[1:] = np.abs(np.diff(q, axis=0))
    step = np.nan_to_num(step)
    too_fast = step > velocity * period_s * (1.0 + _SPEED_TOLERANCE)
    if robot.vehicle is None:  # a fixed base: no planar step
        return np.asarray(count + too_fast.sum(axis=1))
    vx, vy, _ = robot.active_vehicle
    too_fast[:, [vx, vy]] = False
    planar = np.hypot(step[:, vx], step[:, vy])
    planar_fast = planar > velocity[vx] * period_s * (1.0 + _SPEED_TOLERANCE)
    return np.asarray(count + too_fast.sum(axis=1) + planar_fast)


def _max(values: FloatArray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None


# ------------------------------------------------------------------------------- phases
@dataclass(frozen=True)
class CycleErrors:
    """The errors of every cycle (see the module documentation); NaN where not applicable.

    Attributes:
        hand_mm, hand_deg: (N, 2) position [mm] and rotation [deg] error of each control point
            under CP control (arm order of the layout: right, left).
        axes_mm, axes_deg: (N,) error of the redundant axes of T in modes 1 and 2: vehicle
            (x, y) distance [mm], largest angle error [deg].
        drift_mm, drift_deg: (N, 2) drift of each held control point from the pose at the
            start of its hold, in the odometry frame [mm], [deg].
    """

    hand_mm: FloatArray
    hand_deg: FloatArray
    axes_mm: FloatArray
    axes_deg: FloatArray
    drift_mm: FloatArray
    drift_deg: FloatArray

    @property
    def tracking_mm(self) -> FloatArray:
        """Largest position error of the controlled quantities per cycle [mm], (N,)."""
        return np.asarray(np.fmax(np.fmax(self.hand_mm[:, 0], self.hand_mm[:, 1]), self.axes_mm))

    @property
    def tracking_deg(self) -> FloatArray:
        """Largest angle error of the controlled quantities per cycle [deg], (N,)."""
        return np.asarray(np.fmax(np.fmax(self.hand_deg[:, 0], self.hand_deg[:, 1]), self.axes_deg))


def cycle_errors(data: RunData, robot: RobotDescription, layout: PortLayout) -> CycleErrors:
    """The per-cycle errors of a run; ``layout`` is the hand-pose layout (``xyzR_out``)."""
    tracked, held, redundant, arms_per_cycle = _cycle_roles(data.core_state)
    red_mm, red_deg = _redundant_errors(data, robot, arms_per_cycle)
    n = len(data.time)
    hand_mm, hand_deg = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    drift_mm, drift_deg = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    # a hold starts at a phase's first cycle and wherever the core's state changes
    state = np.column_stack((data.phase, np.nan_to_num(data.core_state, nan=-1.0)))
    changed = np.ones(n, dtype=bool)
    changed[1:] = np.any(state[1:] != state[:-1], axis=1)
    hold_start = np.maximum.accumulate(np.where(changed, np.arange(n), 0))
    for arm in range(2):
        p = layout.position_index[arm]
        distance = np.linalg.norm(data.xyzr_out[:, p] - data.xyzr_ref[:, p], axis=1)
        angle = rotation_angle_deg(
            _rotations(data.xyzr_ref, layout, arm), _rotations(data.xyzr_out, layout, arm)
        )
        hand_mm[:, arm] = np.where(tracked[:, arm], distance, np.nan)
        hand_deg[:, arm] = np.where(tracked[:, arm], angle, np.nan)
        if held[:, arm].any():
            position, rotation = _in_odometry(data.xyzr_out, data.frame, layout, arm)
            mm = np.linalg.norm(position - position[hold_start], axis=1)
            deg = rotation_angle_deg(rotation[hold_start], rotation)
            drift_mm[:, arm] = np.where(held[:, arm], mm, np.nan)
            drift_deg[:, arm] = np.where(held[:, arm], deg, np.nan)
    return CycleErrors(
        hand_mm=hand_mm,
        hand_deg=hand_deg,
        axes_mm=np.where(redundant, red_mm, np.nan),
        axes_deg=np.where(redundant, red_deg, np.nan),
        drift_mm=drift_mm,
        drift_deg=drift_deg,
    )


def evaluate_phases(
    data: RunData,
    phases: list[PhaseInfo],
    robot: RobotDescription,
    layout: PortLayout,
    period_s: float,
    tolerances: Tolerances,
    errors: CycleErrors | None = None,
) -> list[PhaseResult]:
    """The figures of every phase (see the module documentation). ``layout`` is the hand-pose
    layout (``xyzR_out``); ``period_s`` the control period [s]; ``errors`` those of
    :func:`cycle_errors` (computed if not given)."""
    if errors is None:
        errors = cycle_errors(data, robot, layout)
    err_mm, err_deg = errors.tracking_mm, errors.tracking_deg
    drift_mm = np.fmax(errors.drift_mm[:, 0], errors.drift_mm[:, 1])
    drift_deg = np.fmax(errors.drift_deg[:, 0], errors.drift_deg[:, 1])
    violations = _limit_violations(data.q_ref, robot, period_s)
    within = np.nan_to_num(err_mm, nan=0.0) <= tolerances.position_mm
    within &= np.nan_to_num(err_deg, nan=0.0) <= tolerances.angle_deg
    window = max(1, round(FINAL_WINDOW_S / period_s))
    results = []
    for k, info in enumerate(phases):
        cycles = np.flatnonzero(data.phase == k)
        if cycles.size == 0:
            continue
        start, stop = int(cycles[0]), int(cycles[-1]) + 1
        rest = _rest_start(data, start, stop)
        final = slice(max(start, stop - window), stop)
        whole = slice(start, stop)
        result = PhaseResult(
            name=info.name,
            function=info.function,
            type=info.type,
            mode=info.mode,
            max_tracking_error_mm=_max(err_mm[final]),
            max_tracking_error_deg=_max(err_deg[final]),
            max_hold_drift_mm=_max(drift_mm[whole]),
            converged_fraction=float(np.mean(data.status[whole, 0] == 1.0)),
            limit_violations=int(violations[whole].sum()),
            passed=False,
            start_s=float(data.time[start]),
            end_s=float(data.time[stop - 1] + period_s),
            rest_s=float((stop - rest) * period_s),
            settle_time_s=_settle_time(within, rest, stop, period_s),
            max_moving_error_mm=_max(err_mm[whole]),
            max_moving_error_deg=_max(err_deg[whole]),
            max_hold_drift_deg=_max(drift_deg[whole]),
            rest_hold_drift_mm=_max(drift_mm[final]),
            rest_hold_drift_deg=_max(drift_deg[final]),
            rejected_cycles=int(np.count_nonzero(data.rejected[whole, 0] > 0.5)),
            min_distance_mm=_min_distance(data.min_distance, whole),
        )
        result.failures = _failures(result, tolerances, rest <= final.start)
        result.passed = not result.failures
        results.append(result)
    return results


def _min_distance(values: FloatArray, whole: slice) -> float | None:
    """The smallest finite distance of the cycles ``whole`` (None: none recorded)."""
    if values.size == 0:
        return None
    finite = values[whole][np.isfinite(values[whole])]
    return float(finite.min()) if finite.size else None


def _failures(r: PhaseResult, tol: Tolerances, at_rest: bool) -> list[str]:
    """Why a phase did not pass (empty: passed); ``at_rest``: the final window is at rest."""
    out: list[str] = []

    def above(value: float | None, limit: float, what: str, unit: str) -> None:
        if value is not None and value > limit:
            out.append(f"{what} {value:.4g} {unit} > {limit:g} {unit}")

    if not at_rest:
        out.append(f"the references still move in the phase's last {FINAL_WINDOW_S:g} s")
    above(r.max_tracking_error_mm, tol.position_mm, "final tracking error", "mm")
    above(r.max_tracking_error_deg, tol.angle_deg, "final tracking error", "deg")
    above(r.max_hold_drift_mm, tol.hold_moving_mm, "hold drift", "mm")
    above(r.rest_hold_drift_mm, tol.position_mm, "final hold drift", "mm")
    above(r.rest_hold_drift_deg, tol.angle_deg, "final hold drift", "deg")
    if r.limit_violations:
        out.append(f"{r.limit_violations} limit violations on q_ref_out")
    if r.rejected_cycles:
        out.append(f"{r.rejected_cycles} cycles rejected by the core")
    if r.min_distance_mm is not None and r.min_distance_mm < tol.min_distance_mm:
        out.append(
            f"self-collision distance {r.min_distance_mm:.4g} mm < {tol.min_distance_mm:g} mm"
        )
    return out
