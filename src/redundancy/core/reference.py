"""The reference implementation of one cycle (NumPy): the tasks of the selected motion
function, the prioritised solver step with its limits, and the command's limits.

:class:`ReferenceCycle` is mixed into :class:`~.core.RedundancySolutionCore`, which owns the
state it reads and writes (declared below) and chooses between it and the compiled cycle
(:mod:`.compiled`, the same arithmetic in numba: ``tests/core/test_compiled.py``). Units: SI
inside, port units (mm, degree) at ``q_port``/``q_ref`` and the ports.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..kinematics import Kinematics, OriginalFrame
from ..kinematics.collision import CollisionKinematics
from ..model import RobotDescription
from ..model.ports import PortLayout, from_si, poses_from_port, poses_to_port
from ..solver import StepProblem, SwivelLimit, solve_step
from ..solver.differential import drive_columns, drive_step
from ..solver.limit_avoidance import preferred_step_reference
from .config import CoreConfig
from .escape import attraction_step_reference
from .output import CycleOutput
from .plan import ARM_HELD, ARM_MOVING, ELBOW_HOLD, ELBOW_NONE, CyclePlan
from .tasks import Task, coordinate_task, pose_task, swivel_task

__all__ = ["SWIVEL_MARGIN", "ReferenceCycle"]

SWIVEL_MARGIN = 5e-5  # rad: the linearised swivel-limit rows aim this far inside the range


def _cap_planar(q_ref: np.ndarray, ref: np.ndarray, vs0: int, vs1: int, limit: float) -> None:
    """Scale the vehicle's (x, y) change from ``ref`` so that its norm is at most ``limit``
    (scaled together, a differential base's step keeps its heading; nothing for a fixed base,
    ``vs0`` < 0)."""
    if vs0 < 0:
        return
    ex, ey = q_ref[vs0] - ref[vs0], q_ref[vs1] - ref[vs1]
    norm = math.hypot(ex, ey)
    if norm > limit:
        q_ref[vs0] = ref[vs0] + ex * limit / norm
        q_ref[vs1] = ref[vs1] + ey * limit / norm


class ReferenceCycle:
    """One cycle in NumPy (:meth:`_cycle`), for the core that mixes it in."""

    # the core's state (set by RedundancySolutionCore.__init__; SI unless stated)
    config: CoreConfig
    period: float
    robot: RobotDescription
    kinematics: Kinematics
    _check: Kinematics  # verifies swivel limits at the commanded configuration
    collision: CollisionKinematics
    _plan: CyclePlan
    _frame: OriginalFrame
    _to_si: np.ndarray  # port units → SI, per slot
    _redundant_to_si: np.ndarray
    _active: np.ndarray  # active slots
    _n: int  # active coordinates
    _vehicle: tuple[int, int, int]  # active columns of the vehicle's x, y, θ (−1: none)
    _vehicle_slots: list[int]
    _differential: bool
    _velocity: np.ndarray  # per active coordinate
    _weights: np.ndarray
    _model_lower: np.ndarray
    _model_upper: np.ndarray
    _slot_lower: np.ndarray  # port units
    _slot_upper: np.ndarray
    _slot_step: np.ndarray
    _layout_xyzr: PortLayout
    _layout_xyzr_out: PortLayout
    _layout_redun_out: PortLayout
    _last_q_port: np.ndarray | None
    _latch: np.ndarray
    _held_pose: np.ndarray
    _held_swivel: np.ndarray
    _redun_ref: np.ndarray
    _redun_init: np.ndarray
    _prev_q: np.ndarray
    _has_prev: np.ndarray
    _escape_arm: np.ndarray
    _escape_goal: np.ndarray
    _escape_gain: np.ndarray

    def _cycle(self, q_cur_in: Any, xyzR_in: Any, redun_ref_in: Any) -> CycleOutput:
        cfg = self.config
        dt = self.period
        q_port = np.array(getattr(q_cur_in, "data", q_cur_in), dtype=float)
        q_odom = q_port * self._to_si
        self._last_q_port = q_port
        x_virtual = q_odom.copy()
        vs = self._vehicle_slots
        if vs[0] >= 0:
            xo, yo, to = self._frame.to_original(q_odom[vs[0]], q_odom[vs[1]], q_odom[vs[2]])
            x_virtual[vs[0]], x_virtual[vs[1]], x_virtual[vs[2]] = xo, yo, to
        kin = self.kinematics
        kin.update(x_virtual)
        x = x_virtual[self._active]
        cJ, cb = self._collision_rows(kin)

        if self._latch[0]:
            self._held_pose[:] = kin.control_point
            self._latch[0] = 0
        if self._latch[1]:
            self._held_swivel[:] = kin.swivel
            self._latch[1] = 0
        if redun_ref_in is not None:
            ref = np.asarray(getattr(redun_ref_in, "data", redun_ref_in), float)
            self._redun_ref[:] = ref * self._redundant_to_si
            self._redun_init[0] = 1
        elif not self._redun_init[0]:
            self._redun_ref[:] = kin.redundant
            self._redun_init[0] = 1
        targets = poses_from_port(self._layout_xyzr, xyzR_in)

        plan = self._plan
        free, lower, upper = plan.free, plan.lower, plan.upper
        swivel_limits: list[SwivelLimit] = []
        strict: list[tuple[np.ndarray, np.ndarray]] = []
        tasks: list[tuple[np.ndarray, np.ndarray]] = []
        checks: list[tuple[float, float]] = []  # (error, tolerance) of every controlled quantity

        tolerances = (cfg.position_tolerance, cfg.angle_tolerance)
        speeds = (cfg.max_linear_speed * dt, cfg.max_angular_speed * dt)

        def add(task: Task, rows: list[tuple[np.ndarray, np.ndarray]] | None) -> None:
            checks.extend(task.errors)  # checked also where the rows are left out
            if rows is not None and task.e.size:
                rows.append((task.J, task.e))

        for a in range(kin.n_arms):
            current, jacobian = kin.control_point[a], kin.control_point_jacobian[a]
            if plan.arm_role[a] == ARM_HELD:
                add(pose_task(current, self._held_pose[a], jacobian, tolerances, None), strict)
            elif plan.arm_role[a] == ARM_MOVING:  # escaping: the attraction of §7.7 in its place
                task = pose_task(current, targets[a], jacobian, tolerances, speeds)
                add(task, None if self._escape_arm[a] else tasks)
        for a in range(kin.n_arms):
            if plan.elbow_task[a] == ELBOW_NONE or not kin.swivel_defined[a]:
                continue
            held = plan.elbow_task[a] == ELBOW_HOLD
            target = float(self._held_swivel[a] if held else self._redun_ref[plan.elbow_redun[a]])
            na, nb = kin.swivel_measure[a]
            swivel = swivel_task(
                float(kin.swivel[a]), target, kin.swivel_jacobian[a], (float(na), float(nb)),
                cfg.swivel_fade, cfg.redundant_angle_tolerance, speeds[1],
            )  # fmt: skip
            add(swivel, tasks)
        for col, i, tol in zip(plan.coord_cols, plan.coord_redun, plan.coord_tol, strict=True):
            task = coordinate_task(
                self._n, int(col), float(self._redun_ref[i]), float(x[col]), float(tol)
            )
            add(task, tasks)
        for a in range(kin.n_arms):
            if plan.swivel_limit[a] and kin.swivel_defined[a]:
                swivel_limits.append(
                    SwivelLimit(
                        kin.swivel_jacobian[a].copy(),
                        float(kin.swivel[a]),
                        float(plan.swivel_lo[a]) + SWIVEL_MARGIN,
                        float(plan.swivel_hi[a]) - SWIVEL_MARGIN,
                    )
                )

        def stack(rows: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
            if not rows:
                return np.zeros((0, self._n)), np.zeros(0)
            return np.vstack([J for J, _ in rows]), np.concatenate([e for _, e in rows])

        sJ, se = stack(strict)
        tJ, te = stack(tasks)
        vx, vy, vt = self._vehicle
        bounds = (lower, upper)
        if self._differential:  # solve for the forward distance v in place of (Δx, Δy)
            for J in (sJ, tJ, cJ, *(s.jacobian[None, :] for s in swivel_limits)):
                drive_columns(J, J.shape[0], vx, vy, float(x[vt]))
            free, lower, upper = free.copy(), lower.copy(), upper.copy()
            free[vy] = False
            lower[[vx, vy]], upper[[vx, vy]] = -math.inf, math.inf
        preferred = preferred_step_reference(
            x, free, lower, upper, self._velocity * dt, cfg.limit_margin, cfg.limit_gain
        )
        if self._escape_arm.any():
            preferred = preferred + attraction_step_reference(
                x,
                free,
                self._escape_goal,
                self._velocity * dt,
                float(self._escape_gain[0]),
                (vx, vy, vt) if self._differential else None,
            )
        problem = StepProblem(
            x=x,
            free=free,
            lower=lower,
            upper=upper,
            max_step=self._velocity * dt,
            strict_J=sJ,
            strict_e=se,
            task_J=tJ,
            task_e=te,
            weights=self._weights,
            planar=(vx, vy, float(self._velocity[vx] * dt)) if vx >= 0 else None,
            swivel_limits=swivel_limits,
            preferred=preferred,
            collision_J=cJ,
            collision_b=cb,
        )
        result = solve_step(problem, cfg.damping, cfg.max_iterations)
        self.collision.result[3] = result.collision_active
        dx = result.dx
        if self._differential:
            drive_step(x, dx, vx, vy, vt, bounds[0], bounds[1], True)
        if plan.swivel_limit.any():
            dx = self._respect_swivel_limits(x_virtual, dx)
            if self._differential:  # a shortened step turns less: lay it on its new heading
                drive_step(x, dx, vx, vy, vt, bounds[0], bounds[1], False)

        # command: q_ref = q_cur + Δ (the vehicle's Δ rotated from O back to odometry)
        dq = np.zeros(self.robot.n_slots)
        dq[self._active] = dx
        if vs[0] >= 0:
            c, s = math.cos(self._frame.theta), math.sin(self._frame.theta)
            dxo, dyo = dq[vs[0]], dq[vs[1]]
            dq[vs[0]], dq[vs[1]] = c * dxo - s * dyo, s * dxo + c * dyo
            self._keep_vehicle_in_range(q_odom, dq)
        q_ref = q_port + dq / self._to_si
        self._limit_command(q_port, q_ref, dq)
        converged = all(err <= tol for err, tol in checks)
        status = np.array([1.0 if converged else 0.0, float(result.condition)])
        xyzr_out = poses_to_port(self._layout_xyzr_out, kin.control_point)
        redun_out = from_si(self._layout_redun_out, kin.redundant)
        col = self.collision
        return CycleOutput(
            q_ref,
            xyzr_out,
            redun_out,
            status,
            None,
            col.min_distance * 1e3,
            col.closest_pair,
            result.collision_active > 0,
        )

    def _collision_rows(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """The self-collision distances at the kinematics' configuration and, with avoidance
        on, the inequality rows J_d Δx ≥ b of the pairs closer than the influence distance:
        b = −ξ dt (d − d_safe)/(d_influence − d_safe), the velocity damper over one period."""
        cfg = self.config
        col = self.collision
        col.update_pinocchio(kin.data)
        col.result[3] = 0.0
        if not cfg.collision_avoidance:
            col.result[2] = 0.0  # as the compiled cycle: no rows
            return np.zeros((0, self._n)), np.zeros(0)
        m = col.n_rows
        d = col.distance[col.row_pair[:m]]
        ds, di = cfg.collision_safe_distance, cfg.collision_influence_distance
        b = -cfg.collision_damper_speed * self.period * (d - ds) / (di - ds)
        return col.rows[:m].copy(), b

    def _limit_command(self, q_port: np.ndarray, q_ref: np.ndarray, dq: np.ndarray) -> None:
        """The limits of every slot of the command ``q_ref`` (in place, port units; ``q_port``
        the configuration solved from, ``dq`` the solver's step, SI):

        1. a slot the cycle does not move (uncontrolled: the other arm, a locked axis, the neck)
           is brought inside its range at no more than its velocity limit: a measurement
           outside the range is never echoed into the command;
        2. the velocity limits hold against the previous command too (in a loop with delay
           q_cur_in is older than that command; a measurement may have jumped);
        3. no slot is further outside its range than in the previous command.

        The vehicle's x and y share the translational limit (the norm of both changes)."""
        lo, hi, step = self._slot_lower, self._slot_upper, self._slot_step
        vs0, vs1 = self._vehicle_slots[0], self._vehicle_slots[1]
        still = dq == 0.0
        inside = np.minimum(np.maximum(q_port, lo), hi)
        q_ref[still] = np.clip(inside, q_port - step, q_port + step)[still]
        _cap_planar(q_ref, q_port, vs0, vs1, float(step[vs0]))
        if self._has_prev[0]:
            prev = self._prev_q
            planar = (vs0, vs1)
            for k in range(q_ref.shape[0]):
                if k not in planar:
                    q_ref[k] = min(max(q_ref[k], prev[k] - step[k]), prev[k] + step[k])
            _cap_planar(q_ref, prev, vs0, vs1, float(step[vs0]))
            np.clip(q_ref, np.minimum(lo, prev), np.maximum(hi, prev), out=q_ref)
        self._prev_q[:] = q_ref
        self._has_prev[0] = 1

    def _keep_vehicle_in_range(self, q_odom: np.ndarray, dq: np.ndarray) -> None:
        """Scale the vehicle's (x, y) step (odometry, SI, in place) so that the model's range of
        the odometry coordinates is never left, nor left further."""
        scale = 1.0
        for k, col in zip(self._vehicle_slots[:2], self._vehicle[:2], strict=True):
            cur, d = float(q_odom[k]), float(dq[k])
            lo, hi = float(self._model_lower[col]), float(self._model_upper[col])
            if d > 0 and cur + d > hi:
                scale = min(scale, max(0.0, (hi - cur) / d))
            elif d < 0 and cur + d < lo:
                scale = min(scale, max(0.0, (lo - cur) / d))
        if scale < 1.0:
            dq[self._vehicle_slots[0]] *= scale
            dq[self._vehicle_slots[1]] *= scale

    def _respect_swivel_limits(self, x_virtual: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """Shorten the step until every swivel angle at the commanded configuration is within its
        range, or no further out than now: the limit rows are linearised (their bounds are
        ``SWIVEL_MARGIN`` inside the range for the curvature), and ψ jumps by 180° where the
        arm passes through the straight configuration."""
        kin = self.kinematics
        step = dx.copy()
        for _ in range(12):
            y = x_virtual.copy()
            y[self._active] += step
            self._check.swivel[:] = kin.swivel
            self._check.update(y)
            ok = True
            for arm in range(kin.n_arms):
                lo, hi = float(self._plan.swivel_lo[arm]), float(self._plan.swivel_hi[arm])
                if not self._plan.swivel_limit[arm] or not self._check.swivel_defined[arm]:
                    continue
                now, new = float(kin.swivel[arm]), float(self._check.swivel[arm])
                if (new > hi and new > now) or (new < lo and new < now):
                    ok = False
            if ok:
                return step
            step *= 0.5
        return np.zeros_like(dx)
