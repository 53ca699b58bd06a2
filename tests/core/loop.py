"""A closed-loop harness for the core: the next cycle's q_cur_in is this cycle's q_ref_out (as in
the high-gain sample system), with every hard guarantee checked every cycle."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

import redundancy as rd
from redundancy.components.quintic import quintic_blend
from redundancy.model import SlotKind

DT = 0.01


quintic = quintic_blend
"""The quintic time law the loops' targets follow (the trajectory module's)."""


def comfortable_pose(core: rd.RedundancySolutionCore) -> np.ndarray:
    """Elbows bent, arms a little forward (port units)."""
    r = core.robot
    q = np.zeros(r.n_slots)
    for arm in ("right", "left"):
        s = r.arm_slots(arm)
        q[s[0]], q[s[1]], q[s[3]] = 20.0, -10.0, 60.0
    q[r.index("waist_ry")] = 10.0
    q[r.index("neck_j1")] = 5.0  # pass-through
    return q


def pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(position error [mm], orientation error [deg]) between two 12-value port poses."""
    pa, pb = a[:3], b[:3]
    Ra, Rb = a[3:12].reshape(3, 3), b[3:12].reshape(3, 3)
    return float(np.linalg.norm(pa - pb)), math.degrees(float(np.linalg.norm(pin.log3(Ra @ Rb.T))))


def displaced(pose12: np.ndarray, dp_mm: np.ndarray, rot_deg: np.ndarray) -> np.ndarray:
    out = pose12.copy()
    out[:3] += dp_mm
    R = pin.exp3(np.radians(rot_deg)) @ pose12[3:12].reshape(3, 3)
    out[3:12] = R.ravel()
    return out


def interpolate(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    """Pose12 interpolation (position linear, rotation geodesic) at fraction s."""
    out = a.copy()
    out[:3] = a[:3] + s * (b[:3] - a[:3])
    Ra, Rb = a[3:12].reshape(3, 3), b[3:12].reshape(3, 3)
    out[3:12] = (pin.exp3(s * pin.log3(Rb @ Ra.T)) @ Ra).ravel()
    return out


@dataclass
class Record:
    q: list[np.ndarray] = field(default_factory=list)
    xyzr: list[np.ndarray] = field(default_factory=list)
    redun: list[np.ndarray] = field(default_factory=list)
    status: list[np.ndarray] = field(default_factory=list)


class ClosedLoop:
    """Runs the core in closed loop and checks the hard guarantees every cycle."""

    def __init__(self, core: rd.RedundancySolutionCore, q0: np.ndarray) -> None:
        self.core = core
        self.q = q0.astype(float).copy()
        r = core.robot
        lower, upper, velocity = r.active_limits
        self.active = np.array(r.active)
        self.to_si = r.to_si
        self.lower = lower / self.to_si[self.active]
        self.upper = upper / self.to_si[self.active]
        self.max_step = velocity * core.period / self.to_si[self.active]
        self.vehicle = [r.index(n) for n in r.base_names]  # x, y, θ (none for a fixed base)
        self.lateral: list[float] = []  # a differential base's sideways step, every cycle [mm]
        self.passive = [s.index for s in r.slots if not s.kind.is_active]
        self.record = Record()
        self.frozen: list[int] = []  # slots that must stay bit-identical
        self.violations: list[str] = []

    def freeze(self, slots: list[int]) -> None:
        self.frozen = list(slots)

    def step(self, xyzr: np.ndarray, redun: np.ndarray | None = None) -> rd.CycleOutput:
        out = self.core.execute(self.q, xyzr, redun)
        assert out.error is None, out.error
        assert out.q_ref_out is not None
        q_new = np.asarray(out.q_ref_out, dtype=float)
        self._check(self.q, q_new)
        for arr in (q_new, out.xyzR_out, out.redun_cur_out, out.status_out):
            assert arr is not None and np.all(np.isfinite(arr)), "NaN/Inf in an output"
        self.record.q.append(q_new)
        assert out.xyzR_out is not None and out.redun_cur_out is not None
        self.record.xyzr.append(np.asarray(out.xyzR_out))
        self.record.redun.append(np.asarray(out.redun_cur_out))
        self.record.status.append(np.asarray(out.status_out))
        self.q = q_new
        return out

    def _check(self, q_old: np.ndarray, q_new: np.ndarray) -> None:
        a = self.active
        tol = 1e-9
        inside_old = (q_old[a] >= self.lower - tol) & (q_old[a] <= self.upper + tol)
        inside_new = (q_new[a] >= self.lower - tol) & (q_new[a] <= self.upper + tol)
        assert np.all(inside_new | ~inside_old), "a joint left its limits"
        step = np.abs(q_new[a] - q_old[a])
        assert np.all(step <= self.max_step * (1 + 1e-9) + 1e-12), (
            f"velocity limit exceeded: {np.max(step / self.max_step)} × limit"
        )
        vehicle = self.core.robot.vehicle
        if vehicle is not None:
            (dx, dy, dtheta), theta = (
                q_new[self.vehicle] - q_old[self.vehicle],
                q_old[self.vehicle[2]],
            )
            assert math.hypot(dx, dy) <= vehicle.max_speed * self.core.period * 1e3 * (1 + 1e-9)
            if vehicle.kind == "differential":  # no sideways step at the mid-step heading
                phi = math.radians(theta + dtheta / 2)
                lateral = abs(-math.sin(phi) * dx + math.cos(phi) * dy)
                self.lateral.append(lateral)
                assert lateral <= 1e-6, f"a differential base stepped {lateral} mm sideways"
        for s in self.frozen + self.passive:
            assert q_new[s] == q_old[s], f"slot {self.core.robot.slots[s].name} moved"

    def hand(self, arm: int) -> np.ndarray:
        """Latest xyzR_out pose12 of arm 0 (right) or 1 (left)."""
        return self.record.xyzr[-1][12 * arm : 12 * arm + 12]


def slots_of(core: rd.RedundancySolutionCore, *names: str) -> list[int]:
    return [core.robot.index(n) for n in names]


def vehicle_and_waist(core: rd.RedundancySolutionCore) -> list[int]:
    r = core.robot
    return [s.index for s in r.slots if s.kind.is_vehicle or s.kind == SlotKind.WAIST]


def dual_lockstep(
    robot: rd.RobotDescription,
) -> tuple[rd.RedundancySolutionCore, rd.RedundancySolutionCore, ClosedLoop]:
    """Mode 0 DUAL from ``robot``'s home: a reference core in a :class:`ClosedLoop` (limits and
    velocities checked every cycle) and a compiled core to run beside it on the same inputs."""
    ref = rd.RedundancySolutionCore(robot=robot, implementation="reference")
    fast = rd.RedundancySolutionCore(robot=robot)
    for core in (ref, fast):
        core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False)
    return ref, fast, ClosedLoop(ref, robot.home_port())
