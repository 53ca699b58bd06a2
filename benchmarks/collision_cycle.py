"""Issue 10: the cost of self-collision avoidance, in one run.

``python -m benchmarks.collision_cycle [--quick]``. SmartPal5 in closed loop, interleaved:

* **cycle, avoidance on** — ``execute`` with ``CoreConfig()`` (the default: every pair's
  distance, the rows of the pairs closer than 0.10 m, the level-0 inequality);
* **cycle, avoidance off** — the same cycle with ``collision_avoidance=False`` (the distances
  are still computed for ``out.min_distance_mm``; no rows, no constraint);
* **bare DLS 12×18** — the yardstick of issue 3 (:mod:`.bare_step`).

Two scenes: ``dual-cp`` (issue 3's: both hands on slow circles — the upper arms stay within
the influence distance of the torso, so rows are built, rarely binding) and ``hands-together``
(both hands sent to the point between them and circling there: the constraint binds every
cycle, level 0 is solved). Next to them, the distance kernel alone
(:func:`redundancy.kinematics.distance.collision_distances` over SmartPal5's 98 pairs) against
Pinocchio + coal (``pin.computeDistances`` on a ``GeometryModel`` of the same capsules, spheres
and boxes) at the same configuration.

Goals: cycle with avoidance ≤ 1.3 × the bare step, and ≤ 1.25 × the cycle without avoidance.

mink (``[bench]`` extra) on the ``hands-together`` scene: :class:`MinkCollisionLoop` — the
reduced MuJoCo model of :mod:`.mink_step` with SmartPal5's collision shapes added as MuJoCo
geoms (capsules, spheres, boxes, same poses) and ``mink.CollisionAvoidanceLimit`` over the
same shape pairs (d_min 0.02 m, detection distance 0.10 m, mink's default gain 0.85), the two
hands as ``FrameTask`` objects chasing the same targets, DAQP; timed next to the same mink step
without the limit and our cycle, interleaved.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pinocchio as pin

import redundancy as rd
from redundancy.kinematics import Kinematics
from redundancy.kinematics.collision import CollisionKinematics
from redundancy.kinematics.distance import collision_distances
from redundancy.model.collision import CAPSULE

from ._timing import Call, interleaved, time_calls
from .bare_step import make_bare_step
from .mink_step import DAMPING, build_mujoco_spec

IDENTITY24 = np.tile(np.r_[0.0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], 2)
PERIOD = 0.01


class Loop:
    """The core in closed loop chasing precomputed targets; :meth:`step` is one cycle."""

    def __init__(self, avoid: bool, together: bool, cycles: int = 400) -> None:
        robot = rd.load_robot()
        self.core = rd.RedundancySolutionCore(
            PERIOD, robot=robot, config=rd.CoreConfig(collision_avoidance=avoid)
        )
        self.q = robot.home_port()
        start = np.asarray(
            rd.RedundancySolutionCore(PERIOD, robot=robot).execute(self.q, IDENTITY24).xyzR_out,
            dtype=float,
        )
        self.core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False)
        mid = 0.5 * (start[0:3] + start[12:15])
        self.targets = []
        for k in range(cycles):
            t = start.copy()
            a = 2 * math.pi * k / cycles
            if together:
                t[0:3] = mid + np.array([0.0, 30 * math.cos(a), 30 * math.sin(a)])
                t[12:15] = mid + np.array([0.0, -30 * math.cos(a), 30 * math.sin(a)])
            else:
                t[1] += 30 * math.cos(a) - 30
                t[2] += 30 * math.sin(a)
                t[13] -= 30 * math.cos(a) - 30
                t[14] += 30 * math.sin(a)
            self.targets.append(t)
        self.k = 0
        self.limited = 0
        self.min_mm = math.inf

    def step(self) -> None:
        out = self.core.execute(self.q, self.targets[self.k % len(self.targets)])
        self.q = out.q_ref_out  # type: ignore[assignment]
        self.k += 1
        self._out = out

    def record(self) -> None:
        self.limited += int(self._out.collision_limited)
        self.min_mm = min(self.min_mm, self._out.min_distance_mm)


def _se3_targets(xyzr: np.ndarray) -> list[np.ndarray]:
    """The two 4 × 4 hand poses [m] of a 24-value xyzR (mm, row-major rotations)."""
    poses = []
    for a in range(2):
        T = np.eye(4)
        T[:3, 3] = xyzr[12 * a : 12 * a + 3] * 1e-3
        T[:3, :3] = xyzr[12 * a + 3 : 12 * a + 12].reshape(3, 3)
        poses.append(T)
    return poses


class MinkCollisionLoop:
    """mink on the ``hands-together`` scene of :class:`Loop` (the same targets, in the world =
    the original frame O at home), with or without ``CollisionAvoidanceLimit`` on geoms of the
    robot's collision shapes; :meth:`step` is one ``solve_ik`` + ``integrate_inplace``."""

    def __init__(self, loop: Loop, avoid: bool, gain: float = 0.85) -> None:
        import mink
        import mujoco

        robot = loop.core.robot
        spec = build_mujoco_spec(robot)
        names = []
        for shape in robot.collision.shapes:
            geom = spec.body(shape.link).add_geom()
            geom.name = "col_" + shape.name
            geom.pos = shape.local[:3, 3]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, np.ascontiguousarray(shape.local[:3, :3]).ravel())
            geom.quat = quat
            if shape.kind == CAPSULE and shape.half_length > 0:
                geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
                geom.size = [shape.radius, shape.half_length, 0.0]
            elif shape.kind == CAPSULE:
                geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
                geom.size = [shape.radius, 0.0, 0.0]
            else:
                geom.type = mujoco.mjtGeom.mjGEOM_BOX
                geom.size = list(shape.half_extents)
            geom.contype, geom.conaffinity = 1, 1
            names.append(geom.name)
        model = spec.compile()
        q0 = np.zeros(model.nq)
        q_si = loop.q * robot.to_si
        for slot_index in robot.active:
            for joint, coef in robot.slots[slot_index].drives:
                q0[model.joint(joint).qposadr[0]] = coef * q_si[slot_index]
        self.configuration = mink.Configuration(model, q0)
        hands = [arm.hand for arm in robot.arms.values()]
        self.tasks = [
            mink.FrameTask(h, "body", position_cost=1.0, orientation_cost=1.0) for h in hands
        ]
        velocities = {}
        for slot_index in robot.active:
            for joint, _ in robot.slots[slot_index].drives:
                velocities[joint] = float(robot.joints[joint].velocity)
        v = robot.vehicle
        assert v is not None
        velocities[v.x] = velocities[v.y] = v.max_speed
        velocities[v.theta] = v.max_yaw_rate
        self.limits: list[object] = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, velocities),
        ]
        pairs = [([names[a]], [names[b]]) for a, b in robot.collision.pairs]
        self.collision = mink.CollisionAvoidanceLimit(
            model,
            pairs,
            gain=gain,
            minimum_distance_from_collisions=0.02,
            collision_detection_distance=0.10,
        )
        if avoid:
            self.limits.append(self.collision)
        self.constraints = [mink.EqualityConstraintTask(model, cost=1.0)]
        self.targets = [[mink.SE3.from_matrix(T) for T in _se3_targets(t)] for t in loop.targets]
        self._solve_ik, self._mujoco, self.model = mink.solve_ik, mujoco, model
        self._fromto = np.empty(6)
        self.k = 0
        self.min_mm = math.inf
        self.limited = 0

    def step(self) -> None:
        for task, target in zip(self.tasks, self.targets[self.k % len(self.targets)], strict=True):
            task.set_target(target)
        v = self._solve_ik(
            self.configuration,
            self.tasks,
            PERIOD,
            "daqp",
            damping=DAMPING,
            limits=self.limits,
            constraints=self.constraints,
        )
        self.configuration.integrate_inplace(v, PERIOD)
        self.k += 1

    def agreement(self, loop: Loop) -> float:
        """The largest |MuJoCo's distance − ours| [m] over the pairs closer than 0.10 m at the
        start configuration (``loop`` before its first step)."""
        core = loop.core
        core.execute(loop.q, loop.targets[0])
        self._mujoco.mj_forward(self.model, self.configuration.data)
        col, worst = core.collision, 0.0
        for i, (a, b) in enumerate(core.robot.collision.pairs):
            ga = self.model.geom("col_" + core.robot.collision.shapes[a].name).id
            gb = self.model.geom("col_" + core.robot.collision.shapes[b].name).id
            d = self._mujoco.mj_geomDistance(
                self.model, self.configuration.data, ga, gb, 0.10, self._fromto
            )
            if col.distance[i] < 0.10:
                worst = max(worst, abs(d - float(col.distance[i])))
        return worst

    def record(self) -> None:
        """The smallest distance over the pairs (MuJoCo's ``mj_geomDistance``, capped at
        0.10 m) at the configuration reached."""
        data = self.configuration.data
        d = min(
            self._mujoco.mj_geomDistance(self.model, data, a, b, 0.10, self._fromto)
            for a, b in self.collision.geom_id_pairs
        )
        self.min_mm = min(self.min_mm, 1e3 * d)
        self.limited += int(d < 0.1)


def mink_section(rounds: int, block: int, warmup: int) -> list[str]:
    """Our cycle against mink with and without ``CollisionAvoidanceLimit`` (hands together)."""
    try:
        import mink  # noqa: F401
    except ImportError:  # pragma: no cover
        return ["", "mink's `CollisionAvoidanceLimit`: not measured (mink is not installed)."]
    ours = Loop(True, True)
    with_limit = MinkCollisionLoop(Loop(True, True), True)
    agree = with_limit.agreement(ours)
    without = MinkCollisionLoop(Loop(True, True), False)
    stats = interleaved(
        {"ours": ours, "mink+col": with_limit, "mink": without, "bare": Call(make_bare_step())},
        rounds,
        block,
        warmup,
    )
    bare = stats["bare"].median_us
    lines = [
        "",
        "hands-together, interleaved (mink: the same shapes as MuJoCo geoms, "
        f"{len(with_limit.collision.geom_id_pairs)} of our {len(ours.core.robot.collision.pairs)}"
        " pairs after mink's own filters; d_min 0.02 m, detection 0.10 m, gain 0.85; DAQP; "
        f"MuJoCo's distances equal ours to {agree * 1e6:.3f} µm at home):",
        "",
        "| contender | median µs (p90) | / bare DLS | / our cycle | smallest distance mm |",
        "|---|---|---|---|---|",
    ]
    ref = stats["ours"].median_us
    for key, label, c in (
        ("ours", "our cycle, avoidance on", ours),
        ("mink+col", "mink + `CollisionAvoidanceLimit`", with_limit),
        ("mink", "mink without the limit", without),
    ):
        st = stats[key]
        lines.append(
            f"| {label} | {st.median_us:.1f} ({st.p90_us:.1f}) | {st.median_us / bare:.2f}× "
            f"| {st.median_us / ref:.2f}× | {c.min_mm:.1f} |"
        )
    lines.append(f"| bare DLS 12×18 | {bare:.1f} | 1.00× | {bare / ref:.2f}× | |")
    return lines


def coal_model(
    robot: rd.RobotDescription, kin: Kinematics
) -> tuple[pin.GeometryModel, pin.GeometryData]:
    """A Pinocchio ``GeometryModel`` of the robot's collision shapes (coal primitives) with its
    pairs, on the kinematics' (reduced) model."""
    import coal

    model = kin.model
    geom = pin.GeometryModel()
    for shape in robot.collision.shapes:
        frame = model.frames[model.getFrameId(shape.link)]
        placement = frame.placement * pin.SE3(shape.local)
        if shape.kind == CAPSULE:
            g = (
                coal.Capsule(shape.radius, 2 * shape.half_length)
                if shape.half_length > 0
                else coal.Sphere(shape.radius)
            )
        else:
            g = coal.Box(*(2 * np.asarray(shape.half_extents)))
        geom.addGeometryObject(
            pin.GeometryObject(
                shape.name, frame.parentJoint, model.getFrameId(shape.link), placement, g
            )
        )
    for a, b in robot.collision.pairs:
        geom.addCollisionPair(pin.CollisionPair(a, b))
    return geom, pin.GeometryData(geom)


def section(quick: bool = False) -> list[str]:
    rounds, block, warmup = (10, 20, 100) if quick else (40, 50, 300)
    lines = ["## Issue 10 — self-collision avoidance (SmartPal5)", ""]
    lines += [
        "| scene | cycle, avoidance on µs | cycle, avoidance off µs | bare DLS 12×18 µs | "
        "on / bare (goal ≤ 1.3) | on / off (goal ≤ 1.25) | cycles the constraint bound | "
        "smallest distance mm |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for scene in ("dual-cp", "hands-together"):
        together = scene == "hands-together"
        on, off = Loop(True, together), Loop(False, together)
        stats = interleaved(
            {"on": on, "off": off, "bare": Call(make_bare_step())}, rounds, block, warmup
        )
        a, b, c = stats["on"].median_us, stats["off"].median_us, stats["bare"].median_us
        lines.append(
            f"| {scene} | {a:.1f} ({stats['on'].p90_us:.1f}) | {b:.1f} ({stats['off'].p90_us:.1f}) "
            f"| {c:.1f} | {a / c:.2f}× {'met' if a / c <= 1.3 else 'not met'} "
            f"| {a / b:.2f}× {'met' if a / b <= 1.25 else 'not met'} | {on.limited} of {on.k} "
            f"| {on.min_mm:.1f} |"
        )
    # the distance kernel against coal through Pinocchio
    robot = rd.load_robot()
    kin = Kinematics(robot)
    col = CollisionKinematics(robot, kin.pin, 0.10)
    q = robot.home_port() * robot.to_si
    kin.update(q)
    oMi = np.stack([M.homogeneous for M in kin.data.oMi])
    args = (
        oMi, col.joint, col.local, col.kind, col.param, col.bound, col.pairs, col.influence,
        col.world, col.distance, col.witness_a, col.witness_b, col.normal,
    )  # fmt: skip

    def ours() -> None:
        collision_distances(*args)

    repeat = 2000 if quick else 20000
    t_ours = time_calls(ours, repeat, 200)
    col.update(oMi, np.asarray(kin.data.J))
    line = f"| kernel (ours), {len(robot.collision.pairs)} pairs | {t_ours.median_us:.2f} |"
    try:
        geom, gdata = coal_model(robot, kin)
        qpin = kin.configuration(q)

        def coal_all() -> None:
            pin.computeDistances(kin.model, kin.data, geom, gdata, qpin)

        t_coal = time_calls(coal_all, repeat // 4, 50)
        coal_call = pin.computeDistances
        coal_call(kin.model, kin.data, geom, gdata, qpin)
        theirs = np.array([r.min_distance for r in gdata.distanceResults])
        exact = col.distance < col.influence
        worst = float(np.max(np.abs(theirs[exact] - col.distance[exact]))) if exact.any() else 0.0
        coal_line = (
            f"| `pin.computeDistances` (coal), same shapes and pairs | {t_coal.median_us:.2f} |"
        )
        agree = f"Agreement on the pairs closer than 0.10 m: {worst * 1e6:.2f} µm."
    except ImportError:  # pragma: no cover
        coal_line, agree = "| coal | n/a |", "coal is not installed."
    lines += ["", "| distances at home | median µs |", "|---|---|", line, coal_line, "", agree]
    lines += mink_section(rounds, block, warmup)
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--mink", action="store_true", help="only the mink comparison")
    args = parser.parse_args()
    if args.mink:
        print("\n".join(mink_section(*((10, 20, 100) if args.quick else (40, 50, 300)))))
    else:
        print("\n".join(section(args.quick)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
