"""A way out of a stall (issue 11): when a moving hand's error stops decreasing with the
solution at a singularity, the core computes once, with :mod:`redundancy.ik`, a configuration
q* that reaches the targets, and replaces the moving hands' pose tasks by a joint-space
attraction toward q* until the hands are within a hand-over distance of their targets
(``docs/algorithms.md`` §7.7).

Three parts:

* :func:`track` (compiled, every cycle after the cycle): the stall detector. Cheap: a few
  comparisons and one error per moving hand.
* :func:`attraction_step` / :func:`attraction_step_reference`: the attraction, added to the
  solver's preferred step (§7.6) by both implementations of the cycle, on the coordinates the
  cycle may move; p = 0 when nothing escapes.
* :class:`EscapeMonitor`: the state machine around both implementations (the same Python calls,
  so that both produce the same commands): stall → q* (deterministic: a fixed restart budget,
  no timeout) → escaping → hand-over (or cancelled: a new target, a service call, no progress).
  With self-collision avoidance on, a straight line to q* that runs into the body is replaced
  by a collision-free path of a few legs (:mod:`.escape_path`, a fixed check budget), followed
  waypoint by waypoint; the detour through home is the fallback.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from ..model.ports import poses_to_port
from .plan import ARM_HELD, ARM_MOVING, ELBOW_HOLD
from .types import Mode, RightLeft

if TYPE_CHECKING:
    from ..kinematics import Kinematics, OriginalFrame
    from ..model import RobotDescription
    from ..model.ports import PortLayout
    from .config import CoreConfig
    from .escape_path import EscapePathPlanner, PathResult
    from .plan import CyclePlan

__all__ = [
    "EscapeHost",
    "EscapeMonitor",
    "attraction_step",
    "attraction_step_reference",
    "drive_goal",
    "track",
]

STALLED = 1  # track(): a stall (no progress at a singularity) was detected at this cycle
SLOW = 2  # track(): the error drops too slowly to reach the tolerance within the horizon
ESCAPE_SPEED = 0.1
"""An escape gives up when, over a window, its distance to q* (in cycles at the velocity
limits) dropped by less than this share of the window's cycles and by less than half."""
CLEARANCE_MARGIN = 0.01
"""m: q* keeps its collision shapes this much farther apart than the core's safe distance (and
so does every leg of a path around the body, :mod:`.escape_path`)."""
PATH_SEARCHES = 3
"""Path searches per escape at most (:mod:`.escape_path`): at its start, and at a blocked leg."""
ADVANCE = 1.0
"""Cycles (at the velocity limits): a path's intermediate waypoint this near is passed."""


@njit(cache=True)
def _hand_error(xyzr_a: np.ndarray, xyzr_b: np.ndarray, a: int) -> tuple[float, float]:
    """Position [mm] and rotation [rad] distance between the poses of hand ``a`` in two
    ``xyzR`` port vectors (mm, row-major rotations)."""
    b = 12 * a
    ep = math.sqrt(
        (xyzr_a[b] - xyzr_b[b]) ** 2
        + (xyzr_a[b + 1] - xyzr_b[b + 1]) ** 2
        + (xyzr_a[b + 2] - xyzr_b[b + 2]) ** 2
    )
    tr = 0.0  # trace(Ra Rbᵀ) = Σ Ra ∘ Rb
    for i in range(9):
        tr += xyzr_a[b + 3 + i] * xyzr_b[b + 3 + i]
    c = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    return ep, math.acos(c)


DRIVE_TURN = 0.01
"""m: a differential base farther than 2× this from q*'s position faces its direction of travel
(forward or backward, whichever is nearer), nearer than this q*'s heading, blended between."""


DRIVE_ALIGN = math.cos(math.radians(20.0))
"""The base drives only while within 20° of the heading it turns to (:func:`drive_goal`)."""


@njit(cache=True)
def _wrap(angle: float) -> float:
    """``angle`` [rad] wrapped into [−π, π)."""
    return angle - 2.0 * math.pi * math.floor(angle / (2.0 * math.pi) + 0.5)


def _drive_plain(
    x: float, y: float, theta: float, gx: float, gy: float, gtheta: float, turn: float
) -> tuple[float, float]:
    """Turn, drive, turn (a differential base, which cannot step sideways): from (x, y, θ) to
    the goal (gx, gy, gθ) [m, rad, in O], the forward distance to drive now (the displacement
    projected on the heading) [m] and the heading to turn to [rad, within π of θ]: the direction
    of travel (or its opposite, to drive backward, when the goal is behind) while the goal's
    position is more than 2 ``turn`` [m] away, gθ within ``turn``, a smooth blend between;
    the forward distance is scaled by ((cos φ − c)/(1 − c))² (0 when negative), φ the heading
    still to turn, c = :data:`DRIVE_ALIGN`: no driving across the direction of travel, which
    would turn it away. Plain arithmetic, compiled as it is for the compiled cycle
    (:func:`_drive`)."""
    dx, dy = gx - x, gy - y
    forward = math.cos(theta) * dx + math.sin(theta) * dy
    heading = gtheta
    dist = math.sqrt(dx * dx + dy * dy)
    if dist > turn:
        travel = math.atan2(dy, dx)
        if forward < 0.0:
            travel += math.pi  # backward
        t = min(1.0, (dist - turn) / turn)
        heading = gtheta + t * t * (3.0 - 2.0 * t) * _wrap(travel - gtheta)
    turn_now = _wrap(heading - theta)
    align = max(0.0, (math.cos(turn_now) - DRIVE_ALIGN) / (1.0 - DRIVE_ALIGN))
    return forward * align * align, theta + turn_now  # drive once the heading is aligned


def drive_goal(
    x: float, y: float, theta: float, gx: float, gy: float, gtheta: float
) -> tuple[float, float]:
    """:func:`_drive_plain` with :data:`DRIVE_TURN`: (forward distance [m], heading [rad])."""
    return _drive_plain(x, y, theta, gx, gy, gtheta, DRIVE_TURN)


_drive = njit(cache=True)(_drive_plain)
"""`_drive_plain`, compiled (the one the compiled cycle inlines)."""


@njit(cache=True)
def track(
    xyzr_in: np.ndarray,
    xyzr_out: np.ndarray,
    status: np.ndarray,
    moving: np.ndarray,
    par: np.ndarray,
    ring: np.ndarray,
    last_target: np.ndarray,
    state: np.ndarray,
) -> int:
    """The stall detector, after a cycle: ``xyzr_in`` its targets, ``xyzr_out`` the hands at
    the configuration it was solved from (port units), ``status`` its ``status_out``
    (converged, σmin/σmax),
    ``moving`` (arms,) 1 for a hand whose pose is a level-2 task. ``par`` = [position tolerance
    [mm], angle tolerance [rad], the share the error must drop by over the window, the largest
    condition of a stall, the horizon [cycles] (0: none), out: the projected cycles to go];
    ``ring`` the worst error of the last ``len(ring)`` cycles (in tolerances), ``last_target``
    the moving hands' targets, ``state`` = [cycles tracked, ring head, already tried]. With the
    same targets throughout the window and the worst moving hand off by more than its
    tolerance, returns :data:`STALLED` when its error has dropped by less than ``par[2]`` of
    itself over the window with σmin/σmax ≤ ``par[3]``, :data:`SLOW` when, at the rate of the
    window, it would not reach its tolerance within the horizon; else 0."""
    converged = status[0] == 1.0
    condition = status[1]
    changed = False
    for a in range(moving.shape[0]):
        if moving[a] == 0:
            continue
        for i in range(12 * a, 12 * a + 12):
            if xyzr_in[i] != last_target[i]:
                changed = True
                last_target[i] = xyzr_in[i]
    if changed:
        state[0] = 0
        state[2] = 0
    if converged or state[2] != 0:
        state[0] = 0
        return 0
    score = 0.0
    for a in range(moving.shape[0]):
        if moving[a] != 0:
            ep, eo = _hand_error(xyzr_in, xyzr_out, a)
            score = max(score, ep / par[0], eo / par[1])
    w = ring.shape[0]
    head = state[1]
    old = ring[head]
    ring[head] = score
    state[1] = (head + 1) % w
    state[0] += 1
    if state[0] <= w or score <= 1.0:
        return 0
    if condition <= par[3] and score > (1.0 - par[2]) * old:
        state[2] = 1
        return STALLED
    drop = old - score
    if par[4] > 0.0 and drop * par[4] < (score - 1.0) * w:
        par[5] = (score - 1.0) * w / drop if drop > 0.0 else math.inf
        state[2] = 1
        return SLOW
    return 0


def attraction_step_reference(
    x: np.ndarray,
    free: np.ndarray,
    goal: np.ndarray,
    max_step: np.ndarray,
    gain: float,
    drive: tuple[int, int, int] | None = None,
) -> np.ndarray:
    """The attraction toward ``goal`` (n,) from ``x`` (active coordinates, SI): ``gain`` ×
    (goal − x) on the coordinates ``free`` (0 elsewhere), scaled as one vector so that no
    coordinate exceeds its ``max_step`` (a straight line in joint space at most at the
    velocity limits). ``gain`` is the share of the distance per cycle (≤ 1). ``drive`` = the
    columns (x, y, θ) of a differential base, whose column x is then its forward distance (the
    solver's, :mod:`redundancy.solver.differential`): it gets the distance to the goal along
    the heading. NumPy; the compiled :func:`attraction_step` computes the same."""
    p = np.zeros_like(x)
    ratio = 0.0
    for i in range(x.shape[0]):
        if free[i] and max_step[i] > 0.0:
            p[i] = gain * (float(goal[i]) - float(x[i]))
    if drive is not None and free[drive[0]]:
        cx, cy, ct = drive
        forward, heading = _drive_plain(
            float(x[cx]), float(x[cy]), float(x[ct]),
            float(goal[cx]), float(goal[cy]), float(goal[ct]), DRIVE_TURN,
        )  # fmt: skip
        p[cx] = gain * forward
        p[cy] = 0.0
        if free[ct] and max_step[ct] > 0.0:
            p[ct] = gain * (heading - float(x[ct]))
    for i in range(x.shape[0]):
        if max_step[i] > 0.0:
            ratio = max(ratio, abs(float(p[i])) / float(max_step[i]))
    if ratio > 1.0:
        p /= ratio
    return p


@njit(cache=True)
def attraction_step(
    x: np.ndarray,
    free: np.ndarray,
    goal: np.ndarray,
    max_step: np.ndarray,
    gain: float,
    differential: bool,
    cx: int,
    cy: int,
    ct: int,
    p: np.ndarray,
) -> None:
    """:func:`attraction_step_reference`, compiled (``differential`` and the columns in place
    of ``drive``); *adds* it to ``p``."""
    ratio = 0.0
    d = np.zeros(x.shape[0])
    for i in range(x.shape[0]):
        if free[i] and max_step[i] > 0.0:
            d[i] = gain * (goal[i] - x[i])
    if differential and free[cx]:
        forward, heading = _drive(x[cx], x[cy], x[ct], goal[cx], goal[cy], goal[ct], DRIVE_TURN)
        d[cx] = gain * forward
        d[cy] = 0.0
        if free[ct] and max_step[ct] > 0.0:
            d[ct] = gain * (heading - x[ct])
    for i in range(x.shape[0]):
        if max_step[i] > 0.0:
            ratio = max(ratio, abs(d[i]) / max_step[i])
    if ratio > 1.0:
        d /= ratio
    for i in range(x.shape[0]):
        p[i] += d[i]


class EscapeHost(Protocol):
    """What the monitor reads and writes of its core (:class:`~.core.RedundancySolutionCore`):
    its configuration, kinematics and plan, the escape's workspace fields (``_escape_arm``,
    ``_escape_goal``) and what the IK goal is solved from."""

    config: CoreConfig
    kinematics: Kinematics
    period: float
    robot: RobotDescription
    _plan: CyclePlan
    _escape_arm: np.ndarray
    _escape_goal: np.ndarray
    _velocity: np.ndarray
    _differential: bool
    _vehicle: tuple[int, int, int]
    _vehicle_slots: list[int]
    _layout_xyzr_out: PortLayout
    _held_pose: np.ndarray
    _held_swivel: np.ndarray
    _selection: dict[str, bool]
    _axis_column: dict[str, int | None]
    _frame: OriginalFrame

    @property
    def mode(self) -> Mode: ...

    def _active_in_original(self, q_port: np.ndarray) -> np.ndarray: ...


class EscapeMonitor:
    """The escape state machine of one core (see the module). The core calls :meth:`before`
    ahead of an escaping cycle, :meth:`after` after every valid cycle and :meth:`cancel` at
    every service call."""

    def __init__(self, core: EscapeHost) -> None:
        cfg = core.config
        self.core = core
        n_arms = core.kinematics.n_arms
        self.window = max(2, math.ceil(cfg.escape_window_s / core.period - 1e-9))
        self.par = np.array([
            cfg.position_tolerance * 1e3, cfg.angle_tolerance, cfg.escape_progress,
            cfg.escape_condition, cfg.escape_horizon_s / core.period, 0.0,
        ])  # fmt: skip
        self.ring = np.zeros(self.window)
        self.last_target = np.full(12 * n_arms, np.nan)
        self.state = np.zeros(3, dtype=np.int64)
        self.moving = np.zeros(n_arms, dtype=np.int64)
        self._plan: Any = None
        self._any_moving = False
        self.escaping = False
        self.escapes = 0  # escapes started for the current targets (the restarts' seed)
        self.target = np.zeros(12 * n_arms)  # the targets of the escape (port units)
        self._progress = np.zeros(self.window)  # the distance to q* over the last window
        self._cycles = 0
        self.last_goal: np.ndarray | None = None  # q* of the latest escape (port units)
        # the detour (§7.7): q* with the moving arms' joints at home's, the goal while detouring
        robot = core.robot
        self._arm_columns = [
            np.array(robot.active_arm(name), dtype=np.int64) for name in core.kinematics.arm_names
        ]
        self._home = (robot.home_port() * robot.to_si)[list(robot.active)]  # arms: not in O
        self._final = np.zeros_like(core._escape_goal)  # q* (active, SI, in O)
        self.detouring = False  # the goal is the detour's waypoint, q* next
        self._detoured = False  # this escape has taken its detour
        self._handover = np.zeros((n_arms, 2))  # per moving hand [mm, rad]: hand over within
        # the path around the body (.escape_path): the waypoints after the current goal
        self._planner: EscapePathPlanner | None = None  # built at the first search
        self._legs: list[np.ndarray] = []
        self._searches = 0  # path searches of this escape
        self.last_path: PathResult | None = None  # the latest search's result

    # ------------------------------------------------------------------ transitions
    def cancel(self) -> None:
        """Stop escaping and forget the stall history (a service call, new targets)."""
        if self.escaping:
            self._stop()
        self.state[:] = 0
        self.last_target[:] = np.nan
        self.escapes = 0

    def _stop(self) -> None:
        self.escaping = False
        self._legs = []
        self.core._escape_arm[:] = 0

    def before(self, xyzr_in: Any) -> None:
        """Ahead of a cycle while escaping: new targets cancel the escape."""
        x = np.asarray(getattr(xyzr_in, "data", xyzr_in), dtype=float)
        if x.shape != self.target.shape or not np.array_equal(x, self.target):
            self.cancel()

    def after(self, xyzr_in: Any, out: Any) -> None:
        """After a valid cycle: detect a stall (and start an escape), or, while escaping, hand
        over to the pose tasks once every moving hand is within the hand-over distance, or give
        up when q* is no nearer than a window ago."""
        if not self.tracking():
            if self.escaping and self._any_moving:
                self._while_escaping(self._array(xyzr_in), out)
            return
        x = self._array(xyzr_in)
        found = track(
            x,
            out.xyzR_out,
            out.status_out,
            self.moving,
            self.par,
            self.ring,
            self.last_target,
            self.state,
        )
        self.found(found, x, out)

    @staticmethod
    def _array(xyzr_in: Any) -> np.ndarray:
        if type(xyzr_in) is np.ndarray:
            return xyzr_in
        return np.asarray(getattr(xyzr_in, "data", xyzr_in), dtype=float)

    def tracking(self) -> bool:
        """Whether the next :meth:`after` runs the stall detector :func:`track` (a moving hand,
        not escaping), after taking up a new plan. The compiled cycle calls :func:`track` itself
        when this is true (``core.compiled.packed_execute``) and then :meth:`found`."""
        core = self.core
        if core._plan is not self._plan:
            self._plan = core._plan
            self.moving[:] = (core._plan.arm_role == ARM_MOVING) & (core.mode == Mode.CP)
            self._any_moving = bool(self.moving.any())
            self.cancel()
        return self._any_moving and not self.escaping

    def found(self, found: int, x: np.ndarray, out: Any) -> None:
        """What :func:`track` returned after the cycle ``out`` on the targets ``x``: start an
        escape on a stall or a slow approach."""
        if found:
            # a slow approach is left only for a goal reached sooner than projected
            limit = float(self.par[5]) if found == SLOW else math.inf
            self._start(x, np.asarray(out.q_ref_out, dtype=float), limit, out.xyzR_out)
            if not self.escaping and self.escapes < self.core.config.escape_attempts:
                self.state[:2] = 0  # try again after another window (another seed)
                self.state[2] = 0

    def _while_escaping(self, x: np.ndarray, out: Any) -> None:
        cfg = self.core.config
        over = True
        for a in np.flatnonzero(self.moving):
            ep, eo = _hand_error(x, out.xyzR_out, int(a))
            if ep > self._handover[a, 0] or eo > self._handover[a, 1]:
                over = False
        if over or out.status_out[0] == 1.0:
            self._stop()  # the pose tasks again; a new stall may escape again
            self.state[:2] = 0
            self.state[2] = 0 if self.escapes < cfg.escape_attempts else 1
            return
        q = np.asarray(out.q_ref_out, dtype=float)
        dist = self._distance(q, self.core._escape_goal, waypoint=bool(self._legs))
        if self._legs and dist <= ADVANCE:  # a path's waypoint passed: on to the next leg
            self._head_for(self._legs.pop(0), detour=False)
            return
        if dist <= 0.5:  # at the goal (a differential base: but for its sideways offset)
            if self.detouring:  # at the waypoint: on to q*
                self._head_for(self._final, detour=False)
                return
            self._stop()
            self.state[:2] = 0
            self.state[2] = 0 if self.escapes < cfg.escape_attempts else 1
            return
        k = self._cycles % self.window
        old = self._progress[k]
        if self._cycles >= self.window and old - dist < min(
            ESCAPE_SPEED * self.window, 0.5 * old
        ):  # the goal no nearer at a tenth of the velocity limits (nor halved): blocked
            if self.detouring:  # the waypoint blocked: on to q* from here
                self._head_for(self._final, detour=False)
                return
            if cfg.collision_avoidance and self._searches < PATH_SEARCHES and self._follow_path(q):
                return  # a path around the body from here (.escape_path)
            if cfg.collision_avoidance and not self._detoured:
                # held by the collision constraint on the straight line to q* (a hand against
                # the body): detour through the moving arms' home joints, then q*
                self._head_for(self._waypoint(), detour=True)
                return
            self._stop()
            self.state[:2] = 0
            self.state[2] = 0 if self.escapes < cfg.escape_attempts else 1
            return
        self._progress[k] = dist
        self._cycles += 1

    def _waypoint(self) -> np.ndarray:
        """The detour's waypoint (active, SI, in O): q* with the joints of the moving arms at
        their ``home`` values (every shipped home is clear of self-collision), the other
        coordinates (vehicle, trunk, a held arm) at q*'s."""
        goal = self._final.copy()
        for a in np.flatnonzero(self.moving):
            cols = self._arm_columns[int(a)]
            goal[cols] = self._home[cols]
        return goal

    def _head_for(self, goal: np.ndarray, detour: bool) -> None:
        """Attract toward ``goal`` (active, SI, in O) from now on, the progress window anew;
        ``detour``: it is the waypoint (q* after it)."""
        self.core._escape_goal[:] = goal
        self.detouring = detour
        self._detoured = self._detoured or detour
        self._progress[:] = 0.0
        self._cycles = 0

    def _follow_path(self, q: np.ndarray) -> bool:
        """Search a collision-free path (:mod:`.escape_path`) from the command ``q`` (port
        units) to q*; when one is found, head for its first waypoint (the others next) and say
        True. The planned coordinates: those the cycle moves but for the vehicle (the robot's
        distances to itself do not depend on it); the vehicle's waypoints: a holonomic base
        moves in proportion to the path's length (every leg as long in time as it can be), a
        differential one toward q*'s pose throughout."""
        from .escape_path import EscapePathPlanner

        core = self.core
        cfg = core.config
        if self._planner is None:
            self._planner = EscapePathPlanner(core.robot)
        planner = self._planner
        self._searches += 1
        x_virtual = np.asarray(q, dtype=float) * core.robot.to_si
        vs = core._vehicle_slots
        vehicle = [c for c in core._vehicle if c >= 0]
        if vs[0] >= 0:
            x_virtual[vs[0]], x_virtual[vs[1]], x_virtual[vs[2]] = core._frame.to_original(
                x_virtual[vs[0]], x_virtual[vs[1]], x_virtual[vs[2]]
            )
        start = core._active_in_original(q)
        planned = core._plan.free.astype(bool)
        planned[vehicle] = False
        result = planner.plan(
            x_virtual,
            start,
            self._final,
            planned,
            core._plan.lower,
            core._plan.upper,
            cfg.collision_safe_distance + CLEARANCE_MARGIN,
            seed=1000 * self.escapes + self._searches,
        )
        self.last_path = result
        if result.waypoints is None:
            return False
        legs = result.waypoints
        if vehicle and not core._differential and len(legs) > 1:
            cols = np.flatnonzero(planned)
            w = planner.weight[cols]
            points = [start, *legs]
            lengths = np.array([
                float(np.linalg.norm((b[cols] - a[cols]) * w))
                for a, b in itertools.pairwise(points)
            ])  # fmt: skip
            total = float(lengths.sum())
            if total > 0.0:
                fractions = np.cumsum(lengths) / total
                for leg, f in zip(legs[:-1], fractions[:-1], strict=True):
                    leg[vehicle] = start[vehicle] + f * (self._final[vehicle] - start[vehicle])
        self._legs = [leg.copy() for leg in legs[1:]]
        self._head_for(legs[0], detour=False)
        return True

    def _distance(self, q: np.ndarray, goal: np.ndarray, waypoint: bool = False) -> float:
        """How many cycles at the velocity limits the configuration ``q`` (port units) is from
        ``goal`` (active, SI, in O), over the coordinates the cycle moves; for a differential
        base its position counts along its heading only (it cannot step sideways), and not at
        all toward a path's intermediate ``waypoint`` (there the base keeps q*'s goal)."""
        core = self.core
        xa = core._active_in_original(q)
        free = core._plan.free.astype(bool)
        step = core._velocity * core.period
        d = np.abs(goal - xa)
        if core._differential and waypoint:
            free = free.copy()
            free[list(core._vehicle)] = False
        elif core._differential:  # the turn-drive-turn path (drive_goal)
            cx, cy, ct = core._vehicle
            gx, gy, gt = (float(goal[i]) for i in (cx, cy, ct))
            _, heading = drive_goal(float(xa[cx]), float(xa[cy]), float(xa[ct]), gx, gy, gt)
            ex, ey = gx - float(xa[cx]), gy - float(xa[cy])
            dist = math.hypot(ex, ey)
            c, s = math.cos(float(xa[ct])), math.sin(float(xa[ct]))
            d[cx] = dist if dist > DRIVE_TURN else abs(c * ex + s * ey)  # near: not sideways
            d[cy] = 0.0
            d[ct] = abs(heading - float(xa[ct])) + abs(_wrap(gt - heading))
            if free[cx] and step[cx] > 0.0 and step[ct] > 0.0:  # one after the other
                base = float(d[cx] / step[cx] + d[ct] / step[ct])
                d[cx] = d[ct] = 0.0
                return max(base, float(np.max(d[free] / step[free], initial=0.0)))
        return float(np.max(d[free] / step[free], initial=0.0))

    def _start(self, x: np.ndarray, q: np.ndarray, limit: float, hands: np.ndarray) -> None:
        """Solve for q* from the command ``q`` (port units) and the targets ``x``; escape when
        it reaches them within the cycle's bounds and, at the velocity limits, in fewer than
        ``limit`` cycles. ``hands``: the cycle's ``xyzR_out`` (the hands at the stall)."""
        from ..ik.solve import ik_solver

        core = self.core
        cfg = core.config
        plan = core._plan
        kin = core.kinematics
        targets = x.copy()
        arms = []
        for a in range(kin.n_arms):
            if plan.arm_role[a] == ARM_HELD:  # the held hand: a target where it is held
                held = poses_to_port(core._layout_xyzr_out, core._held_pose)
                targets[12 * a : 12 * a + 12] = held[12 * a : 12 * a + 12]
            if plan.arm_role[a] != 0:
                arms.append(a)
        type_ = RightLeft.DUAL if len(arms) > 1 else RightLeft(arms[0])
        names = kin.arm_names
        elbows = {
            names[a]: math.degrees(float(core._held_swivel[a]))
            for a in arms
            if plan.elbow_task[a] == ELBOW_HOLD
        }
        selections = [dict(core._selection)]
        if core._differential:  # no sideways steps: first a q* at the vehicle's position
            fixed = dict(core._selection)
            for name, col in core._axis_column.items():
                if col is not None and col in core._vehicle[:2]:
                    fixed[name] = False
            if fixed != selections[0]:
                selections.insert(0, fixed)
        # with the collision constraint on, q* keeps a margin above its safe distance (the
        # attraction would otherwise drive into the constraint and stall there)
        clearance = (
            cfg.collision_safe_distance + CLEARANCE_MARGIN if cfg.collision_avoidance else None
        )
        self.escapes += 1
        for selection in selections:
            result = ik_solver(core.robot).solve(
                targets,
                type_,
                q,
                selection,
                seed=self.escapes,
                frame=core._frame,
                elbows_deg=elbows or None,
                offsets={names[a]: kin.offset(a) for a in range(kin.n_arms)},
                max_restarts=cfg.escape_restarts,
                timeout_s=math.inf,
                bounds=(plan.lower, plan.upper),
                clearance=clearance,
                from_start=self.escapes == 1,  # a retry: another q* than the nearest one
            )
            if result.success:
                break
        if not result.success:
            return
        goal = core._active_in_original(result.q)
        if math.isfinite(limit) and self._distance(q, goal) >= limit:
            return
        self.last_goal = result.q
        core._escape_goal[:] = goal
        self._final[:] = goal
        self.detouring = False
        self._detoured = False
        self._legs = []
        self._searches = 0
        if cfg.collision_avoidance and PATH_SEARCHES > 0:  # a path around the body, when
            self._follow_path(q)  # the straight line runs into it
        core._escape_arm[:] = self.moving
        self.target[:] = x
        # hand over within the hand-over distance, and nearer than half the error at the stall
        # (a stall already within it — e.g. a few mm off, held by the collision constraint —
        # would otherwise be handed back at once)
        for arm in np.flatnonzero(self.moving):
            ep, eo = _hand_error(x, hands, int(arm))
            self._handover[arm] = (
                min(cfg.escape_handover_m * 1e3, 0.5 * ep),
                min(cfg.escape_handover_rad, 0.5 * eo),
            )
        self.escaping = True
        self._cycles = 0
