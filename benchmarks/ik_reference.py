"""Issue 11: ``rd.solve_ik`` against roboticstoolbox-python's ``ik_LM`` on one arm (the
reference the issue names), the same targets, the same success test.

The problem: SmartPal5's right arm alone (7 joints; vehicle, waist and the other arm at
``home``), targets = the control-point poses of random arm configurations within the joint
limits (seeded), both solvers from ``home``, both with joint limits. The arm is handed to
roboticstoolbox as an elementary-transform sequence built from the Pinocchio model (each
joint's placement, its axis, its limits; the control-point offset as the tool), so both solve
exactly the same kinematics (checked: the forward kinematics agree to 1e-12 m). Solved: the
returned configuration — checked here with the package's kinematics, not taken from either
result — puts the control point within 1e-6 m and 1e-5 rad with every joint within its limits.

``python -m benchmarks.ik_reference [--n N] [--seed S]`` (needs the optional ``[rtb]`` extra:
``pip install -e '.[rtb]'``). Not a test: figures in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import redundancy as rd
from redundancy.ik import ik_solver
from redundancy.kinematics import Kinematics

ARM = "right"


def _arm_ets(robot: rd.RobotDescription, kin: Kinematics) -> tuple[Any, np.ndarray, np.ndarray]:
    """(roboticstoolbox Robot of the arm from its first joint's parent frame at ``home``, the
    world pose of that frame, the arm's active columns)."""
    import pinocchio as pin
    import roboticstoolbox as rtb
    from roboticstoolbox import ET

    model = kin.pin.model
    cols = np.array(robot.active_arm(ARM))
    home = robot.home_virtual()
    kin.update(home)
    names = [robot.slots[robot.active[c]].name for c in cols]
    lower, upper, _ = robot.active_limits
    ets = ET.SE3(np.eye(4))
    first = None
    for name, c in zip(names, cols, strict=True):
        cmap = kin.pin.coordinates  # entry k: active column source[k] → q[q_index[k]] × coef
        k = next(i for i in range(len(cmap.source)) if cmap.source[i] == c)
        assert cmap.coef[k] == 1.0, f"{name}: a coupled joint"
        jid = next(j for j in range(1, model.njoints) if model.idx_qs[j] == cmap.q_index[k])
        if first is None:
            first = jid
        joint = model.joints[jid]
        placement = model.jointPlacements[jid].homogeneous
        short = joint.shortname()
        if short == "JointModelRevoluteUnaligned":
            axis = np.asarray(joint.extract().axis, dtype=float)
        else:
            axis = {
                "JointModelRX": [1, 0, 0],
                "JointModelRY": [0, 1, 0],
                "JointModelRZ": [0, 0, 1],
            }[short]
            axis = np.asarray(axis, dtype=float)
        # a rotation taking z to the axis: R_z(q) about it is A R_z(q) Aᵀ
        z = np.array([0.0, 0.0, 1.0])
        v = np.cross(z, axis)
        if np.linalg.norm(v) < 1e-12:
            A = np.eye(3) if axis[2] > 0 else np.diag([1.0, -1.0, -1.0])
        else:
            A = pin.exp3(v / np.linalg.norm(v) * math.acos(max(-1.0, min(1.0, axis @ z))))
        TA, TAi = np.eye(4), np.eye(4)
        TA[:3, :3], TAi[:3, :3] = A, A.T
        ets = ets * ET.SE3(placement @ TA) * ET.Rz(qlim=[lower[c], upper[c]]) * ET.SE3(TAi)
    assert first is not None
    base = kin.data.oMi[model.parents[first]].homogeneous.copy()
    arm = kin.arm_names.index(ARM)
    last = kin.data.oMi[jid].homogeneous
    tool = np.linalg.inv(last) @ kin.control_point[arm]
    ets = ets * ET.SE3(tool)
    return rtb.Robot(ets, name=f"{robot.name} {ARM} arm"), base, cols


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.ik_reference")
    parser.add_argument("--n", type=int, default=1000, help="targets (default 1000)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        import roboticstoolbox  # noqa: F401
    except ImportError:
        print("roboticstoolbox-python is not installed: pip install -e '.[rtb]'", file=sys.stderr)
        return 2
    robot = rd.load_robot("smartpal5")
    kin = Kinematics(robot)
    rtb_robot, base, cols = _arm_ets(robot, kin)
    base_inv = np.linalg.inv(base)
    lower, upper, _ = robot.active_limits
    home = robot.home_virtual()
    active = np.array(robot.active)
    arm = kin.arm_names.index(ARM)
    rng = np.random.default_rng(args.seed)
    mask = {name: name.endswith("_elbow") for name in robot.redundant_names}  # arm joints only
    solver = ik_solver(robot)
    layout_targets = np.zeros(24)

    def pose_of(x_arm: np.ndarray) -> np.ndarray:
        x = home.copy()
        x[active[cols]] = x_arm
        kin.update(x)
        return kin.control_point[arm].copy()

    def errors(x_arm: np.ndarray, target: np.ndarray) -> tuple[float, float]:
        T = pose_of(x_arm)
        R = target[:3, :3] @ T[:3, :3].T
        c = max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0)))
        return float(np.linalg.norm(target[:3, 3] - T[:3, 3])), math.acos(c)

    q0 = home[active[cols]]
    # the two models agree
    for _ in range(5):
        xa = rng.uniform(lower[cols], upper[cols])
        T_rtb = base @ np.asarray(rtb_robot.fkine(xa).A)
        assert np.abs(T_rtb - pose_of(xa)).max() < 1e-10, "the arm models disagree"
    ours_ok = theirs_ok = 0
    ours_t, theirs_t = [], []
    home_port = robot.home_port()
    for k in range(args.n):
        target = pose_of(rng.uniform(lower[cols], upper[cols]))
        block = np.concatenate([target[:3, 3] * 1e3, target[:3, :3].ravel()])
        layout_targets[12 * arm : 12 * arm + 12] = block
        other = 1 - arm
        layout_targets[12 * other : 12 * other + 12] = block  # ignored (not controlled)
        t0 = time.perf_counter()
        res = solver.solve(layout_targets, rd.RightLeft(arm), home_port, mask, seed=k)
        ours_t.append(time.perf_counter() - t0)
        xa = (res.q * robot.to_si)[active[cols]]
        ep, er = errors(xa, target)
        within = bool(np.all((xa >= lower[cols] - 1e-12) & (xa <= upper[cols] + 1e-12)))
        ours_ok += int(ep <= 1e-6 and er <= 1e-5 and within)
        Tep = base_inv @ target
        t0 = time.perf_counter()
        sol = rtb_robot.ik_LM(Tep, q0=q0, ilimit=30, slimit=100, tol=1e-12, joint_limits=True)
        theirs_t.append(time.perf_counter() - t0)
        xq = np.asarray(sol.q, dtype=float)
        ep, er = errors(xq, target)
        within = bool(np.all((xq >= lower[cols] - 1e-12) & (xq <= upper[cols] + 1e-12)))
        theirs_ok += int(ep <= 1e-6 and er <= 1e-5 and within)
    n = max(1, args.n)
    print(f"SmartPal5 {ARM} arm, {args.n} random targets within the joint limits, from home:")
    print(
        f"  rd.solve_ik: {ours_ok}/{args.n} = {100 * ours_ok / n:.1f} % solved, "
        f"median {np.median(ours_t) * 1e6:.0f} µs"
    )
    print(
        f"  roboticstoolbox ik_LM (chan, ilimit 30, slimit 100, tol 1e-12): {theirs_ok}/{args.n}"
        f" = {100 * theirs_ok / n:.1f} % solved, median {np.median(theirs_t) * 1e6:.0f} µs"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
