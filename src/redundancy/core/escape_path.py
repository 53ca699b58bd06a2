"""A collision-free joint-space path for an escape (issue 11, ``docs/algorithms.md`` §7.7
item 5): when the straight line from the configuration at a stall to the escape's goal q\\*
runs the robot into itself, :class:`EscapePathPlanner` searches a path of a few straight legs
around the body — RRT-Connect (Kuffner & LaValle 2000) over the coordinates the cycle moves
(but for the vehicle, which cannot collide with the robot itself), every leg checked with the
project's own self-collision distance kernel (:mod:`redundancy.kinematics.distance`, the one
the cycle's constraint uses) — then shortened by greedy shortcutting.

Deterministic for a given seed and bounded: the search counts the configurations it checks
and stops at a fixed budget (no clock). Everything here is plain Python around two compiled
kernels; the monitor (:class:`~.escape.EscapeMonitor`) follows the legs with the attraction of
both cycle implementations, so they stay in lockstep.

Coordinates: active coordinates, SI (m, rad), the vehicle in the original frame O.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the cache folder: import before any kernel is defined)
from ..kinematics import Kinematics
from ..kinematics.collision import CollisionKinematics
from ..kinematics.distance import collision_distances
from ..kinematics.kernels import forward
from ..model import RobotDescription

__all__ = ["EscapePathPlanner", "PathResult"]

RESOLUTION_REVOLUTE = 0.02
"""rad: a leg is checked at configurations at most this far apart in every revolute joint."""
RESOLUTION_PRISMATIC = 0.005
"""m: the same for a prismatic joint (a torso lift)."""
PRISMATIC_WEIGHT = 4.0
"""rad/m: a prismatic joint's metre counts as this many radians in the search's distance."""
STEP = 0.4
"""The search's extension step (its distance: radians, prismatic joints weighted)."""
CHECK_BUDGET = 3000
"""Configurations checked for collision by one search at most (its cost bound)."""
UNBOUNDED_SPREAD = math.pi
"""rad: an unbounded joint is sampled within this of the interval between start and goal."""


@njit(cache=True)
def _clearance(x_virtual, K, C, influence):  # type: ignore[no-untyped-def]
    """The smallest self-collision distance [m] at the virtual configuration ``x_virtual``
    (SI): the compiled forward kinematics (tables ``K``) and distances (tables and buffers
    ``C``); exact below ``influence``, a lower bound ≥ ``influence`` above."""
    active, jparent, jplacement, jtype, jaxis, jsrc, jcoef, jv, oMi, Jc = K
    joint, local, kind, param, bound, pairs, world, dist, wa, wb, normal = C
    forward(x_virtual, active, jparent, jplacement, jtype, jaxis, jsrc, jcoef, jv, oMi, Jc)
    c = collision_distances(
        oMi, joint, local, kind, param, bound, pairs, influence, world, dist, wa, wb, normal
    )
    return dist[c] if c >= 0 else math.inf


@njit(cache=True)
def _clear_at(x_virtual, active, a, b, t, threshold, K, C):  # type: ignore[no-untyped-def]
    """Whether the configuration a + t (b − a) keeps every pair ``threshold`` [m] apart."""
    for i in range(a.shape[0]):
        x_virtual[active[i]] = a[i] + t * (b[i] - a[i])
    return _clearance(x_virtual, K, C, threshold) >= threshold


@njit(cache=True)
def _leg_clear(  # type: ignore[no-untyped-def]
    x_virtual, active, a, b, inv_resolution, threshold, end_threshold, K, C, budget
):
    """Whether the straight leg from ``a`` to ``b`` (active coordinates, SI) keeps every
    collision pair at least ``threshold`` [m] apart, checked at ``n`` evenly spaced
    configurations (``a`` excluded, ``b`` included; ``n`` so that no coordinate moves more than
    ``1/inv_resolution`` between two; ``b`` itself at least ``end_threshold`` apart), in
    bisection order (a collision is found early), at most ``budget`` of them. ``x_virtual``:
    the virtual configuration of the other slots (a work copy). Returns (clear, configurations
    checked); not clear when the budget ran out."""
    span = 0.0
    for i in range(a.shape[0]):
        span = max(span, abs(b[i] - a[i]) * inv_resolution[i])
    n = max(1, math.ceil(span))
    if budget < 1:
        return False, 0
    if not _clear_at(x_virtual, active, a, b, 1.0, end_threshold, K, C):  # the far end first
        return False, 1
    checked = 1
    top = 1  # the smallest power of two ≥ n
    while top < n:
        top *= 2
    stride = top // 2  # then k/n for the odd multiples k of top/2, top/4, …, 1 below n
    while stride >= 1:
        k = stride
        while k < n:
            if checked >= budget:
                return False, checked
            checked += 1
            if not _clear_at(x_virtual, active, a, b, k / n, threshold, K, C):
                return False, checked
            k += 2 * stride
        stride //= 2
    return True, checked


class PathResult:
    """A path found by :meth:`EscapePathPlanner.plan`: ``waypoints`` (legs' ends, the last the
    goal; active coordinates, SI, in O), ``checks`` (configurations checked), ``nodes`` (the
    search trees' size), ``direct`` (the straight line was clear)."""

    def __init__(
        self, waypoints: list[np.ndarray] | None, checks: int, nodes: int, direct: bool
    ) -> None:
        self.waypoints = waypoints
        self.checks = checks
        self.nodes = nodes
        self.direct = direct

    @property
    def found(self) -> bool:
        return self.waypoints is not None


class EscapePathPlanner:
    """The path search of one robot (its own kinematics and collision buffers: the cycle's are
    left untouched)."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        kin = Kinematics(robot)
        self._kin = kin
        col = CollisionKinematics(robot, kin.pin, 0.1)
        self._col = col
        self._K = (
            np.ascontiguousarray(kin._active, dtype=np.int64),
            kin._jparent, kin._jplacement, kin._jtype, kin._jaxis, kin._jsrc, kin._jcoef,
            kin._jv, kin._oMi, kin._Jc,
        )  # fmt: skip
        self._C = (
            col.joint, col.local, col.kind, col.param, col.bound, col.pairs,
            col.world, col.distance, col.witness_a, col.witness_b, col.normal,
        )  # fmt: skip
        self._active = np.array(robot.active, dtype=np.int64)
        prismatic = np.array([robot.slots[k].unit == "mm" for k in robot.active])
        self._inv_resolution = np.where(
            prismatic, 1.0 / RESOLUTION_PRISMATIC, 1.0 / RESOLUTION_REVOLUTE
        )
        self.weight = np.where(prismatic, PRISMATIC_WEIGHT, 1.0)  # the search's distance, per unit
        self._has_pairs = bool(robot.collision.pairs)

    # ------------------------------------------------------------------ checks
    def clearance(self, x_virtual: np.ndarray, x_active: np.ndarray) -> float:
        """The smallest self-collision distance [m] at the active coordinates ``x_active``
        (SI), the other slots of the virtual configuration from ``x_virtual`` (SI)."""
        if not self._has_pairs:
            return math.inf
        x = x_virtual.copy()
        x[self._active] = x_active
        return float(_clearance(x, self._K, self._C, 1.0))

    def _leg(
        self,
        x_virtual: np.ndarray,
        a: np.ndarray,
        b: np.ndarray,
        threshold: float,
        end_threshold: float,
        budget: int,
    ) -> tuple[bool, int]:
        if not self._has_pairs:
            return True, 0
        clear, checked = _leg_clear(
            x_virtual, self._active, a, b, self._inv_resolution, threshold, end_threshold,
            self._K, self._C, budget,
        )  # fmt: skip
        return bool(clear), int(checked)

    # ------------------------------------------------------------------ search
    def plan(
        self,
        x_virtual: np.ndarray,
        start: np.ndarray,
        goal: np.ndarray,
        planned: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        threshold: float,
        seed: int,
        budget: int = CHECK_BUDGET,
    ) -> PathResult:
        """A path from ``start`` to ``goal`` (active coordinates, SI, in O) that keeps every
        collision pair ``threshold`` [m] apart (the first leg: at least as far as ``start``
        is, when that is less), moving the coordinates ``planned`` (bool, active) within
        [``lower``, ``upper``] (an unbounded one within :data:`UNBOUNDED_SPREAD` of its
        start–goal interval, a prismatic one within that interval); the other coordinates are
        left at ``goal``'s values in every waypoint (the caller interpolates them).
        ``x_virtual``: the virtual configuration (SI) of the slots that are not active. At most
        ``budget`` configurations are checked; RRT-Connect from both ends with the random
        generator of ``seed``, then greedy shortcutting."""
        work = np.asarray(x_virtual, dtype=float).copy()
        start = np.asarray(start, dtype=float)
        goal = np.asarray(goal, dtype=float)
        cols = np.flatnonzero(planned)
        d0 = self.clearance(work, start)
        first = min(threshold, d0 - 5e-4)  # the first leg may start closer (at the stall)
        checks = 0

        def leg(a: np.ndarray, b: np.ndarray, from_start: bool) -> bool:
            nonlocal checks
            near = first if from_start else threshold  # the far end: threshold in any case
            ok, used = self._leg(work, a, b, near, threshold, budget - checks)
            checks += used
            return ok

        if leg(start, goal, True):
            return PathResult([goal.copy()], checks, 2, True)
        rng = np.random.default_rng(seed)
        lo, hi = np.asarray(lower, dtype=float)[cols], np.asarray(upper, dtype=float)[cols]
        s, g = start[cols], goal[cols]
        band_lo, band_hi = np.minimum(s, g), np.maximum(s, g)
        prismatic = self.weight[cols] != 1.0
        lo = np.where(np.isfinite(lo), lo, band_lo - UNBOUNDED_SPREAD)
        hi = np.where(np.isfinite(hi), hi, band_hi + UNBOUNDED_SPREAD)
        lo = np.where(prismatic, band_lo, lo)  # a torso lift: between start and goal only
        hi = np.where(prismatic, band_hi, hi)
        weight = self.weight[cols]
        # the trees: nodes (full active vectors), parents; tree 0 grows from start
        nodes: list[list[np.ndarray]] = [[start.copy()], [goal.copy()]]
        parents: list[list[int]] = [[-1], [-1]]
        keys: list[list[np.ndarray]] = [[s * weight], [g * weight]]

        def nearest(t: int, key: np.ndarray) -> int:
            d = np.sum((np.asarray(keys[t]) - key) ** 2, axis=1)
            return int(np.argmin(d))

        def extend(t: int, target: np.ndarray) -> tuple[int, bool]:
            """One step of tree ``t`` toward ``target`` (planned coordinates): (the new node or
            −1, reached ``target``)."""
            key = target * weight
            i = nearest(t, key)
            base = nodes[t][i]
            delta = key - keys[t][i]
            length = float(np.sqrt(delta @ delta))
            reached = length <= STEP
            new_key = key if reached else keys[t][i] + delta * (STEP / length)
            new = goal.copy()
            new[cols] = new_key / weight
            ok = leg(base, new, i == 0) if t == 0 else leg(new, base, False)
            if not ok:
                return -1, False
            nodes[t].append(new)
            parents[t].append(i)
            keys[t].append(new_key)
            return len(nodes[t]) - 1, reached

        joined: tuple[int, int] | None = None
        t = 0
        while checks < budget:
            sample = rng.uniform(lo, hi)
            j, _ = extend(t, sample)
            if j >= 0:  # connect the other tree toward the new node, step by step
                target = nodes[t][j][cols]
                while checks < budget:
                    k, reached = extend(1 - t, target)
                    if k < 0:
                        break
                    if reached:
                        joined = (j, k) if t == 0 else (k, j)
                        break
                if joined is not None:
                    break
            t = 1 - t
        n_nodes = len(nodes[0]) + len(nodes[1])
        if joined is None:
            return PathResult(None, checks, n_nodes, False)
        path: list[np.ndarray] = []
        i = joined[0]
        while i >= 0:
            path.append(nodes[0][i])
            i = parents[0][i]
        path.reverse()
        i = parents[1][joined[1]]  # the joint node itself is path[-1]
        while i >= 0:
            path.append(nodes[1][i])
            i = parents[1][i]
        # greedy shortcutting: from each kept node, the farthest node a clear leg reaches
        short = [path[0]]
        i = 0
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not (checks < budget and leg(path[i], path[j], i == 0)):
                j -= 1
            short.append(path[j])
            i = j
        return PathResult([p.copy() for p in short[1:]], checks, n_nodes, False)
