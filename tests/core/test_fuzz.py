"""The seeded fuzz of the core (see :mod:`tests.core.fuzz`): 10⁴ cycles of the compiled core,
2·10³ of the reference one, every hard guarantee checked every cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

import redundancy as rd

from .fuzz import IDENTITY24, CoreFuzzer
from .loop import comfortable_pose


@pytest.mark.parametrize(("implementation", "cycles"), [("compiled", 10_000), ("reference", 2_000)])
def test_fuzzed_closed_loop_keeps_every_guarantee(implementation: str, cycles: int) -> None:
    core = rd.RedundancySolutionCore(period=0.01, implementation=implementation)
    report = CoreFuzzer(core, seed=12).run(cycles)
    assert report.violations == []
    assert report.cycles == cycles
    # the fuzz exercised what it claims: corrupted inputs, odd measurements and service calls
    assert report.rejected == report.corrupted > cycles // 10
    assert report.odd_measurements > cycles // 50
    assert report.service_calls > cycles // 200 and 0 < report.refused_calls < report.service_calls


@pytest.mark.parametrize("implementation", ["compiled", "reference"])
def test_an_uncontrolled_slot_beyond_its_limits_is_never_echoed(implementation: str) -> None:
    """The issue's case: the left arm (not controlled in mode 0 RIGHT without HOLD) measured
    200° beyond its range is brought back at its velocity limit and never commanded beyond its
    range; 1e300 is refused and the command kept."""
    core = rd.RedundancySolutionCore(period=0.01, implementation=implementation)
    core.select_mode(rd.Mode.CP, rd.RightLeft.RIGHT, False)
    j = core.robot.arm_slots("left")[0]
    q = comfortable_pose(core)
    upper = math.degrees(core.robot.slot_limits[1][j])
    step = math.degrees(core.robot.slot_limits[2][j]) * core.period
    q[j] = upper + 200.0  # the first cycle: no previous command
    first = core.execute(q, IDENTITY24)
    assert first.error is None and first.q_ref_out is not None
    assert first.q_ref_out[j] == pytest.approx(upper + 200.0 - step)  # back at the limit speed
    q = np.array(first.q_ref_out)
    for _ in range(400):  # the robot follows: back inside at the velocity limit, then kept
        command = core.execute(q, IDENTITY24).q_ref_out
        assert command is not None
        assert q[j] - step * (1 + 1e-9) <= command[j] <= max(upper, q[j] - step * (1 - 1e-9))
        q = np.array(command)
    assert q[j] == pytest.approx(upper, abs=1e-9)
    q[j] = upper + 200.0  # at its limit, it reports 200° beyond it
    out = core.execute(q, IDENTITY24)
    assert out.error is None and out.q_ref_out is not None
    assert out.q_ref_out[j] == pytest.approx(upper, abs=1e-9)  # not echoed, not beyond
    q[j] = 1e300
    rejected = core.execute(q, IDENTITY24)
    assert rejected.error is not None and "plausible range" in rejected.error
    assert list(rejected.q_ref_out) == list(out.q_ref_out)  # type: ignore[arg-type]
