"""The reach benchmark (TRAC-IK's protocol): how many random reachable targets the closed loop
and :func:`~redundancy.ik.solve_ik` reach, and how fast.

* **Closed loop**: the core in mode 0 (CP), DUAL, every redundant axis selected, from the robot's
  ``home``, ``q_cur_in`` = the previous ``q_ref_out`` (the high-gain loop), the target held
  constant; reached when ``status_out[0]`` = 1 (both hands within 0.1 mm / 0.01°) within
  ``duration_s`` (30 s) of control.
* **solve_ik**: the same kind of targets, one hand (right) and both, from ``home``; solved when
  within 1e-6 m / 1e-5 rad with every joint in its limits (checked again here, not taken from the
  result). Its median time is compared with the median control cycle timed in the same run.

Used by ``redundancy reach`` and ``python -m benchmarks.reach``; the suite runs a small seeded
version (``tests/ik``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from redundancy.core.config import CoreConfig
from redundancy.core.core import RedundancySolutionCore
from redundancy.core.types import Mode, RightLeft
from redundancy.ik.solve import ik_solver
from redundancy.ik.targets import random_targets
from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription

__all__ = ["IKReach", "LoopReach", "closed_loop_reach", "ik_reach", "pose_errors"]


@dataclass
class LoopReach:
    """Closed-loop results: per target whether it was reached, after how many cycles, and the
    worst hand error at the end (mm, degree); the mean cycle time [s] over every cycle run."""

    robot: str
    reached: np.ndarray
    cycles: np.ndarray
    final_mm: np.ndarray
    final_deg: np.ndarray
    cycle_s: float
    period: float

    @property
    def rate(self) -> float:
        return float(np.mean(self.reached)) if self.reached.size else 0.0


@dataclass
class IKReach:
    """solve_ik results for one type (RIGHT or DUAL): success per target (checked), time [s],
    restarts, and the median control cycle [s] timed in the same run."""

    robot: str
    type: RightLeft
    solved: np.ndarray
    times: np.ndarray
    restarts: np.ndarray
    cycle_s: float
    failures: list[tuple[int, float, float]] = field(default_factory=list)

    @property
    def rate(self) -> float:
        return float(np.mean(self.solved)) if self.solved.size else 0.0


def pose_errors(kin: Kinematics, x_virtual: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """(arms × 2) position [m] and rotation [rad] errors of the control points at ``x_virtual``
    (SI, all slots) against ``targets`` (arms × 4 × 4)."""
    kin.update_compiled(x_virtual)
    out = np.zeros((kin.n_arms, 2))
    for a in range(kin.n_arms):
        T, G = kin.control_point[a], targets[a]
        out[a, 0] = float(np.linalg.norm(G[:3, 3] - T[:3, 3]))
        R = G[:3, :3] @ T[:3, :3].T
        out[a, 1] = math.acos(min(1.0, max(-1.0, 0.5 * (np.trace(R) - 1.0))))
    return out


def _hand_errors(xyzr_a: np.ndarray, xyzr_b: np.ndarray) -> tuple[float, float]:
    worst_mm, worst_deg = 0.0, 0.0
    for a in range(len(xyzr_a) // 12):
        pa, pb = xyzr_a[12 * a : 12 * a + 3], xyzr_b[12 * a : 12 * a + 3]
        Ra = xyzr_a[12 * a + 3 : 12 * a + 12].reshape(3, 3)
        Rb = xyzr_b[12 * a + 3 : 12 * a + 12].reshape(3, 3)
        c = 0.5 * (np.trace(Ra @ Rb.T) - 1.0)
        worst_mm = max(worst_mm, float(np.linalg.norm(pa - pb)))
        worst_deg = max(worst_deg, math.degrees(math.acos(min(1.0, max(-1.0, c)))))
    return worst_mm, worst_deg


def closed_loop_reach(
    robot: RobotDescription,
    n: int,
    seed: int = 0,
    duration_s: float = 30.0,
    period: float = 0.01,
    implementation: str = "compiled",
    progress: Callable[[int], None] | None = None,
    config: CoreConfig | None = None,
) -> LoopReach:
    """Run the closed loop on ``n`` random reachable dual-arm targets (see the module), with
    the core's ``config`` (default :class:`CoreConfig`)."""
    _, poses = random_targets(robot, n, seed)
    home = robot.home_port()
    cycles_max = round(duration_s / period)
    reached = np.zeros(n, dtype=bool)
    cycles = np.zeros(n, dtype=np.int64)
    final_mm, final_deg = np.zeros(n), np.zeros(n)
    total_s, total_cycles = 0.0, 0
    for k in range(n):
        core = RedundancySolutionCore(
            period=period, robot=robot, config=config, implementation=implementation
        )
        core.select_mode(Mode.CP, RightLeft.DUAL, False)
        q = home.copy()
        target = poses[k]
        out = None
        t0 = time.perf_counter()
        for c in range(cycles_max):
            out = core.execute(q, target)
            if out.q_ref_out is None:
                raise RuntimeError(f"target {k}: the core rejected the cycle: {out.error}")
            if out.status_out[0] == 1.0:
                reached[k] = True
                cycles[k] = c
                break
            q = out.q_ref_out
        else:
            cycles[k] = cycles_max
        total_s += time.perf_counter() - t0
        total_cycles += int(cycles[k]) + 1
        assert out is not None and out.xyzR_out is not None
        final_mm[k], final_deg[k] = _hand_errors(np.asarray(out.xyzR_out), target)
        if progress is not None:
            progress(k)
    return LoopReach(
        robot.name,
        reached,
        cycles,
        final_mm,
        final_deg,
        total_s / max(1, total_cycles),
        period,
    )


def _cycle_time(robot: RobotDescription, poses: np.ndarray, cycles: int = 400) -> float:
    """The median time [s] of one compiled control cycle of ``robot`` (DUAL CP, closed loop
    toward the first targets)."""
    core = RedundancySolutionCore(period=0.01, robot=robot)
    core.select_mode(Mode.CP, RightLeft.DUAL, False)
    q = robot.home_port()
    samples = []
    for c in range(cycles):
        target = poses[(c // 100) % len(poses)]
        t0 = time.perf_counter()
        out = core.execute(q, target)
        samples.append(time.perf_counter() - t0)
        q = out.q_ref_out if out.q_ref_out is not None else q
    return float(np.median(samples[20:]))


def ik_reach(
    robot: RobotDescription,
    n: int,
    type_: RightLeft = RightLeft.DUAL,
    seed: int = 0,
    progress: Callable[[int], None] | None = None,
) -> IKReach:
    """solve_ik on ``n`` random reachable targets from ``home`` (see the module); each result is
    checked here: the errors at the returned configuration and every joint within its limits."""
    _, poses = random_targets(robot, n, seed + 1_000_003)
    solver = ik_solver(robot)
    kin = Kinematics(robot)
    lower, upper, _ = robot.active_limits
    active = np.array(robot.active)
    arms = list(range(kin.n_arms)) if type_ == RightLeft.DUAL else [int(type_)]
    solver.solve(poses[0], type_)  # warm-up (numba cache)
    cycle_s = _cycle_time(robot, poses[:4])
    solved = np.zeros(n, dtype=bool)
    times, restarts = np.zeros(n), np.zeros(n, dtype=np.int64)
    failures: list[tuple[int, float, float]] = []
    targets_si = np.zeros((kin.n_arms, 4, 4))
    for k in range(n):
        res = solver.solve(poses[k], type_, seed=seed + k)
        times[k], restarts[k] = res.time_s, res.restarts
        x = res.q * robot.to_si
        xa = x[active]
        within = bool(np.all((xa >= lower - 1e-12) & (xa <= upper + 1e-12)))
        for a in range(kin.n_arms):
            block = poses[k][12 * a : 12 * a + 12]
            targets_si[a] = np.eye(4)
            targets_si[a, :3, :3] = block[3:].reshape(3, 3)
            targets_si[a, :3, 3] = block[:3] * 1e-3
        err = pose_errors(kin, x, targets_si)[arms]
        ok = within and float(err[:, 0].max()) <= 1e-6 and float(err[:, 1].max()) <= 1e-5
        solved[k] = ok and res.success
        if not solved[k]:
            failures.append((k, float(err[:, 0].max()) * 1e3, math.degrees(err[:, 1].max())))
        if progress is not None:
            progress(k)
    return IKReach(robot.name, type_, solved, times, restarts, cycle_s, failures)
