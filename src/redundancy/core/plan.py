"""The cycle plan: what the service state (mode, type, HOLD, selection, limits) means for the
solver, computed once per service call and read by every cycle.

Both implementations of the cycle — the readable reference (``RedundancySolutionCore._cycle`` in
:mod:`.core`) and the compiled one (:mod:`.compiled`) — interpret the same plan, so the mode
logic lives here only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import RobotDescription
from .types import LimitValue, Mode, RightLeft

__all__ = [
    "ARM_HELD",
    "ARM_MOVING",
    "ARM_NONE",
    "ELBOW_FOLLOW",
    "ELBOW_HOLD",
    "ELBOW_NONE",
    "CyclePlan",
    "make_plan",
]

ARM_NONE, ARM_HELD, ARM_MOVING = 0, 1, 2  # control point: not controlled / strict hold / follows
ELBOW_NONE, ELBOW_HOLD, ELBOW_FOLLOW = 0, 1, 2  # ψ task: none / keep latched / follow redun_ref


@dataclass(frozen=True)
class CyclePlan:
    """Arrays over the n active coordinates and the arms (SI)."""

    free: np.ndarray  # (n,) bool: coordinates the solver may move
    lower: np.ndarray  # (n,) position bounds in O (the vehicle's model range is in odometry)
    upper: np.ndarray
    arm_role: np.ndarray  # (arms,) ARM_*
    elbow_task: np.ndarray  # (arms,) ELBOW_*
    elbow_redun: np.ndarray  # (arms,) index of each arm's elbow angle in redun_* ports
    coord_cols: np.ndarray  # (m,) active columns that follow redun_ref_in (modes 1, 2)
    coord_redun: np.ndarray  # (m,) their index in redun_* ports
    coord_tol: np.ndarray  # (m,) their convergence tolerance
    swivel_limit: np.ndarray  # (arms,) bool: the arm's elbow-angle limit is enforced
    swivel_lo: np.ndarray  # (arms,) rad
    swivel_hi: np.ndarray  # (arms,) rad


def make_plan(
    robot: RobotDescription,
    mode: Mode,
    type_: RightLeft,
    hold: bool,
    selection: dict[str, bool],
    limits: dict[str, LimitValue],
    model_lower: np.ndarray,
    model_upper: np.ndarray,
    redundant_tolerance: tuple[float, float],
) -> CyclePlan:
    """Plan of the motion function selected by ``mode``/``type_``/``hold`` (spec Part B).

    ``redundant_tolerance`` = (angle [rad], translation [m]) of the redundant-axis tasks.

    A differential base drives x and y together (its forward distance moves both unless the
    heading is a multiple of 90°), so in mode 0 it drives only when both are selected: with one
    of them left out, both stay exactly where they are (turning stays with θ's selection)."""
    arms = tuple(robot.arms)
    n = robot.n_active
    controlled = [0, 1] if type_ == RightLeft.DUAL else [int(type_)]
    others = [a for a in range(len(arms)) if a not in controlled]
    free = np.zeros(n, dtype=bool)
    for a in controlled:
        free[list(robot.active_arm(arms[a]))] = True
    lower, upper = model_lower.copy(), model_upper.copy()
    if robot.vehicle is not None:
        vx, vy, _ = robot.active_vehicle
        lower[[vx, vy]], upper[[vx, vy]] = -math.inf, math.inf
    arm_role = np.full(len(arms), ARM_NONE, dtype=np.int64)
    elbow_task = np.full(len(arms), ELBOW_NONE, dtype=np.int64)
    elbow_redun = np.array([robot.redundant_index(f"{a}_elbow") for a in arms], dtype=np.int64)
    swivel_limit = np.zeros(len(arms), dtype=bool)
    swivel_lo = np.full(len(arms), -math.inf)
    swivel_hi = np.full(len(arms), math.inf)
    cols: list[int] = []
    redun: list[int] = []
    tol: list[float] = []

    def column(name: str) -> int:
        return robot.active_index(name)

    if mode == Mode.CP:
        arm_role[controlled] = ARM_MOVING
        moving = list(controlled)
        if hold and type_ != RightLeft.DUAL:
            for a in others:
                free[list(robot.active_arm(arms[a]))] = True
                arm_role[a] = ARM_HELD
            moving += others
        drive = robot.base_names[:2]  # a differential base drives x and y together
        drive_free = robot.base_kind != "differential" or all(selection[n] for n in drive)
        for name in robot.redundant_coordinates:
            if selection[name] and (drive_free or name not in drive):
                c = column(name)
                free[c] = True
                si = robot.redundant[robot.redundant_index(name)].to_si
                lower[c] = max(lower[c], limits[name].lower * si)
                upper[c] = min(upper[c], limits[name].upper * si)
        for a in moving:
            elbow = f"{arms[a]}_elbow"
            if not selection[elbow]:
                elbow_task[a] = ELBOW_HOLD
            lim = limits[elbow]
            if lim.upper - lim.lower < 360.0:
                swivel_limit[a] = True
                swivel_lo[a], swivel_hi[a] = math.radians(lim.lower), math.radians(lim.upper)
    else:
        arm_role[controlled] = ARM_HELD if mode == Mode.REDUNDANT else ARM_MOVING
        for name in robot.redundant_coordinates:
            c = column(name)
            k = robot.redundant_index(name)
            free[c] = True
            cols.append(c)
            redun.append(k)
            translation = robot.redundant[k].unit == "mm"
            tol.append(redundant_tolerance[1] if translation else redundant_tolerance[0])
        elbow_task[controlled] = ELBOW_FOLLOW
    return CyclePlan(
        free=free,
        lower=lower,
        upper=upper,
        arm_role=arm_role,
        elbow_task=elbow_task,
        elbow_redun=elbow_redun,
        coord_cols=np.array(cols, dtype=np.int64),
        coord_redun=np.array(redun, dtype=np.int64),
        coord_tol=np.array(tol, dtype=float),
        swivel_limit=swivel_limit,
        swivel_lo=swivel_lo,
        swivel_hi=swivel_hi,
    )
