"""Full inverse kinematics of a dual-arm mobile manipulator: :func:`solve_ik`.

Given control-point targets laid out like ``xyzR_in`` (x, y, z [mm] and a row-major rotation
per hand, in the original frame O), find a configuration of the virtual model (``q_cur_in``
layout, mm and degree) within every joint limit that puts the controlled hands there — one
hand or both, with the redundant axes the mask allows (vehicle, torso; an unselected elbow keeps
its swivel angle), from any start configuration (default: the robot file's ``home``).

Method: damped Newton (Levenberg–Marquardt with Sugihara's damping) with an active set at the
joint limits, on the compiled kinematics of the control cycle (:mod:`.kernel`); when a descent
stalls (a local minimum at the limits or a singularity), it restarts from a random
configuration within the limits (the vehicle near its start), as TRAC-IK does — deterministic
for a given ``seed``. The result says whether it succeeded, the worst errors of the controlled
hands, the iterations, the restarts and the time taken.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.service_forms import selection_from
from ..core.types import RedundantAxesMask, RightLeft
from ..kinematics import Kinematics, OriginalFrame
from ..kinematics.collision import CollisionKinematics
from ..model import DEFAULT_ROBOT, RobotDescription, load_robot
from ..model.ports import PortLayout, module_ports, poses_from_port, validate
from .kernel import descend

__all__ = ["IKResult", "IKSolver", "ik_solver", "solve_ik"]

POSITION_TOLERANCE = 1e-6  # m
ROTATION_TOLERANCE = 1e-5  # rad
VEHICLE_SPREAD = (0.5, 0.5, math.pi / 2)  # m, m, rad: restarts draw the vehicle this near q_start
UNBOUNDED_SPREAD = math.pi  # rad: restarts draw an unbounded revolute joint within ±π of 0
COLLISION_INFLUENCE = 0.10  # m: the distance kernel's exact range (``clearance`` is below it)


@dataclass(frozen=True)
class IKResult:
    """What :func:`solve_ik` found.

    * ``success``: every controlled hand within the tolerances (1e-6 m, 1e-5 rad by default),
      every held elbow within the rotation tolerance, every joint within its limits;
    * ``q``: the configuration in ``q_cur_in`` layout and units (mm, degree; vehicle in the
      frame q_start's vehicle is measured in), the best one found when ``success`` is False;
    * ``position_error_mm``, ``angle_error_deg``: the worst controlled hand's errors at ``q``;
    * ``elbow_error_deg``: the worst held elbow's error (0 when none is held);
    * ``iterations`` (all descents together), ``restarts`` (descents after the first),
      ``time_s`` (wall time of the call);
    * ``min_distance_mm``: with ``clearance``, the smallest distance of the robot's collision
      pairs at ``q`` [mm] (inf when not checked or without pairs).
    """

    success: bool
    q: np.ndarray
    position_error_mm: float
    angle_error_deg: float
    elbow_error_deg: float
    iterations: int
    restarts: int
    time_s: float
    min_distance_mm: float = math.inf

    def __bool__(self) -> bool:
        return self.success


class IKSolver:
    """The inverse kinematics of one robot (built once: kinematics, limits, layouts);
    :meth:`solve` is :func:`solve_ik`. Not thread-safe (one work buffer)."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self.kinematics = Kinematics(robot)
        self._K = self.kinematics.compiled_tables()
        self._B = self.kinematics.compiled_buffers()
        ports = module_ports(robot)
        self._layout_q: PortLayout = ports["q_cur_in"]
        self._layout_xyzr: PortLayout = ports["xyzR_in"]
        self._to_si = robot.to_si
        self._active = np.array(robot.active, dtype=np.int64)
        lower, upper, _ = robot.active_limits
        self.lower, self.upper = lower.copy(), upper.copy()
        self._arms = tuple(self.kinematics.arm_names)
        self._arm_cols = {a: list(robot.active_arm(a)) for a in self._arms}
        self._vehicle = robot.active_vehicle if robot.vehicle is not None else None
        self._vehicle_slots = [robot.index(n) for n in robot.base_names]
        # unbounded revolute coordinates (θ, continuous joints): wrapped near the start at the end
        self._unbounded = np.array(
            [
                not (math.isfinite(lower[i]) or math.isfinite(upper[i]))
                and robot.slots[robot.active[i]].unit == "deg"
                for i in range(robot.n_active)
            ]
        )
        self._hand_on = np.zeros(len(self._arms), dtype=np.int64)
        self._elbow_on = np.zeros(len(self._arms), dtype=np.int64)
        self._elbow_goal = np.zeros(len(self._arms))
        self._targets = np.zeros((len(self._arms), 4, 4))
        self._worst = np.zeros(3)
        self._collision: CollisionKinematics | None = None  # built at the first clearance check

    # ------------------------------------------------------------------ arguments
    def _arms_of(self, type_: Any) -> list[int]:
        if isinstance(type_, bool) or not isinstance(type_, int) or type_ not in tuple(RightLeft):
            raise ValueError(f"type must be RightLeft.RIGHT, LEFT or DUAL, got {type_!r}")
        if RightLeft(type_) == RightLeft.DUAL:
            return list(range(len(self._arms)))
        if int(type_) >= len(self._arms):
            raise ValueError(f"{self.robot.name} has no arm {RightLeft(type_).name}")
        return [int(type_)]

    def _selection(self, mask: Any) -> dict[str, bool]:
        if mask is None:
            return {name: True for name in self.robot.redundant_names}
        selection = selection_from(self.robot, mask)
        if isinstance(selection, str):
            raise ValueError(f"mask: {selection}")
        return selection

    def _start(self, q_start: Any) -> np.ndarray:
        if q_start is None:
            return np.asarray(self.robot.home_port(), dtype=float)
        rejection = validate(self._layout_q, q_start)
        if rejection is not None:
            raise ValueError(f"q_start: {rejection}")
        return np.array(getattr(q_start, "data", q_start), dtype=float)

    def _parse_targets(self, xyzR: Any) -> np.ndarray:
        rejection = validate(self._layout_xyzr, xyzR)
        if rejection is not None:
            raise ValueError(f"xyzR: {rejection}")
        return poses_from_port(self._layout_xyzr, getattr(xyzR, "data", xyzR))

    # ---------------------------------------------------------------------- solve
    def solve(
        self,
        xyzR: Any,
        type: Any = RightLeft.DUAL,
        q_start: Any = None,
        mask: RedundantAxesMask | Mapping[str, bool] | None = None,
        seed: int = 0,
        *,
        frame: OriginalFrame | None = None,
        elbows_deg: Mapping[str, float] | None = None,
        offsets: Mapping[str, np.ndarray] | None = None,
        position_tolerance: float = POSITION_TOLERANCE,
        rotation_tolerance: float = ROTATION_TOLERANCE,
        max_restarts: int = 200,
        max_iterations: int = 150,
        timeout_s: float = 1.0,
        bounds: tuple[np.ndarray, np.ndarray] | None = None,
        clearance: float | None = None,
        from_start: bool = True,
    ) -> IKResult:
        """See :func:`solve_ik`."""
        t0 = time.perf_counter()
        arms = self._arms_of(type)
        selection = self._selection(mask)
        q_port = self._start(q_start)
        targets = self._parse_targets(xyzR)
        if not (position_tolerance > 0 and rotation_tolerance > 0):
            raise ValueError("tolerances must be positive")
        if clearance is not None and not 0.0 <= clearance <= COLLISION_INFLUENCE:
            raise ValueError(
                f"clearance must be within [0, {COLLISION_INFLUENCE}] m, got {clearance!r}"
            )
        collision = self._collision_check() if clearance is not None else None
        frame = frame if frame is not None else OriginalFrame()
        robot = self.robot
        # the virtual configuration (SI) with the vehicle in O
        x_virtual = q_port * self._to_si
        vs = self._vehicle_slots
        if vs:
            x_virtual[vs[0]], x_virtual[vs[1]], x_virtual[vs[2]] = frame.to_original(
                *(float(x_virtual[k]) for k in vs)
            )
        x_active = x_virtual[self._active]
        # free coordinates: the controlled arms' joints and the selected redundant axes
        free = np.zeros(robot.n_active, dtype=np.int64)
        for a in arms:
            free[self._arm_cols[self._arms[a]]] = 1
        for name in robot.redundant_coordinates:
            if selection[name]:
                free[robot.active_index(name)] = 1
        lower, upper = self.lower.copy(), self.upper.copy()
        if bounds is not None:  # narrower ranges (active coordinates, SI, the vehicle in O)
            lower = np.maximum(lower, np.asarray(bounds[0], dtype=float))
            upper = np.minimum(upper, np.asarray(bounds[1], dtype=float))
        fixed = free == 0
        lower[fixed] = np.minimum(lower[fixed], x_active[fixed])  # held where they are
        upper[fixed] = np.maximum(upper[fixed], x_active[fixed])
        np.clip(x_active, lower, upper, out=x_active)
        x_virtual[self._active] = x_active
        # tasks
        kin = self.kinematics
        for i, arm in enumerate(self._arms):
            offset = np.eye(4) if offsets is None else np.asarray(offsets.get(arm, np.eye(4)))
            kin.set_offset(i, offset)
        self._hand_on[:] = 0
        self._elbow_on[:] = 0
        for a in arms:
            self._hand_on[a] = 1
            self._targets[a] = targets[a]
        kin.reset_swivel_memory()
        if any(not selection.get(f"{self._arms[a]}_elbow", True) for a in arms) or elbows_deg:
            kin.update_compiled(x_virtual)
            for a in arms:
                name = self._arms[a]
                given = None if elbows_deg is None else elbows_deg.get(name)
                if given is not None or not selection.get(f"{name}_elbow", True):
                    self._elbow_on[a] = 1
                    self._elbow_goal[a] = (
                        math.radians(float(given)) if given is not None else float(kin.swivel[a])
                    )
        rng = np.random.default_rng(seed)
        best: tuple[float, np.ndarray, np.ndarray, float] | None = None
        iterations = 0
        attempt = 0
        success = False
        start_virtual = x_virtual.copy()
        kept: tuple[np.ndarray, np.ndarray] | None = None  # slots, values kept for the restart
        for attempt in range(max_restarts + 1):
            if attempt > 0 or not from_start:
                x_virtual = start_virtual.copy()
                x_virtual[self._active] = self._random_start(rng, x_active, free, lower, upper)
                if kept is not None:  # a solution but for one arm's collision: redraw that arm
                    x_virtual[kept[0]] = kept[1]
                    kept = None
            ok, its = descend(
                x_virtual,
                self._K,
                self._B,
                free,
                lower,
                upper,
                self._hand_on,
                self._targets,
                self._elbow_on,
                self._elbow_goal,
                position_tolerance,
                rotation_tolerance,
                1e-6,
                0.5,
                max_iterations,
                self._worst,
            )
            iterations += its
            w = self._worst
            score = w[0] / position_tolerance + max(w[1], w[2]) / rotation_tolerance
            distance = math.inf
            if collision is not None:  # at the last iterate (the buffers' configuration)
                collision.update(self._B[0], self._B[1])
                distance = collision.min_distance
                if ok and clearance is not None and distance < clearance:
                    ok = False  # in (or too near) self-collision: another start
                    score += 1.0  # a collision-free near miss ranks above it
                    slots = self._kept_slots(collision, arms, free)
                    if slots.size:
                        kept = (slots, x_virtual[slots].copy())
            if ok or best is None or score < best[0]:  # a success is the result
                best = (score, x_virtual.copy(), w.copy(), distance)
            if ok:
                success = True
                break
            if time.perf_counter() - t0 > timeout_s:
                break
        assert best is not None
        _, x_best, worst, distance = best
        x_best = self._wrap(x_best, start_virtual)
        if vs:
            x_best[vs[0]], x_best[vs[1]], x_best[vs[2]] = frame.to_odometry(
                *(float(x_best[k]) for k in vs)
            )
        q_out = x_best / self._to_si
        moved = np.zeros(robot.n_slots, dtype=bool)
        moved[self._active[free != 0]] = True
        q_out[~moved] = q_port[~moved]  # what does not move keeps q_start's values exactly
        return IKResult(
            success=success,
            q=q_out,
            position_error_mm=float(worst[0]) * 1e3,
            angle_error_deg=math.degrees(float(worst[1])),
            elbow_error_deg=math.degrees(float(worst[2])),
            iterations=iterations,
            restarts=attempt,
            time_s=time.perf_counter() - t0,
            min_distance_mm=distance * 1e3,
        )

    def _kept_slots(
        self, collision: CollisionKinematics, arms: list[int], free: np.ndarray
    ) -> np.ndarray:
        """After a solution whose closest collision pair is too near: the virtual slots the
        next restart keeps — every free coordinate but the joints of the controlled arms that
        move that pair's distance (its distance row); none (a full restart) when that is every
        controlled arm, or none of them."""
        closest = collision.closest
        rows = np.flatnonzero(collision.row_pair[: collision.n_rows] == closest)
        if closest < 0 or rows.size == 0 or len(arms) < 2:
            return np.zeros(0, dtype=np.int64)
        row = collision.rows[int(rows[0])]
        redraw = [
            a for a in arms if np.any(row[self._arm_cols[self._arms[a]]] != 0.0)
        ]  # fmt: skip
        if not redraw or len(redraw) == len(arms):
            return np.zeros(0, dtype=np.int64)
        keep = free != 0
        for a in redraw:
            keep[self._arm_cols[self._arms[a]]] = False
        slots: np.ndarray = self._active[keep]
        return slots

    def _collision_check(self) -> CollisionKinematics | None:
        """The collision distances of the robot (None without collision pairs)."""
        if not self.robot.collision.pairs:
            return None
        if self._collision is None:
            self._collision = CollisionKinematics(
                self.robot, self.kinematics.pin, COLLISION_INFLUENCE
            )
        return self._collision

    def _random_start(
        self,
        rng: np.random.Generator,
        x_start: np.ndarray,
        free: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
    ) -> np.ndarray:
        """A configuration (active coordinates, SI) drawn uniformly within the limits for every
        free coordinate (the vehicle within :data:`VEHICLE_SPREAD` of its start, an unbounded
        joint within ±π), the others at the start."""
        x = x_start.copy()
        lo = np.where(np.isfinite(lower), lower, -UNBOUNDED_SPREAD)
        hi = np.where(np.isfinite(upper), upper, UNBOUNDED_SPREAD)
        if self._vehicle is not None:
            for i, spread in zip(self._vehicle, VEHICLE_SPREAD, strict=True):
                lo[i] = max(lower[i], x_start[i] - spread)
                hi[i] = min(upper[i], x_start[i] + spread)
        draw = rng.uniform(lo, hi)
        x[free != 0] = draw[free != 0]
        return x

    def _wrap(self, x_virtual: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Unbounded revolute coordinates (θ, continuous joints) within ±π of their start."""
        out = x_virtual.copy()
        for i in np.flatnonzero(self._unbounded):
            k = self._active[i]
            out[k] = start[k] + math.remainder(out[k] - start[k], 2 * math.pi)
        return out


_SOLVERS: dict[int, tuple[RobotDescription, IKSolver]] = {}
_BY_NAME: dict[str, IKSolver] = {}


def ik_solver(robot: RobotDescription | str | None = None) -> IKSolver:
    """The (cached) :class:`IKSolver` of ``robot`` (a description, a shipped name or a robot-file
    path; default the default robot)."""
    if robot is None or isinstance(robot, str):
        key = DEFAULT_ROBOT if robot is None else robot
        solver = _BY_NAME.get(key)
        if solver is None:
            solver = _BY_NAME[key] = IKSolver(load_robot(key))
        return solver
    entry = _SOLVERS.get(id(robot))
    if entry is None or entry[0] is not robot:
        entry = (robot, IKSolver(robot))
        _SOLVERS[id(robot)] = entry
    return entry[1]


def solve_ik(
    robot: RobotDescription | str | None,
    xyzR: Any,
    type: Any = RightLeft.DUAL,
    q_start: Any = None,
    mask: RedundantAxesMask | Mapping[str, bool] | None = None,
    seed: int = 0,
    **options: Any,
) -> IKResult:
    """Inverse kinematics of the control points: a configuration that puts the hands of
    ``type`` (``RightLeft.RIGHT``, ``LEFT`` or ``DUAL``) at ``xyzR``.

    * ``robot``: a :class:`~redundancy.model.RobotDescription`, a shipped name or a robot-file
      path (None: SmartPal5);
    * ``xyzR``: 24 values laid out like ``xyzR_in`` — per hand x, y, z [mm] and the rotation
      row-major — in the frame O (by default the frame ``q_start``'s vehicle coordinates are
      measured in; ``frame=`` the pose of O in it, e.g. ``core.original_frame``); the values of
      a hand that is not controlled are ignored (but must be a valid pose);
    * ``q_start``: the start configuration in ``q_cur_in`` layout and units (mm, degree),
      default the robot's ``home``; the coordinates that do not move keep its values; a
      coordinate outside its limits starts at the nearest bound;
    * ``mask``: the redundant axes that may move, ``{axis: bool}`` (axes left out: not used) or a
      :class:`~redundancy.RedundantAxesMask` (SmartPal5) as ``select_redundancy`` takes them;
      None: all. An unselected elbow keeps its swivel angle at ``q_start`` (or the value of
      ``elbows_deg={arm: ψ [deg]}``);
    * ``seed``: the random restarts' seed (the same call gives the same result).

    Keyword options: ``frame``, ``elbows_deg``, ``offsets`` ({arm: 4 × 4 control-point offset in
    the hand frame, m}), ``position_tolerance`` [m] (1e-6), ``rotation_tolerance`` [rad]
    (1e-5), ``max_restarts`` (200), ``max_iterations`` per descent (150), ``timeout_s`` (1 s;
    ``math.inf``: only ``max_restarts`` bounds the call, so that its result does not depend on
    the machine's speed), ``bounds`` ((lower, upper) over the active coordinates, SI, the
    vehicle in O: narrower ranges than the model's, e.g. a core's ``plan.lower``/``plan.upper``),
    ``clearance`` [m] (None: not checked): a solution whose robot-file collision shapes come
    closer than this (self-collision) is rejected and the search restarts — ``success`` then
    also means collision-free by ``clearance`` (``min_distance_mm`` reports the distance),
    ``from_start`` (True; False: the first descent, too, starts from a random configuration —
    another solution than the one nearest ``q_start``).
    Returns an :class:`IKResult`; bad arguments raise ``ValueError`` naming them."""
    return ik_solver(robot).solve(xyzR, type, q_start, mask, seed, **options)
