"""Issue 9: the compiled core cycle on every shipped robot and a synthetic fixed-base one, against
the bare DLS step of the same size and pink on the same robot, in one run.

``python -m benchmarks.robot_cycles [--quick]``. Per robot, three contenders timed interleaved
(:func:`benchmarks._timing.interleaved`: a block of each in turn, round after round, so the
shared machine's noise slows all alike):

* ``execute``: the core from the robot's ``home``, both hands chasing moving targets (mode CP,
  DUAL) in closed loop (``q_cur_in`` = the last ``q_ref_out``);
* ``bare``: one bare damped-least-squares step of the DUAL task stack's size, 12 × n_active
  (:mod:`benchmarks.bare_step`: SVD, damped pseudo-inverse, product — nothing else);
* ``no_escape``: ``execute`` with ``CoreConfig(escape=False)`` (the stall monitor of
  :mod:`redundancy.core.escape` off): its cost in normal cycles;
* ``pink``: pink (``pin-pink``, DAQP) on the core's reduced Pinocchio model of the same robot,
  ``FrameTask`` on both hands chasing the same targets, the torso couplings as hard
  ``LinearHolonomicTask`` constraints, its default configuration and velocity limits. pink has no
  no-sideways rule: on TIAGo++ it solves a smaller problem than the core. Skipped (noted) when
  the bench extras are not installed.

Not a test: figures (docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from tests.model.robot_files import synthetic_robot, write_robot  # run from the repository root

import redundancy as rd
from redundancy.kinematics import Kinematics

from ._timing import Call, Contender, Stats, interleaved
from .bare_step import make_bare_step
from .report import cell, table

__all__ = ["PERIOD", "main", "robots"]

PERIOD = 0.01
IDENTITY24 = np.tile(np.r_[0.0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], 2)


def robots() -> dict[str, rd.RobotDescription]:
    """The shipped robots and the tests' synthetic fixed-base robot."""
    found = {name: rd.load_robot(name) for name in rd.shipped_robots()}
    found["synthetic"] = rd.load_robot(write_robot(Path(tempfile.mkdtemp()), synthetic_robot()))
    return found


def _targets(robot: rd.RobotDescription, cycles: int) -> tuple[np.ndarray, np.ndarray]:
    """Home (q-port units) and ``cycles`` rows of 24 xyzR targets around the home hand poses."""
    q = robot.home_port()
    start = np.asarray(
        rd.RedundancySolutionCore(PERIOD, robot=robot).execute(q, IDENTITY24).xyzR_out
    )
    rows = np.tile(start, (cycles, 1))
    k = np.arange(cycles)
    rows[:, 0] += 100.0 + 50.0 * np.sin(k / 50)
    rows[:, 13] += -80.0 + 40.0 * np.cos(k / 60)
    return q, rows


class _CoreLoop:
    def __init__(
        self, robot: rd.RobotDescription, targets: np.ndarray, q: np.ndarray, escape: bool = True
    ) -> None:
        config = rd.CoreConfig(escape=escape)
        self.core = rd.RedundancySolutionCore(period=PERIOD, robot=robot, config=config)
        assert self.core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False).ok
        self.targets, self.q, self.k = targets, q, 0

    def step(self) -> None:
        out = self.core.execute(self.q, self.targets[self.k % len(self.targets)])
        self.q = np.asarray(out.q_ref_out)
        self.k += 1

    def record(self) -> None:
        pass


class _PinkLoop:
    """pink on the core's reduced model of ``robot``, both hands chasing the same targets."""

    def __init__(self, robot: rd.RobotDescription, targets: np.ndarray, q: np.ndarray) -> None:
        import pink
        from pink.tasks import FrameTask, LinearHolonomicTask

        self._solve_ik = pink.solve_ik
        kin = Kinematics(robot)
        model = kin.model
        self.configuration = pink.Configuration(
            model, model.createData(), kin.configuration(robot.home_virtual())
        )
        hands = [arm.hand for arm in robot.arms.values()]
        self.tasks = [FrameTask(h, position_cost=1.0, orientation_cost=1.0) for h in hands]
        self.constraints: list[object] = []
        neutral = pin.neutral(model)
        for slot in robot.slots:  # one axis driving several joints: a hard coupling
            drives = [(j, c) for j, c in slot.drives if model.existJointName(j)]
            for (j0, c0), (j1, c1) in itertools.pairwise(drives):
                row = np.zeros((1, model.nv))
                row[0, model.joints[model.getJointId(j0)].idx_v] = c1
                row[0, model.joints[model.getJointId(j1)].idx_v] = -c0
                self.constraints.append(LinearHolonomicTask(row, np.zeros(1), neutral, cost=1.0))
        # the same targets: the original frame O is the odometry frame of the model's world
        # (the base starts at x = y = θ = 0)
        self._targets = [
            [
                pin.SE3(
                    np.asarray(row[12 * a + 3 : 12 * a + 12]).reshape(3, 3),
                    1e-3 * np.asarray(row[12 * a : 12 * a + 3]),
                )
                for a in range(len(hands))
            ]
            for row in targets
        ]
        self.k = 0

    def step(self) -> None:
        for task, target in zip(
            self.tasks, self._targets[self.k % len(self._targets)], strict=False
        ):
            task.set_target(target)
        v = self._solve_ik(
            self.configuration,
            self.tasks,
            PERIOD,
            solver="daqp",
            damping=1e-6,
            constraints=self.constraints,
            safety_break=False,
        )
        self.configuration.integrate_inplace(v, PERIOD)
        self.k += 1

    def record(self) -> None:
        pass


def measure(
    robot: rd.RobotDescription, rounds: int, block: int, warmup: int, notes: list[str]
) -> dict[str, Stats]:
    """Interleaved timings of the core's cycle, the bare step and pink on ``robot``."""
    q, targets = _targets(robot, 2000)
    contenders: dict[str, Contender] = {
        "execute": _CoreLoop(robot, targets, q),
        "no_escape": _CoreLoop(robot, targets, q, escape=False),
        "bare": Call(make_bare_step(rows=12, cols=robot.n_active)),
    }
    try:
        contenders["pink"] = _PinkLoop(robot, targets, q)
    except ImportError as error:
        notes.append(f"pink not measured ({error}; `make bench` installs it)")
    return interleaved(contenders, rounds=rounds, block=block, warmup=warmup)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.robot_cycles")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args(argv)
    rounds, block, warmup = (5, 100, 100) if args.quick else (20, 250, 300)
    rows: list[list[str]] = []
    notes: list[str] = []
    for name, robot in robots().items():
        stats = measure(robot, rounds, block, warmup, notes)
        cyc, bare, pink = stats["execute"], stats["bare"], stats.get("pink")
        rows.append(
            [
                name,
                robot.base_kind,
                str(robot.n_active),
                cell(cyc),
                cell(bare),
                cell(pink),
                f"{cyc.median_us / bare.median_us:.2f}×",
                f"{pink.median_us / cyc.median_us:.2f}×" if pink is not None else "n/a",
                cell(stats["no_escape"]),
                f"{cyc.median_us / stats['no_escape'].median_us:.3f}×",
            ]
        )
    header = [
        "robot",
        "base",
        "n",
        "execute",
        "bare DLS 12×n",
        "pink + DAQP",
        "cycle / bare",
        "pink / cycle",
        "execute, escape off",
        "escape on / off",
    ]
    print(f"Median (p90) µs per call, {rounds * block} calls each, interleaved per robot.\n")
    print("\n".join(table(header, rows)))
    for note in dict.fromkeys(notes):
        print(f"\nNote: {note}.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
