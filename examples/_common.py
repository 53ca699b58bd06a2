"""Shared helpers of the examples: a comfortable start pose, smooth (quintic) targets, the
closed loop of the high-gain sample system, and pass/fail checks against the spec's tolerances.

Port units throughout: mm and degree. ``xyzR`` ports hold 24 values (right x, y, z, right R
row-major, then the same for the left hand); ``redun`` ports hold 8 values (vehicle x, y [mm],
θ, waist rx, ry, rz, right elbow, left elbow [deg]). Slot indices of ``q`` are always asked
from the robot description, never hard-coded.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

import redundancy as rd
from redundancy.components.quintic import quintic_blend

Vec = NDArray[np.float64]

ARMS = ("right", "left")
BLOCK = {"right": 0, "left": 12}  # start of each hand's 12 values on the xyzR ports

# Spec Part B tolerances (port units)
POSITION_TOL = 0.1  # mm, converged control point
ANGLE_TOL = 0.01  # deg, converged control point, converged redundant angle
VEHICLE_TOL = 0.1  # mm, converged vehicle translation
HELD_MOVING_TOL = 0.5  # mm, held control point while the robot moves
HELD_REST_TOL = 0.1  # mm, held control point at rest


def ok(result: rd.ReturnID) -> None:
    """Stop when a service call was rejected (``ReturnID.id`` ≠ 0); its comment says why."""
    if not result.ok:
        raise SystemExit(f"service call rejected ({result.id}): {result.comment}")


def start_pose(core: rd.RedundancySolutionCore) -> Vec:
    """A comfortable start (port units): the robot file's ``home`` (SmartPal5: both arms
    J1 = 20°, J2 = −10°, J4 = 60°; with q = 0 the arms hang straight and the elbow angle is
    undefined)."""
    return core.robot.home_port()


def hand(xyzR: Vec, arm: str) -> tuple[Vec, Vec]:
    """Position [mm] and 3 × 3 rotation of ``arm``'s control point on an xyzR port."""
    b = BLOCK[arm]
    return xyzR[b : b + 3].copy(), xyzR[b + 3 : b + 12].reshape(3, 3).copy()


def moved(
    xyzR: Vec,
    arm: str,
    shift_mm: Sequence[float] = (0.0, 0.0, 0.0),
    rotvec_deg: Sequence[float] = (0.0, 0.0, 0.0),
) -> Vec:
    """``xyzR`` with ``arm``'s control point shifted (world axes, mm) and turned about its own
    point by the rotation vector ``rotvec_deg`` (world axes, degree)."""
    out = np.array(xyzR, dtype=float)
    p, R = hand(out, arm)
    turn = Rotation.from_rotvec(np.radians(rotvec_deg)).as_matrix()
    b = BLOCK[arm]
    out[b : b + 3] = p + np.asarray(shift_mm, dtype=float)
    out[b + 3 : b + 12] = (turn @ R).ravel()
    return out


def pose_error(a: Vec, b: Vec, arm: str) -> tuple[float, float]:
    """Distance [mm] and rotation angle [deg] between ``arm``'s control points of two xyzR."""
    pa, Ra = hand(a, arm)
    pb, Rb = hand(b, arm)
    angle = Rotation.from_matrix(Ra.T @ Rb).magnitude()
    return float(np.linalg.norm(pa - pb)), math.degrees(float(angle))


def blend_poses(a: Vec, b: Vec, s: float) -> Vec:
    """Pose interpolation at s ∈ [0, 1] of two xyzR: positions linearly, rotations along the
    geodesic R_a·exp(s·log(R_aᵀR_b))."""
    out = np.array(a, dtype=float)
    for arm in ARMS:
        pa, Ra = hand(a, arm)
        pb, Rb = hand(b, arm)
        rel = Rotation.from_matrix(Ra.T @ Rb).as_rotvec()
        k = BLOCK[arm]
        out[k : k + 3] = pa + s * (pb - pa)
        out[k + 3 : k + 12] = (Ra @ Rotation.from_rotvec(s * rel).as_matrix()).ravel()
    return out


@dataclass
class Phase:
    """What one :meth:`Loop.move` measured (port units)."""

    cycles: int = 0
    converged_at: float | None = None  # s after the target stopped that status_out[0] became 1
    track_mm: dict[str, float] = field(default_factory=dict)  # max tracking error while moving
    track_deg: dict[str, float] = field(default_factory=dict)
    final_mm: dict[str, float] = field(default_factory=dict)  # at the end, against the goal
    final_deg: dict[str, float] = field(default_factory=dict)
    held_moving_mm: dict[str, float] = field(default_factory=dict)  # held hands, max drift
    held_rest_mm: dict[str, float] = field(default_factory=dict)  # held hands, at the end
    held_rest_deg: dict[str, float] = field(default_factory=dict)
    redun_error: Vec = field(default_factory=lambda: np.zeros(0))  # |redun_cur − goal| at the end
    redun_min: Vec = field(default_factory=lambda: np.zeros(0))  # range of redun_cur_out
    redun_max: Vec = field(default_factory=lambda: np.zeros(0))
    min_condition: float = 1.0


class Loop:
    """The closed loop of the high-gain sample system: the next ``q_cur_in`` is this cycle's
    ``q_ref_out``. Checks every cycle that no joint leaves its limits or exceeds its velocity
    limit, and that the uncontrolled joints named in ``frozen`` stay bit-identical."""

    def __init__(self, core: rd.RedundancySolutionCore, q: Vec) -> None:
        self.core = core
        self.q = np.array(q, dtype=float)
        self.t = 0.0
        self.failures: list[str] = []
        robot = core.robot
        self._active = list(robot.active)
        self._to_si = robot.to_si[self._active]
        self._lower, self._upper, self._speed = robot.active_limits
        vx, vy, _ = robot.active_vehicle
        self._planar = (vx, vy, robot.vehicle.max_speed)
        self.violations = 0
        self.refresh()

    def refresh(self) -> None:
        """Read xyzR_out and redun_cur_out at the current q: one cycle whose command is not
        applied (the targets are unknown before the first cycle, or after the original frame O
        or a control-point offset changed)."""
        x = np.zeros(24)
        for arm in ARMS:
            x[BLOCK[arm] + 3 : BLOCK[arm] + 12] = np.eye(3).ravel()
        out = self.core.execute(self.q, x)
        if out.error is not None or out.xyzR_out is None or out.redun_cur_out is None:
            raise SystemExit(f"cycle rejected: {out.error}")
        self.xyzR, self.redun = out.xyzR_out, out.redun_cur_out

    def _guard(self, q_old: Vec, q_new: Vec) -> None:
        """Count hard-guarantee violations of one command (SI, small float margins)."""
        dt = self.core.period
        old, new = q_old[self._active] * self._to_si, q_new[self._active] * self._to_si
        step = np.abs(new - old)
        bad = np.any(step > self._speed * dt * (1 + 1e-9) + 1e-12)
        bad |= np.any((new < self._lower - 1e-9) | (new > self._upper + 1e-9))
        vx, vy, vmax = self._planar
        bad |= math.hypot(step[vx], step[vy]) > vmax * dt * (1 + 1e-9) + 1e-12
        self.violations += int(bad)

    def move(
        self,
        goal_xyzR: Vec | None = None,
        goal_redun: Vec | None = None,
        duration: float = 2.0,
        settle: float = 2.0,
        held: Sequence[str] = (),
        frozen: Sequence[int] = (),
        reference: Vec | None = None,
    ) -> Phase:
        """Quintic motion of the targets from the current values to the goals in ``duration``
        seconds, then up to ``settle`` seconds at the goal until ``status_out[0]`` = 1 (plus a
        few cycles). ``held`` arms are measured against their pose in ``reference`` (default: at
        the start); ``frozen`` slots must not change at all. A goal left None stays put."""
        core, dt = self.core, self.core.period
        x0, r0 = self.xyzR.copy(), self.redun.copy()
        gx = x0 if goal_xyzR is None else np.asarray(goal_xyzR, float)
        gr = None if goal_redun is None else np.asarray(goal_redun, float)
        ref = x0 if reference is None else np.asarray(reference, float)
        q_frozen = self.q[list(frozen)].copy()
        t_stop = self.t + duration
        ph = Phase(redun_min=self.redun.copy(), redun_max=self.redun.copy())
        moving = [a for a in ARMS if a not in held]
        for d in (ph.track_mm, ph.track_deg):
            d.update(dict.fromkeys(moving, 0.0))
        ph.held_moving_mm = dict.fromkeys(held, 0.0)
        previous: Vec | None = None
        extra = 5  # cycles after convergence
        n_move, n_max = round(duration / dt), round((duration + settle) / dt)
        for k in range(n_max + 1):
            s = quintic_blend(k / n_move) if n_move else 1.0
            target = blend_poses(x0, gx, s)
            redun = None if gr is None else r0 + s * (gr - r0)
            out = core.execute(self.q, target, redun)
            if out.error is not None or out.q_ref_out is None:
                self.failures.append(f"cycle rejected: {out.error}")
                break
            assert out.xyzR_out is not None and out.redun_cur_out is not None
            self.xyzR, self.redun = out.xyzR_out, out.redun_cur_out
            np.minimum(ph.redun_min, self.redun, out=ph.redun_min)
            np.maximum(ph.redun_max, self.redun, out=ph.redun_max)
            ph.min_condition = min(ph.min_condition, float(out.status_out[1]))
            if previous is not None and k <= n_move:  # where the last command was meant to go
                for arm in moving:
                    mm, deg = pose_error(self.xyzR, previous, arm)
                    ph.track_mm[arm] = max(ph.track_mm[arm], mm)
                    ph.track_deg[arm] = max(ph.track_deg[arm], deg)
            for arm in held:
                drift, turn = pose_error(self.xyzR, ref, arm)
                ph.held_moving_mm[arm] = max(ph.held_moving_mm[arm], drift)
                ph.held_rest_mm[arm], ph.held_rest_deg[arm] = drift, turn
            previous = target
            if k >= n_move and out.status_out[0] == 1.0:
                if ph.converged_at is None:
                    ph.converged_at = max(0.0, self.t - t_stop)
                extra -= 1
            if extra == 0:
                break
            self._guard(self.q, out.q_ref_out)
            if np.any(out.q_ref_out[list(frozen)] != q_frozen):
                self.failures.append("a frozen slot moved")
            self.q = out.q_ref_out
            self.t += dt
            ph.cycles += 1
        for arm in moving:
            ph.final_mm[arm], ph.final_deg[arm] = pose_error(self.xyzR, gx, arm)
        if gr is not None:
            ph.redun_error = np.abs(self.redun - gr)
        return ph

    def check(
        self, label: str, value: float, limit: float, unit: str, at_least: bool = False
    ) -> None:
        """Print ``label: value unit (≤ limit)`` and remember a failure when value > limit (or
        value < limit with ``at_least``)."""
        ok = value >= limit if at_least else value <= limit
        sign = "≥" if at_least else "≤"
        print(f"  {label:<36} {value:10.4f} {unit:<3} ({sign} {limit:g}) {'ok' if ok else 'FAIL'}")
        if not ok:
            self.failures.append(f"{label}: {value:.4g} {unit}, expected {sign} {limit:g}")

    def check_status(self, ph: Phase) -> None:
        """``status_out[0]`` must have reported convergence after the target stopped."""
        if ph.converged_at is None:
            self.failures.append("status_out[0] never reported convergence")
        when = (
            "never"
            if ph.converged_at is None
            else f"{ph.converged_at:.2f} s after the target stopped"
        )
        print(f"  converged (status_out[0] = 1) {when}; min σmin/σmax {ph.min_condition:.3f}")

    def check_converged(self, ph: Phase, arms: Sequence[str]) -> None:
        """The spec's convergence tolerances for the moving control points."""
        self.check_status(ph)
        for arm in arms:
            print(
                f"  {arm} hand: max tracking error while moving {ph.track_mm[arm]:.3f} mm "
                f"/ {ph.track_deg[arm]:.4f}°"
            )
            self.check(f"{arm} hand final position error", ph.final_mm[arm], POSITION_TOL, "mm")
            self.check(f"{arm} hand final angle error", ph.final_deg[arm], ANGLE_TOL, "deg")

    def check_held(self, ph: Phase) -> None:
        for arm, drift in ph.held_moving_mm.items():
            self.check(f"{arm} hand held: drift while moving", drift, HELD_MOVING_TOL, "mm")
            self.check(f"{arm} hand held: drift at rest", ph.held_rest_mm[arm], HELD_REST_TOL, "mm")
            self.check(f"{arm} hand held: turn at rest", ph.held_rest_deg[arm], ANGLE_TOL, "deg")

    def check_redundant(self, ph: Phase, names: Sequence[str]) -> None:
        """Self-motion targets reached: the named redundant axes within 0.1 mm / 0.01°."""
        robot = self.core.robot
        for name in names:
            axis = robot.redundant[robot.redundant_index(name)]
            tol = VEHICLE_TOL if axis.unit == "mm" else ANGLE_TOL
            self.check(f"{name} final error", float(ph.redun_error[axis.index]), tol, axis.unit)

    def finish(self) -> None:
        """Print the verdict; exit 1 when any check failed."""
        if self.violations:
            self.failures.append(f"{self.violations} cycles broke a joint or velocity limit")
        print(f"simulated {self.t:.2f} s; limit or velocity violations: {self.violations}")
        if self.failures:
            print("FAILED: " + "; ".join(self.failures))
            sys.exit(1)
        print("OK")
