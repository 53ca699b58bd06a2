"""A seeded fuzzer of the core in closed loop: random modes, service calls with good and bad
arguments, corrupted port data (NaN, ±Inf, ±1e300, values beyond their plausible range, wrong
lengths, rotations that are not rotations) and plausible but unusual measurements (a slot beyond
its joint range, a jump, a loop delay). Every cycle is checked against the hard guarantees:

* ``execute`` raises nothing and outputs no NaN/Inf;
* a cycle whose inputs were corrupted is rejected and keeps the previous command exactly; a
  cycle whose inputs were plausible is never rejected;
* every command is within the joint limits and within the velocity limits of the previous
  command (the vehicle's x, y: the norm of both);
* a service call is accepted exactly when its arguments are good.

``tests/core/test_fuzz.py`` runs 10⁴ cycles; ``python -m benchmarks --fuzz`` runs 10⁶.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

import redundancy as rd
from redundancy.components.ports import port_catalog

from .loop import comfortable_pose

CORE = "RedundancySolutionCore"
IDENTITY24 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] * 2
BAD_KINDS = ("nan", "inf", "huge", "beyond", "length", "rotation")
ODD_KINDS = ("beyond_limits", "jump", "delay")


@dataclass
class FuzzReport:
    """What a run did, and every violation it found (empty: all guarantees held)."""

    cycles: int = 0
    corrupted: int = 0
    rejected: int = 0
    odd_measurements: int = 0
    service_calls: int = 0
    refused_calls: int = 0
    violations: list[str] = field(default_factory=list)

    def fail(self, cycle: int, text: str) -> None:
        if len(self.violations) < 20:
            self.violations.append(f"cycle {cycle}: {text}")


class CoreFuzzer:
    """Drives one core with inputs drawn from ``seed``; :meth:`run` returns the report."""

    def __init__(self, core: rd.RedundancySolutionCore, seed: int) -> None:
        self.core = core
        self.rng = np.random.default_rng(seed)
        r = core.robot
        lower, upper, velocity = r.slot_limits
        to_si = r.to_si
        self.lower, self.upper = lower / to_si, upper / to_si
        self.step = velocity * core.period / to_si
        self.xy = [r.index("vehicle_x"), r.index("vehicle_y")]
        self.planar = r.vehicle.max_speed * core.period * 1e3
        ports = port_catalog(r)
        self.layouts = {p: ports.layout(CORE, p) for p in ("q_cur_in", "xyzR_in", "redun_ref_in")}
        self.report = FuzzReport()
        first = core.execute(comfortable_pose(core), IDENTITY24)
        assert first.q_ref_out is not None and first.xyzR_out is not None
        assert first.redun_cur_out is not None
        self.commands = [np.asarray(first.q_ref_out, float).copy()]
        self.xyzr = np.asarray(first.xyzR_out, float).copy()
        self.redun = np.asarray(first.redun_cur_out, float).copy()

    # ------------------------------------------------------------------ inputs
    def _target(self) -> np.ndarray:
        rng = self.rng
        target = self.xyzr.copy()
        for arm in range(2):
            b = 12 * arm
            scale = 300.0 if rng.random() < 0.02 else 5.0  # now and then a far step target
            target[b : b + 3] += rng.normal(0.0, scale, 3)
            rotation = pin.exp3(rng.normal(0.0, 0.02, 3)) @ target[b + 3 : b + 12].reshape(3, 3)
            target[b + 3 : b + 12] = rotation.ravel()
        return target

    def _corrupt(self, values: dict[str, Any], port: str, kind: str) -> None:
        rng = self.rng
        layout = self.layouts[port]
        data = np.asarray(values[port], float).copy()
        i = int(rng.integers(len(data)))
        if kind == "nan":
            data[i] = math.nan
        elif kind == "inf":
            data[i] = math.inf if rng.random() < 0.5 else -math.inf
        elif kind == "huge":
            data[i] = 1e300 if rng.random() < 0.5 else -1e300
        elif kind == "beyond":
            bounded = np.flatnonzero(np.isfinite(layout.upper))
            i = int(rng.choice(bounded))
            sign = 1.0 if rng.random() < 0.5 else -1.0
            bound = layout.upper[i] if sign > 0 else layout.lower[i]
            data[i] = bound + sign * (abs(bound) * rng.uniform(1e-6, 10.0) + 1e-3)
        elif kind == "length":
            data = data[:-1] if rng.random() < 0.5 else np.append(data, 0.0)
        elif not layout.poses:  # a rotation asked of a port without one
            data[i] = -1e300
        else:  # rotation: a rotation element changed well beyond the tolerance
            rows = layout.rotation_index
            r = rows[int(rng.integers(rows.shape[0]))]
            j = int(rng.choice(r))
            data[j] += rng.choice([-1.0, 1.0]) * rng.uniform(0.01, 2.0)
        values[port] = data

    def _odd(self, q: np.ndarray, kind: str) -> np.ndarray:
        """A plausible measurement: a slot beyond its joint range (within one turn), a slot
        that jumped inside its range, or the command of two cycles ago (a loop delay)."""
        rng = self.rng
        q = q.copy()
        bounded = np.flatnonzero(np.isfinite(self.upper))
        i = int(rng.choice(bounded))
        span = 300.0 if i not in self.xy else 50_000.0  # degree or mm
        if kind == "beyond_limits":
            if rng.random() < 0.5:
                q[i] = self.upper[i] + rng.uniform(0.0, span)
            else:
                q[i] = self.lower[i] - rng.uniform(0.0, span)
        elif kind == "jump":
            q[i] = rng.uniform(self.lower[i], self.upper[i])
        elif len(self.commands) > 2:
            q = self.commands[-3].copy()
        return q

    # ------------------------------------------------------------------ service calls
    def _service_call(self, cycle: int) -> None:
        rng = self.rng
        core = self.core
        which = int(rng.integers(5))
        good = rng.random() < 0.6
        if which == 0:
            mode = int(rng.integers(3)) if good else int(rng.choice([-1, 3, 7]))
            type_ = int(rng.integers(3))
            reply = core.select_mode(mode, type_, bool(rng.random() < 0.5))
        elif which == 1:
            flags = {f: bool(rng.random() < 0.6) for f in vars(rd.RedundantAxesMask())}
            mask: Any = rd.RedundantAxesMask(**flags) if good else {"vehicle_x": 1}
            reply = core.select_redundancy(mask)
        elif which == 2:
            reply = core.set_redundant_axes_limit(self._limits(good))
        elif which == 3:
            reply = core.set_control_point_offset(int(rng.integers(3)), self._offset(good))
        else:
            good = True
            reply = core.reset_original_frame()
        self.report.service_calls += 1
        self.report.refused_calls += reply.id != 0
        if (reply.id == 0) != good:
            self.report.fail(cycle, f"service call {which} good={good} got {reply}")

    def _limits(self, good: bool) -> rd.RedundantLimit:
        rng = self.rng
        values = {}
        for name, value in vars(self.core.default_limits()).items():
            lo = value.lower + rng.uniform(0.0, 0.3) * (value.upper - value.lower)
            hi = value.upper - rng.uniform(0.0, 0.3) * (value.upper - value.lower)
            values[name] = rd.LimitValue(upper=hi, lower=lo)
        if not good:
            name = str(rng.choice(list(values)))
            bad = values[name]
            broken = (
                rd.LimitValue(upper=bad.lower - 1.0, lower=bad.upper)
                if rng.random() < 0.5
                else rd.LimitValue(upper=math.nan, lower=bad.lower)
            )
            values[name] = broken
        return rd.RedundantLimit(**values)

    def _offset(self, good: bool) -> list[list[float]]:
        rng = self.rng
        T = np.zeros((3, 4))
        T[:, :3] = pin.exp3(rng.normal(0.0, 0.5, 3))
        T[:, 3] = rng.normal(0.0, 50.0, 3)
        if not good:
            kind = int(rng.integers(3))
            if kind == 0:
                T[0, 0] += 0.5  # not rigid
            elif kind == 1:
                T[int(rng.integers(3)), int(rng.integers(4))] = math.nan
            else:
                T[0, 3] = 1e300
        return T.tolist()

    # ------------------------------------------------------------------ one cycle
    def cycle(self, k: int) -> None:
        rng = self.rng
        report = self.report
        if rng.random() < 0.01:
            self._service_call(k)
        prev = self.commands[-1]
        values: dict[str, Any] = {
            "q_cur_in": prev.copy(),
            "xyzR_in": self._target(),
            "redun_ref_in": self.redun + rng.normal(0.0, 1.0, self.redun.shape)
            if rng.random() < 0.5
            else None,
        }
        corrupted = rng.random() < 0.15
        if corrupted:
            ports = [p for p, v in values.items() if v is not None]
            self._corrupt(values, str(rng.choice(ports)), str(rng.choice(BAD_KINDS)))
            report.corrupted += 1
        elif rng.random() < 0.05:
            values["q_cur_in"] = self._odd(prev, str(rng.choice(ODD_KINDS)))
            report.odd_measurements += 1
        out = self.core.execute(values["q_cur_in"], values["xyzR_in"], values["redun_ref_in"])
        report.cycles += 1
        report.rejected += out.error is not None
        self._check(k, out, prev, corrupted)

    def _check(self, k: int, out: rd.CycleOutput, prev: np.ndarray, corrupted: bool) -> None:
        report = self.report
        arrays = (out.q_ref_out, out.xyzR_out, out.redun_cur_out, out.status_out)
        if any(a is None or not np.all(np.isfinite(a)) for a in arrays):
            report.fail(k, "an output is missing or not finite")
            return
        q = np.asarray(out.q_ref_out, float)
        if corrupted:
            if out.error is None:
                report.fail(k, "corrupted inputs accepted")
            if not np.array_equal(q, prev):
                report.fail(k, "a rejected cycle changed the command")
            return
        if out.error is not None:
            report.fail(k, f"plausible inputs rejected: {out.error}")
            return
        tol = 1e-9
        outside = (q < self.lower - tol) | (q > self.upper + tol)
        if outside.any():
            names = [self.core.robot.slots[i].name for i in np.flatnonzero(outside)]
            report.fail(k, f"command outside the joint limits: {names}")
        change = np.abs(q - prev)
        change[self.xy] = 0.0
        if np.any(change > self.step * (1 + 1e-9) + 1e-12):
            i = int(np.argmax(change / self.step))
            report.fail(k, f"slot {i} moved {change[i]:.6g} > {self.step[i]:.6g} in one cycle")
        if math.hypot(*(q[self.xy] - prev[self.xy])) > self.planar * (1 + 1e-9):
            report.fail(k, "vehicle faster than its translational limit")
        self.commands = [*self.commands[-3:], q.copy()]
        assert out.xyzR_out is not None and out.redun_cur_out is not None
        self.xyzr = np.asarray(out.xyzR_out, float).copy()
        self.redun = np.asarray(out.redun_cur_out, float).copy()

    def run(self, cycles: int) -> FuzzReport:
        for k in range(cycles):
            self.cycle(k)
        return self.report
