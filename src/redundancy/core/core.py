"""RedundancySolutionCore: the redundancy module of the specification as a Python class.

It owns the state the service operations change (mode, type, HOLD, redundant-axis selection,
control-point offsets, redundant-axis limits, the original frame O), converts port units once,
builds the tasks of the selected motion function, calls the solver and never raises out of a
cycle. See ``docs/algorithms.md`` for the mathematics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from ..kinematics import Kinematics, OriginalFrame
from ..kinematics.collision import CollisionKinematics
from ..model import RobotDescription, load_robot
from ..model.ports import (
    RejectionKind,
    hg_matrix_to_transform,
    module_ports,
    transform_to_hg_matrix,
    validate,
    validate_hg_matrix,
)
from . import service_forms
from .compiled_cycle import CompiledCycle
from .config import CoreConfig
from .escape import EscapeMonitor
from .lead import DEPARTED, DIRECT, FOLLOWING, follow_base, remember
from .output import CycleOutput
from .packed import packed_values
from .plan import CyclePlan, make_plan
from .service_state import saved_calls
from .types import (
    LimitValue,
    Mode,
    RedundantAxesMask,
    RedundantLimit,
    ReturnCode,
    ReturnID,
    RightLeft,
)
from .workspace import PLAN_FIELDS

__all__ = ["CycleOutput", "RedundancySolutionCore"]

UNBOUNDED = 20 * math.pi  # rad: the default range of an axis the model leaves unbounded
_FLOAT64 = np.dtype(np.float64)


class RedundancySolutionCore(CompiledCycle):
    """The redundancy solution module (spec §1–3, Part B).

    ``period`` is the control period [s]; ``robot`` the robot description (SmartPal5 by
    default); ``config`` the tunable parameters (:class:`CoreConfig`); ``implementation``
    "compiled" (default: the cycle as one numba function) or "reference" (the readable NumPy
    cycle the compiled one is tested against)."""

    def __init__(
        self,
        period: float = 0.01,
        robot: RobotDescription | None = None,
        config: CoreConfig | None = None,
        implementation: str = "compiled",
    ) -> None:
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be a positive number of seconds, got {period!r}")
        if implementation not in ("compiled", "reference"):
            raise ValueError(
                f"implementation must be 'compiled' or 'reference', not {implementation!r}"
            )
        self.implementation = implementation
        self.period = float(period)
        self.robot = robot if robot is not None else load_robot()
        self.config = config if config is not None else CoreConfig()
        r = self.robot
        self.kinematics = Kinematics(r)
        self._check = Kinematics(r)  # verifies swivel limits at the commanded configuration
        self.collision = CollisionKinematics(
            r, self.kinematics.pin, self.config.collision_influence_distance
        )  # self-collision distances at the configuration solved from
        ports = module_ports(r)
        self._layout_q = ports["q_cur_in"]
        self._layout_xyzr = ports["xyzR_in"]
        self._layout_redun = ports["redun_ref_in"]
        self._layout_xyzr_out = ports["xyzR_out"]
        self._layout_redun_out = ports["redun_cur_out"]
        self._to_si = r.to_si
        self._active = np.array(r.active)
        self._n = r.n_active
        # the base's active columns and slots (x, y, θ); -1 for a fixed base (no base axes)
        self._vehicle = r.active_vehicle if r.vehicle is not None else (-1, -1, -1)
        self._differential = r.base_kind == "differential"  # no sideways steps (solver.drive_*)
        self._vehicle_slots = [r.active[i] if i >= 0 else -1 for i in self._vehicle]
        self._redundant_to_si = np.array([a.to_si for a in r.redundant])
        lower, upper, velocity = r.active_limits
        self._model_lower, self._model_upper = lower, upper
        self._velocity = velocity * self.config.velocity_scale
        self._setup_command_limits()
        window = self.config.follow_window_s
        if not (math.isfinite(window) and window >= 0):
            raise ValueError(f"follow_window_s must be ≥ 0 seconds, got {window!r}")
        # the stored commands: the latest one and those of the window behind it
        rows = 1 + max(1, math.ceil(window / self.period - 1e-9)) if window > 0 else 1
        self._follow = window > 0
        self._history = np.zeros((rows, self._n))  # recent commands, active coordinates
        self._history_state = np.zeros(2, dtype=np.int64)  # next row, rows filled
        self._active_slots = np.ascontiguousarray(self._active, dtype=np.int64)
        self._follow_slack = np.array([  # the envelope's widening, port units
            (
                self.config.follow_position_tolerance
                if r.slots[k].unit == "mm"
                else self.config.follow_angle_tolerance
            )
            / r.slots[k].to_si
            for k in r.active
        ])  # fmt: skip
        self._base = np.zeros(self.robot.n_slots)  # the configuration solved from (following)
        self._relation = DIRECT  # how q_cur_in relates to the recent commands (.lead)
        # the previous cycle's base and the values reported at it (see _as_measured)
        self._values: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._weights = np.ones(self._n)
        for name, w in self.config.weights.items():
            if not (math.isfinite(w) and w > 0):
                raise ValueError(f"weight of {name!r} must be positive, got {w!r}")
            self._weights[r.active_index(name)] = w
        # redundant axis → active column (or None: dummy / elbow)
        self._axis_column: dict[str, int | None] = {}
        for axis in r.redundant:
            slot_active = axis.slot is not None and axis.slot in r.active
            self._axis_column[axis.name] = r.active.index(axis.slot) if slot_active else None  # type: ignore[arg-type]
        # ----- service state
        self._mode = Mode.CP
        self._type = RightLeft.DUAL
        self._hold = False
        self._selection = {name: True for name in r.redundant_names}  # all, as the IDL's
        self._limit_by_axis = self.default_limits_by_axis()
        self._plan: CyclePlan = self._make_plan()
        self._frame = OriginalFrame()
        self._frame_array = np.zeros(3)  # (x, y, θ) of O in odometry, for the compiled cycle
        self._latch = np.ones(2, dtype=np.int64)  # pending latches: [held poses, swivel angles]
        self._held_pose = np.zeros((self.kinematics.n_arms, 4, 4))
        self._held_swivel = np.zeros(self.kinematics.n_arms)
        self._redun_ref = np.zeros(self.robot.n_redundant)  # SI, last valid redun_ref_in
        self._redun_init = np.zeros(1, dtype=np.int64)  # 0: no reference yet (latch r at once)
        self._prev_q = np.zeros(self.robot.n_slots)  # the last command (port units)
        self._has_prev = np.zeros(1, dtype=np.int64)
        self._last_q_port: np.ndarray | None = None  # latest valid q_cur_in (port units)
        self._last: CycleOutput | None = None
        # the way out of a stall (.escape): per arm 1 while its pose task is replaced by the
        # attraction toward escape_goal (active coordinates, SI, vehicle in O)
        self._escape_arm = np.zeros(self.kinematics.n_arms, dtype=np.int64)
        self._escape_goal = np.zeros(self._n)
        self._escape_gain = np.array([min(1.0, self.config.escape_gain * self.period)])
        # the monitor first: the workspace packs its stall detector's arrays
        self._escape = EscapeMonitor(self) if self.config.escape else None
        self._setup_compiled()

    def _setup_command_limits(self) -> None:
        """Limits of every slot of ``q_ref_out`` in port units: range (±inf where there is none)
        and the largest change per period (inf where there is no velocity limit; the vehicle's
        x and y: its translational limit, applied to the norm of both)."""
        r = self.robot
        lower, upper, velocity = r.slot_limits
        step = velocity * self.config.velocity_scale * self.period
        self._slot_lower = lower / self._to_si
        self._slot_upper = upper / self._to_si
        self._slot_step = step / self._to_si
        # the plausible ranges of the three in-ports, for the compiled cycle's input check
        self._input_lower = np.concatenate(
            [self._layout_q.lower, self._layout_xyzr.lower, self._layout_redun.lower]
        )
        self._input_upper = np.concatenate(
            [self._layout_q.upper, self._layout_xyzr.upper, self._layout_redun.upper]
        )

    # ============================================================== service operations
    def default_limits_by_axis(self) -> dict[str, LimitValue]:
        """The robot model's limits by redundant-axis name (port units). Elbow angles and
        dummy axes: ±180°; a coordinate the model leaves unbounded (vehicle θ): ±3600° (ten
        turns), so that every default is finite and can be sent back as it is."""
        return service_forms.default_limits(
            self.robot, self._axis_column, self._model_lower, self._model_upper, UNBOUNDED
        )

    def default_limits(self) -> RedundantLimit:
        """:meth:`default_limits_by_axis` as the IDL's :class:`RedundantLimit` (SmartPal5)."""
        return RedundantLimit.from_axes(self.default_limits_by_axis())

    def select_mode(self, mode: int, type: int, is_hold_other_arm: bool) -> ReturnID:
        """``selectMode``: the motion function. Held/kept control points and unselected elbow
        angles are latched at the next cycle."""
        if not isinstance(mode, int) or mode not in tuple(Mode):
            return ReturnID(ReturnCode.BAD_MODE, f"mode must be 0, 1 or 2, got {mode!r}")
        if not isinstance(type, int) or type not in tuple(RightLeft):
            return ReturnID(ReturnCode.BAD_TYPE, f"type must be RIGHT, LEFT or DUAL, got {type!r}")
        if not isinstance(is_hold_other_arm, bool | np.bool_):
            return ReturnID(ReturnCode.BAD_ARGUMENT, "isHoldOtherArm must be a boolean")
        self._mode, self._type = Mode(mode), RightLeft(type)
        self._hold = bool(is_hold_other_arm) and self._type != RightLeft.DUAL
        self._latch[:] = 1
        self._redun_init[0] = 0
        self._set_plan(self._make_plan())
        hold = " (HOLD of the other arm)" if self._hold else ""
        return ReturnID(ReturnCode.OK, f"mode {self._mode.name}, type {self._type.name}{hold}")

    def select_redundancy(self, redundancy: RedundantAxesMask | Mapping[str, bool]) -> ReturnID:
        """``selectRedundancy``: which redundant axes mode 0 may use — the IDL's
        :class:`RedundantAxesMask` (SmartPal5) or, on any robot, ``{axis name: bool}`` (axes
        left out: not used). An unknown name is refused and changes nothing."""
        selection = service_forms.selection_from(self.robot, redundancy)
        if isinstance(selection, str):
            return ReturnID(ReturnCode.BAD_ARGUMENT, selection)
        self._selection = selection
        self._latch[1] = 1
        self._set_plan(self._make_plan())
        chosen = [k for k, v in selection.items() if v]
        return ReturnID(ReturnCode.OK, f"redundant axes: {', '.join(chosen) or 'none'}")

    def set_control_point_offset(self, type: int, offset: Any) -> ReturnID:
        """``setControlPointOffset``: control point = hand frame ∘ offset (3×4, translation mm)."""
        if not isinstance(type, int) or type not in tuple(RightLeft):
            return ReturnID(ReturnCode.BAD_TYPE, f"type must be RIGHT, LEFT or DUAL, got {type!r}")
        problem = validate_hg_matrix(offset, "setControlPointOffset.offset")
        if problem is not None:
            code = ReturnCode.NOT_FINITE if "non-finite" in str(problem) else ReturnCode.NOT_RIGID
            if "is nan" in str(problem) or "is inf" in str(problem) or "is -inf" in str(problem):
                code = ReturnCode.NOT_FINITE
            if problem.kind == RejectionKind.OUT_OF_RANGE:
                code = ReturnCode.BAD_ARGUMENT
            return ReturnID(code, str(problem))
        T = hg_matrix_to_transform(offset)
        for arm in self._arms_of(RightLeft(type)):
            self.kinematics.set_offset(arm, T)
            self._check.set_offset(arm, T)
        self._latch[0] = 1  # the control point itself changed
        self._values = None  # of the old control points
        self._cancel_escape()
        return ReturnID(ReturnCode.OK, f"offset set for {RightLeft(type).name}")

    def set_redundant_axes_limit(
        self, limit: RedundantLimit | Mapping[str, tuple[float, float] | LimitValue]
    ) -> ReturnID:
        """``setRedundantAxesLimit``: movable ranges of the redundant axes (mode 0) — the IDL's
        :class:`RedundantLimit` (SmartPal5) or, on any robot, ``{axis name: (lower, upper)}`` in
        port units (axes left out keep their limits). A bad value changes nothing."""
        if isinstance(limit, RedundantLimit):
            for name, value in vars(limit).items():
                if not isinstance(value, LimitValue):
                    return ReturnID(ReturnCode.BAD_ARGUMENT, f"{name}: expected a LimitValue")
                problem = value.problem()
                if problem is not None:
                    code = (
                        ReturnCode.LOWER_ABOVE_UPPER
                        if "lower" in problem and ">" in problem
                        else ReturnCode.NOT_FINITE
                    )
                    return ReturnID(code, f"{name}: {problem}")
        limits = service_forms.limits_from(self.robot, self._limit_by_axis, limit)
        if isinstance(limits, str):
            code = ReturnCode.BAD_ARGUMENT
            if "non-finite" in limits:
                code = ReturnCode.NOT_FINITE
            elif "lower" in limits and ">" in limits:
                code = ReturnCode.LOWER_ABOVE_UPPER
            return ReturnID(code, limits)
        self._limit_by_axis = limits
        self._set_plan(self._make_plan())
        return ReturnID(ReturnCode.OK, "redundant-axis limits set")

    def reset_original_frame(self) -> ReturnID:
        """``resetOriginalFrame``: O := the vehicle frame at the latest valid ``q_cur_in``. Held
        control points keep their pose in the world."""
        if self._last_q_port is None:
            return ReturnID(ReturnCode.NO_STATE, "no valid q_cur_in received yet")
        if self.robot.vehicle is None:
            return ReturnID(ReturnCode.OK, "a fixed base: O stays the frame of the URDF root")
        q_odom = self._last_q_port * self._to_si
        vx, vy, vt = (float(q_odom[s]) for s in self._vehicle_slots)
        self._set_frame(OriginalFrame(vx, vy, vt))
        return ReturnID(
            ReturnCode.OK, f"original frame at x={vx:.4f} m, y={vy:.4f} m, θ={vt:.4f} rad"
        )

    def _set_frame(self, new: OriginalFrame) -> None:
        """O := ``new``; held control points keep their pose in the world."""
        change = np.linalg.inv(new.pose_in_odometry()) @ self._frame.pose_in_odometry()
        for arm in range(self.kinematics.n_arms):
            self._held_pose[arm] = change @ self._held_pose[arm]
        self._frame = new
        self._frame_array[:] = (new.x, new.y, new.theta)
        self._cancel_escape()
        self._redun_init[0] = 0
        self._values = None  # reported in the old O

    # ---------------------------------------------------------------- saved service state
    def service_state(self) -> dict[str, Any]:
        """What the five operations have set, JSON-ready: mode, type, HOLD, the redundant-axis
        mask and limits (port units), the control-point offsets (``HgMatrix``, mm) by arm, and
        O (x [m], y [m], θ [rad] in odometry). :meth:`restore_service_state` takes it back: a
        core restarted in a new process continues with the configuration of the old one."""
        frame = self._frame
        return {
            "mode": int(self._mode),
            "type": int(self._type),
            "hold_other_arm": self._hold,
            "redundancy": dict(self._selection),
            "limits": {k: [v.lower, v.upper] for k, v in self._limit_by_axis.items()},
            "offsets": [
                transform_to_hg_matrix(self.kinematics.offset(arm))
                for arm in range(self.kinematics.n_arms)
            ],
            "original_frame": [frame.x, frame.y, frame.theta],
        }

    def restore_service_state(self, state: Mapping[str, Any]) -> ReturnID:
        """Apply a :meth:`service_state`, all of it or (a non-zero ``ReturnID``) nothing. Held
        control points and elbow angles are latched again at the next cycle, where the robot
        is then."""
        parsed = saved_calls(state, self.kinematics.n_arms)
        if isinstance(parsed, str):
            return ReturnID(ReturnCode.BAD_ARGUMENT, parsed)
        frame, calls = parsed
        if not all(math.isfinite(v) for v in (frame.x, frame.y, frame.theta)):
            return ReturnID(ReturnCode.NOT_FINITE, "original_frame is not finite")
        far = self._frame_bound()
        if max(abs(frame.x), abs(frame.y)) > far[0] or abs(frame.theta) > far[1]:
            text = (
                f"original_frame ({frame.x:.6g} m, {frame.y:.6g} m, {frame.theta:.6g} rad) is "
                f"outside the plausible range (±{far[0]:g} m, ±{far[1]:g} rad)"
            )
            return ReturnID(ReturnCode.BAD_ARGUMENT, text)
        scratch = RedundancySolutionCore(period=self.period, robot=self.robot, config=self.config)
        for name, args in calls:  # check everything first: a bad state changes nothing
            reply = getattr(RedundancySolutionCore, name)(scratch, *args)
            if reply.id != ReturnCode.OK:
                return ReturnID(reply.id, f"{name}: {reply.comment}")
        for name, args in calls:
            getattr(RedundancySolutionCore, name)(self, *args)
        self._set_frame(frame)
        return ReturnID(ReturnCode.OK, "service state restored")

    def _frame_bound(self) -> tuple[float, float]:
        """The plausible |x|, |y| [m] and |θ| [rad] of O in odometry: those of the vehicle on
        ``q_cur_in`` (O is a vehicle pose)."""
        vx, _, vt = self._vehicle_slots
        layout = self._layout_q
        return (
            float(layout.upper[vx]) * float(self._to_si[vx]),
            float(layout.upper[vt]) * float(self._to_si[vt]),
        )

    # IDL names, one to one
    selectMode = select_mode
    selectRedundancy = select_redundancy
    setControlPointOffset = set_control_point_offset
    setRedundantAxesLimit = set_redundant_axes_limit
    resetOriginalFrame = reset_original_frame

    # ---------------------------------------------------------------- read-only state
    @property
    def mode(self) -> Mode:
        return self._mode

    @property
    def type(self) -> RightLeft:
        return self._type

    @property
    def hold_other_arm(self) -> bool:
        return self._hold

    @property
    def redundancy(self) -> RedundantAxesMask:
        """The selection as the IDL's mask (SmartPal5; :attr:`selection` on any robot)."""
        return RedundantAxesMask.from_axes(self._selection)

    @property
    def selection(self) -> dict[str, bool]:
        """Which redundant axes mode 0 may use, by axis name."""
        return dict(self._selection)

    @property
    def limits(self) -> RedundantLimit:
        """The limits as the IDL's structure (SmartPal5; :attr:`limits_by_axis` on any robot)."""
        return RedundantLimit.from_axes(self._limit_by_axis)

    @property
    def limits_by_axis(self) -> dict[str, LimitValue]:
        """The redundant-axis limits by axis name (port units)."""
        return dict(self._limit_by_axis)

    @property
    def original_frame(self) -> OriginalFrame:
        return self._frame

    # ============================================================================ cycle
    def _cancel_escape(self) -> None:
        monitor = getattr(self, "_escape", None)
        if monitor is not None:
            monitor.cancel()

    def _set_plan(self, plan: CyclePlan) -> None:
        self._plan = plan
        self._cancel_escape()
        workspace = getattr(self, "_workspace", None)
        if workspace is None:
            return
        pairs = [(workspace.views[f], getattr(plan, a)) for f, a in PLAN_FIELDS]
        if any(view.shape != np.shape(value) for view, value in pairs):
            self._setup_compiled()  # a plan of another shape: pack anew (at a service call)
            return
        for view, value in pairs:
            view[...] = value

    def _make_plan(self) -> CyclePlan:
        cfg = self.config
        return make_plan(
            self.robot,
            self._mode,
            self._type,
            self._hold,
            self._selection,
            self._limit_by_axis,
            self._model_lower,
            self._model_upper,
            (cfg.redundant_angle_tolerance, cfg.redundant_position_tolerance),
        )

    @property
    def plan(self) -> CyclePlan:
        """The cycle plan of the current service state."""
        return self._plan

    def _arms_of(self, t: RightLeft) -> list[int]:
        return [0, 1] if t == RightLeft.DUAL else [int(t)]

    def _reject(self, reason: str) -> CycleOutput:
        self._values = None  # the next cycle's q_cur_in is no longer this cycle's base
        last = self._last
        cond = float(last.status_out[1]) if last is not None else 0.0
        status = np.array([0.0, cond])
        if last is None:
            return CycleOutput(None, None, None, status, reason)
        return replace(last, status_out=status, error=reason)

    def execute(self, q_cur_in: Any, xyzR_in: Any, redun_ref_in: Any = None) -> CycleOutput:
        """One control cycle. Inputs in port units (mm, degree); ``redun_ref_in`` may be None.
        Never raises: bad inputs are rejected with ``error`` set and the last command kept."""
        if self.implementation == "compiled":
            fused = self._execute_fused(q_cur_in, xyzR_in, redun_ref_in)
            if fused is not None:
                return fused
        monitor = self._escape
        if monitor is None:
            out = self._execute(q_cur_in, xyzR_in, redun_ref_in)
            self._remember(out)
            return out
        if monitor.escaping:
            monitor.before(xyzR_in)
        escaping = monitor.escaping
        out = self._execute(q_cur_in, xyzR_in, redun_ref_in)
        self._remember(out)
        if out.error is None and out.q_ref_out is not None:
            monitor.after(xyzR_in, out)
        if escaping and out.error is None:
            out = replace(out, escaping=True)
        return out

    @property
    def escaping(self) -> bool:
        """Whether the core is escaping a stall: the next cycle moves toward the configuration
        of :attr:`escape_goal` in place of the moving hands' pose tasks (§7.7)."""
        return self._escape is not None and self._escape.escaping

    @property
    def escape_goal(self) -> np.ndarray | None:
        """The configuration (``q_cur_in`` layout, mm, degree) the latest escape moved toward,
        None before any."""
        return None if self._escape is None else self._escape.last_goal

    def _active_in_original(self, q_port: np.ndarray) -> np.ndarray:
        """The active coordinates (SI) of ``q_port`` with the vehicle in O."""
        x: np.ndarray = np.asarray(q_port, dtype=float) * self._to_si
        vs = self._vehicle_slots
        if vs[0] >= 0:
            x[vs[0]], x[vs[1]], x[vs[2]] = self._frame.to_original(x[vs[0]], x[vs[1]], x[vs[2]])
        out: np.ndarray = x[self._active]
        return out

    def _execute(self, q_cur_in: Any, xyzR_in: Any, redun_ref_in: Any) -> CycleOutput:
        try:
            if self.implementation == "compiled":
                arrays = self._fast_inputs(q_cur_in, xyzR_in, redun_ref_in)
                if arrays is not None:
                    measured = arrays[0]
                    base = self._linearisation_base(measured)
                    fast = self._compiled_cycle(base, *arrays[1:])
                    if fast is not None:
                        fast = self._as_measured(fast, base, measured)
                        self._last = fast
                        return fast
            for layout, value in ((self._layout_q, q_cur_in), (self._layout_xyzr, xyzR_in)):
                rejection = validate(layout, value)
                if rejection is not None:
                    return self._reject(str(rejection))
            if redun_ref_in is not None:
                rejection = validate(self._layout_redun, redun_ref_in)
                if rejection is not None:
                    return self._reject(str(rejection))
            measured = np.array(getattr(q_cur_in, "data", q_cur_in), dtype=float)
            base = self._linearisation_base(measured)
            out = self._as_measured(self._cycle(base, xyzR_in, redun_ref_in), base, measured)
        except Exception as exc:  # a bug must not take the robot down: keep the last command
            return self._reject(f"internal error in the cycle: {type(exc).__name__}: {exc}")
        self._last = out
        return out

    def _linearisation_base(self, measured: np.ndarray) -> np.ndarray:
        """The configuration (port units) this cycle is solved from: ``measured`` (``q_cur_in``)
        or, when the robot follows the commands, the latest command (reference continuity).

        A robot that follows its commands reports, in ``q_cur_in``, one of the recent commands
        or a point between them: the command of d cycles ago in a loop with d cycles of delay,
        and, on a loaded machine, samples that arrive late, twice or not at all, so that d
        changes from cycle to cycle. Solving from such a measurement would redo the steps still
        on their way, with the velocity and elbow limits counted from an old state: commands of
        different cycles form chains that drift apart, one racing while another stalls, and the
        command jumps whenever d changes — a held hand then drifts. So as long as every active
        coordinate of ``measured`` lies within the range the commands of the last
        ``follow_window_s`` span in that coordinate (widened by ``follow_position_tolerance`` /
        ``follow_angle_tolerance``), the cycle continues from the latest command (its active
        coordinates; the pass-through neck and the dummies are always the measured ones). Only a
        measurement outside that envelope — a robot that is blocked, pushed, restarted or
        stopped following — is used to correct the reference: the cycle is solved from it, the
        velocity limits still counted against the previous command. ``measured`` equal to the
        latest command (no delay) is used as it is."""
        if not self._follow:
            self._relation = DIRECT
            return measured
        self._relation = follow_base(
            measured,
            self._history,
            self._history_state,
            self._active_slots,
            self.config.lead_match_tolerance,
            self._follow_slack,
            self._base,
        )
        return self._base if self._relation == FOLLOWING else measured

    @property
    def following(self) -> bool:
        """Whether the last cycle was solved from the latest command because ``q_cur_in`` was
        an older one or between recent ones (reference continuity, see ``docs/algorithms.md``
        §1.1)."""
        return self._relation == FOLLOWING

    @property
    def departed(self) -> bool:
        """Whether the last cycle's ``q_cur_in`` lay outside the range of the recent commands
        (a robot that is blocked, pushed or restarted), so that the cycle was solved from it."""
        return self._relation == DEPARTED

    def _remember(self, out: CycleOutput) -> None:
        """Keep the active coordinates of the command the robot receives (those of the last
        ``follow_window_s``)."""
        if out.q_ref_out is not None:
            remember(out.q_ref_out, self._history, self._history_state, self._active_slots)

    def _as_measured(self, out: CycleOutput, base: np.ndarray, measured: np.ndarray) -> CycleOutput:
        """``out`` with ``xyzR_out`` and ``redun_cur_out`` of the measured configuration (the
        current values reported are the robot's, whatever the cycle was solved from)."""
        self._last_q_port = measured
        if out.error is not None or out.xyzR_out is None or out.redun_cur_out is None:
            self._values = None
            return out
        if base is measured:
            self._values = None  # kept only while the cycles are solved from the command
            return out
        # in a steady delay the received configuration is often the previous cycle's base,
        # whose values were kept (O and offsets unchanged: a change drops them)
        kept = self._values
        if kept is not None and np.array_equal(kept[0], measured):
            xyzr, redun = kept[1].copy(), kept[2].copy()
        else:
            xyzr, redun = self._values_at(measured)
        # the caller may edit out
        self._values = (base.copy(), out.xyzR_out.copy(), out.redun_cur_out.copy())
        return replace(out, xyzR_out=xyzr, redun_cur_out=redun, error=None)

    def _values_at(self, q_port: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``xyzR_out`` and ``redun_cur_out`` of the configuration ``q_port`` (port units), on
        the verification kinematics (the compiled kernel of both implementations: the reference
        cycle keeps the same buffers current)."""
        xyzr = np.empty(self._layout_xyzr_len)
        redun = np.empty(self.robot.n_redundant)
        ws = self._workspace
        packed_values(np.ascontiguousarray(q_port, dtype=float), ws.F, ws.I, ws.L, xyzr, redun)
        return xyzr, redun

    def current_values(self, q_cur_in: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """The control points (``xyzR_out``, 24) and redundant axes (``redun_cur_out``, 8) of the
        configuration ``q_cur_in`` (port units) in the current original frame and with the
        current offsets, without running a cycle (no state changes); ``None`` if ``q_cur_in`` is
        not valid. A component starting up uses them as the targets of its first cycles."""
        if validate(self._layout_q, q_cur_in) is not None:
            return None
        q = np.array(getattr(q_cur_in, "data", q_cur_in), dtype=float)
        return self._values_at(q)
