"""``redundancy demo``: a short command-line demonstration of the robot model, its kinematics and
the redundancy solution core.

Three sections, all in port units (mm, degree):

1. **Robot** — the description: the virtual-model slots of ``q_cur_in`` / ``q_ref_out`` with
   their units, kinds, the model joints they drive and their limits; the active coordinates
   the solver moves; the redundant axes; the vehicle.
2. **Forward kinematics** at a comfortable pose (both arms J1 = 20°, J2 = −10°, J4 = 60°):
   control points (hand frame ∘ offset) in the original frame O, elbow (swivel) angles ψ,
   shoulder / elbow / wrist points and the redundant coordinates ``redun_cur_out``.
3. **Closed loop** — the core in DUAL mode 0 (CP motion of both hands, every redundant axis
   selected) for ``--duration`` seconds of simulated time: both hand targets move along a smooth
   (quintic) path for the first three quarters of the time and then stand still; each cycle's
   ``q_ref_out`` is the next cycle's ``q_cur_in`` (the high-gain sample system). A table gives
   the tracking error, ``status_out`` (converged, σmin/σmax) and a summary.

Only the standard library is imported at module level (``redundancy --help`` stays fast).
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
import time
from fractions import Fraction
from typing import TYPE_CHECKING, Protocol, TextIO

from redundancy.apps.arguments import add_period_option, add_robot_option, positive_float

if TYPE_CHECKING:
    from redundancy.arrays import FloatArray
    from redundancy.model import RobotDescription

__all__ = ["DESCRIPTION", "HELP", "NAME", "comfortable_pose", "configure", "run"]

NAME = "demo"
HELP = "a short demonstration of the robot model, its kinematics and the core"
DESCRIPTION = """\
A short demonstration (a few seconds): the robot description (virtual-model slots, units,
kinds, limits), forward kinematics at a comfortable pose (control points, elbow angles,
shoulder/elbow/wrist points) and the core's closed loop in DUAL mode 0 on a smooth target
motion, with a table of tracking error, convergence and condition number. Port units
(mm, degree) throughout."""

MOTION_SHARE = 0.75  # the targets move for this share of the duration, then stand still
HAND_SHIFT_MM = (80.0, 30.0, 50.0)  # forward, outward, up
HAND_TURN_DEG = 15.0  # about the vertical, outward


class Writer(Protocol):
    """Where a section prints: one line per call (an empty line without argument)."""

    def __call__(self, line: str = "") -> None: ...


def configure(parser: argparse.ArgumentParser) -> None:
    """Options of ``redundancy demo``."""
    add_robot_option(parser, "smartpal5", "default: smartpal5")
    parser.add_argument(
        "--duration",
        type=positive_float,
        default=2.0,
        metavar="S",
        help="simulated time of the closed loop [s] (default: 2.0)",
    )
    add_period_option(parser, 0.01, "control period [s] (default: 0.01)")
    parser.add_argument(
        "--every",
        type=positive_float,
        default=0.25,
        metavar="S",
        help="simulated time between rows of the closed-loop table [s] (default: 0.25)",
    )


def run(args: argparse.Namespace, stream: TextIO | None = None) -> int:
    """Run the demonstration, printing to ``stream`` (standard output by default)."""
    out = sys.stdout if stream is None else stream

    def write(line: str = "") -> None:
        print(line, file=out)

    from redundancy.model import load_robot

    robot = load_robot(getattr(args, "robot", "smartpal5"))
    q_port = comfortable_pose(robot)
    print_robot(robot, write)
    write()
    print_kinematics(robot, q_port, write)
    write()
    ok = print_closed_loop(robot, q_port, args.duration, args.period, args.every, write)
    out.flush()
    return 0 if ok else 1


# ------------------------------------------------------------------------------ helpers
def comfortable_pose(robot: RobotDescription) -> FloatArray:
    """The robot file's ``home`` in port units (SmartPal5: both arms J1 = 20°, J2 = −10°,
    J4 = 60°, every other slot 0; q = 0 is a degenerate case: straight hanging arms leave the
    elbow angle undefined)."""
    return robot.home_port()


def _num(value: float, digits: int = 2) -> str:
    if math.isinf(value):
        return "-inf" if value < 0 else "+inf"
    return f"{value:.{digits}f}"


def _coef(value: float) -> str:
    frac = Fraction(value).limit_denominator(24)
    if abs(float(frac) - value) > 1e-12:
        return f"{value:g}"
    return str(frac)


def _wrapped(write: Writer, text: str) -> None:
    """``text`` wrapped at 100 columns, continuation lines indented."""
    for line in textwrap.wrap(text, width=100, subsequent_indent="    ", break_on_hyphens=False):
        write(line)


def _heading(write: Writer, title: str) -> None:
    write(title)
    write("=" * len(title))


def _table(
    write: Writer,
    header: list[str],
    rows: list[list[str]],
    left: int = 1,
    last_left: bool = False,
) -> None:
    """Aligned columns; the first ``left`` columns (and the last with ``last_left``)
    left-aligned, the others right-aligned."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    n = len(header)

    def line(cells: list[str]) -> str:
        parts = [
            c.ljust(w) if i < left or (last_left and i == n - 1) else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "  " + "  ".join(parts).rstrip()

    write(line(header))
    write("  " + "  ".join("-" * w for w in widths))
    for r in rows:
        write(line(r))


def _rotation_angle_deg(Ra: FloatArray, Rb: FloatArray) -> float:
    """The angle of Ra·Rbᵀ [deg] (robust at 0 and π)."""
    import numpy as np

    D = Ra @ Rb.T
    s = 0.5 * float(np.linalg.norm([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]]))
    c = 0.5 * (float(np.trace(D)) - 1.0)
    return math.degrees(math.atan2(s, c))


# ------------------------------------------------------------------------------ sections
def print_robot(robot: RobotDescription, write: Writer) -> None:
    """Section 1: the robot description."""
    _heading(write, f"Robot: {robot.name}")
    write(f"URDF: {robot.urdf_path}")
    write()
    lower, upper, velocity = robot.active_limits
    active = list(robot.active)
    write(
        f"Virtual model (q_cur_in / q_ref_out): {robot.n_slots} slots; "
        "limits in port units, speed per second"
    )
    rows: list[list[str]] = []
    for slot in robot.slots:
        drives = ", ".join(
            joint if coef == 1 else f"{joint} × {_coef(coef)}" for joint, coef in slot.drives
        )
        lo = hi = speed = "-"
        if slot.index in active:
            k = active.index(slot.index)
            f = slot.to_si
            lo, hi = _num(lower[k] / f), _num(upper[k] / f)
            speed = _num(velocity[k] / f, 1)
        elif slot.drives:  # pass-through: the joint's own range
            joint_name, coef = slot.drives[0]
            joint = robot.joints[joint_name]
            a, b = sorted((joint.lower / coef / slot.to_si, joint.upper / coef / slot.to_si))
            lo, hi = _num(a), _num(b)
            speed = _num(joint.velocity / abs(coef) / slot.to_si, 1)
        rows.append([str(slot.index), slot.name, slot.unit, slot.kind.value, lo, hi, speed, drives])
    _table(
        write,
        ["#", "slot", "unit", "kind", "lower", "upper", "speed", "drives (joint = coef × slot)"],
        rows,
        left=4,
        last_left=True,
    )
    write("  kinds: dummy = no joint behind it, passed through unchanged; passthrough = carried")
    write("  from q_cur_in to q_ref_out, never moved by the solver")
    write()
    names = [robot.slots[i].name for i in active]
    _wrapped(write, f"Active coordinates ({len(names)}, what the solver moves): {', '.join(names)}")
    axes = [f"{a.name} [{a.unit}]" for a in robot.redundant]
    _wrapped(
        write, f"Redundant axes (redun_ref_in / redun_cur_out, {len(axes)}): {', '.join(axes)}"
    )
    v = robot.vehicle
    if v is None:
        write("Base: fixed")
    else:
        write(
            f"Vehicle: planar x, y, θ; at most {v.max_speed * 1e3:.0f} mm/s (norm of x, y) and "
            f"{math.degrees(v.max_yaw_rate):.0f} deg/s; drive {v.drive_kind} "
            f"({len(v.wheels)} wheels)"
        )
    arms = ", ".join(
        f"{a.name} (S {a.shoulder}, E {a.elbow}, W {a.wrist}, hand {a.hand})"
        for a in robot.arms.values()
    )
    _wrapped(write, f"Arms: {arms}")


def print_kinematics(robot: RobotDescription, q_port: FloatArray, write: Writer) -> None:
    """Section 2: forward kinematics at ``q_port``."""
    import numpy as np

    from redundancy.kinematics import Kinematics

    kin = Kinematics(robot)
    kin.update(q_port * robot.to_si)
    _heading(write, "Forward kinematics at a comfortable pose")
    set_slots = [f"{s.name} = {q_port[s.index]:g}" for s in robot.slots if q_port[s.index] != 0]
    _wrapped(write, f"q (port units, all other slots 0): {', '.join(set_slots)}")
    write(
        f"Jacobians over the {kin.n} active coordinates: control points 6 × {kin.n} each, "
        f"ψ 1 × {kin.n} each, r(q) {robot.n_redundant} × {kin.n}"
    )
    write()
    write("Control points (hand frame ∘ offset) in the original frame O:")
    for a, arm in enumerate(kin.arm_names):
        T = kin.control_point[a]
        p = T[:3, 3] * 1e3
        write(f"  {arm:5s}  position [mm]  x {p[0]:9.2f}  y {p[1]:9.2f}  z {p[2]:9.2f}")
        for i in range(3):
            label = "rotation (rows)" if i == 0 else ""
            r = T[i, :3]
            write(f"  {'':5s}  {label:15s} [{r[0]:8.4f} {r[1]:8.4f} {r[2]:8.4f}]")
    write()
    write("Elbow (swivel) angles ψ (0 = elbow below the shoulder–wrist line):")
    for a, arm in enumerate(kin.arm_names):
        defined = "defined" if kin.swivel_defined[a] else "UNDEFINED (last value kept)"
        write(f"  {arm:5s}  ψ = {math.degrees(float(kin.swivel[a])):8.3f} deg  ({defined})")
    write()
    write("Arm points [mm] — S shoulder centre, E elbow point, W wrist centre:")
    rows: list[list[str]] = []
    for a, arm in enumerate(kin.arm_names):
        S, E, W = (kin.points[a, i] * 1e3 for i in range(3))
        for label, P in (("S", S), ("E", E), ("W", W)):
            rows.append([arm, label, f"{P[0]:.2f}", f"{P[1]:.2f}", f"{P[2]:.2f}"])
        upper_arm = float(np.linalg.norm(E - S))
        forearm = float(np.linalg.norm(W - E))
        rows.append([arm, "|SE|, |EW|", f"{upper_arm:.2f}", f"{forearm:.2f}", ""])
    _table(write, ["arm", "point", "x", "y", "z"], rows, left=2)
    write()
    values = [
        f"{axis.name} {kin.redundant[i] / axis.to_si:.3f} {axis.unit}"
        for i, axis in enumerate(robot.redundant)
    ]
    _wrapped(write, f"Redundant coordinates r(q) (redun_cur_out): {', '.join(values)}")


def print_closed_loop(
    robot: RobotDescription,
    q_port: FloatArray,
    duration: float,
    period: float,
    every: float,
    write: Writer,
) -> bool:
    """Section 3: the core's closed loop in DUAL mode 0. Returns False when a cycle was rejected
    or a hard guarantee (limits, speed, no NaN) was broken."""
    import numpy as np

    import redundancy as rd
    from redundancy.components.quintic import quintic_blend
    from redundancy.kinematics import Kinematics
    from redundancy.model.ports import module_ports, poses_to_port

    core = rd.RedundancySolutionCore(period=period, robot=robot)
    reply = core.select_mode(rd.Mode.CP, rd.RightLeft.DUAL, False)
    cycles = max(1, round(duration / period))
    move_cycles = max(1, round(MOTION_SHARE * cycles))
    title = f"Closed loop: DUAL mode 0, {cycles * period:g} s at {period * 1e3:g} ms per cycle"
    _heading(write, title)
    write(f"selectMode(0, DUAL, false) -> id {reply.id}: {reply.comment}")
    if not reply.ok:
        return False

    kin = Kinematics(robot)
    kin.update(q_port * robot.to_si)
    layout = module_ports(robot)["xyzR_in"]
    start = kin.control_point.copy()
    goal = start.copy()
    dx, dy, dz = (v * 1e-3 for v in HAND_SHIFT_MM)
    for a in range(kin.n_arms):
        side = 1.0 if start[a, 1, 3] >= 0 else -1.0  # +1 on the left (y > 0)
        goal[a, :3, 3] += (dx, side * dy, dz)
        angle = math.radians(side * HAND_TURN_DEG)  # outward
        c, s = math.cos(angle), math.sin(angle)
        Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        goal[a, :3, :3] = Rz @ start[a, :3, :3]
    write(
        f"Targets: both hands {HAND_SHIFT_MM[0]:g} mm forward, {HAND_SHIFT_MM[1]:g} mm outward, "
        f"{HAND_SHIFT_MM[2]:g} mm up and turned {HAND_TURN_DEG:g}° outward about the vertical,"
    )
    write(
        f"along a quintic path in {move_cycles * period:g} s, then still; "
        "q_ref_out is fed back as the next q_cur_in."
    )
    write(
        "Error: the pose at q_cur_in against this cycle's target (a moving target is one "
        "period ahead)."
    )
    write()

    def target(k: int) -> FloatArray:
        u = quintic_blend(k / move_cycles)
        T = start.copy()
        for a in range(kin.n_arms):
            T[a, :3, 3] = start[a, :3, 3] + u * (goal[a, :3, 3] - start[a, :3, 3])
            # rotation about the vertical by u × the full turn
            D = goal[a, :3, :3] @ start[a, :3, :3].T
            angle = u * math.atan2(D[1, 0], D[0, 0])
            c, s = math.cos(angle), math.sin(angle)
            T[a, :3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ start[a, :3, :3]
        values: FloatArray = poses_to_port(layout, T)
        return values

    active = np.array(robot.active)
    lower, upper, velocity = robot.active_limits
    to_si = robot.to_si[active]
    max_step = velocity * period / to_si
    lo_port, hi_port = lower / to_si, upper / to_si
    every_k = max(1, round(every / period))
    q = q_port.astype(float).copy()
    rows: list[list[str]] = []
    times_ns: list[int] = []
    peak_pos = peak_rot = peak_speed = 0.0
    final = (math.inf, math.inf)
    converged_at: float | None = None
    problems: list[str] = []
    for k in range(cycles):
        xyzr = target(k)
        t0 = time.perf_counter_ns()
        out = core.execute(q, xyzr)
        times_ns.append(time.perf_counter_ns() - t0)
        if out.error is not None or out.q_ref_out is None or out.xyzR_out is None:
            problems.append(f"cycle {k} rejected: {out.error}")
            break
        cur = out.xyzR_out
        pos = [float(np.linalg.norm(cur[o : o + 3] - xyzr[o : o + 3])) for o in (0, 12)]
        rot = max(
            _rotation_angle_deg(
                cur[o + 3 : o + 12].reshape(3, 3), xyzr[o + 3 : o + 12].reshape(3, 3)
            )
            for o in (0, 12)
        )
        converged = bool(out.status_out[0] == 1.0)
        cond = float(out.status_out[1])
        peak_pos, peak_rot = max(peak_pos, *pos), max(peak_rot, rot)
        final = (max(pos), rot)
        if k >= move_cycles and converged and converged_at is None:
            converged_at = k * period
        q_new = np.asarray(out.q_ref_out, dtype=float)
        if not np.all(np.isfinite(q_new)):
            problems.append(f"cycle {k}: NaN/Inf in q_ref_out")
            break
        step = np.abs(q_new[active] - q[active])
        peak_speed = max(peak_speed, float(np.max(step / max_step)))
        x = q_new[active]
        outside = (x < lo_port - 1e-9) | (x > hi_port + 1e-9)
        was_inside = (q[active] >= lo_port - 1e-9) & (q[active] <= hi_port + 1e-9)
        if np.any(outside & was_inside):
            problems.append(f"cycle {k}: a joint left its limits")
        if k % every_k == 0 or k == cycles - 1:
            rows.append(
                [
                    f"{k * period:.2f}",
                    "moving" if k < move_cycles else "still",
                    f"{pos[0]:.3f}",
                    f"{pos[1]:.3f}",
                    f"{rot:.4f}",
                    "yes" if converged else "no",
                    f"{cond:.4f}",
                ]
            )
        q = q_new
    names = [kin.arm_names[0], kin.arm_names[1]] if kin.n_arms == 2 else ["arm 0", "arm 1"]
    _table(
        write,
        [
            "t [s]",
            "target",
            f"{names[0]} err [mm]",
            f"{names[1]} err [mm]",
            "rot err [deg]",
            "converged",
            "σmin/σmax",
        ],
        rows,
        left=2,
    )
    write()
    cycle_us = sorted(times_ns)[len(times_ns) // 2] * 1e-3 if times_ns else math.nan
    write(
        f"Peak error {peak_pos:.3f} mm / {peak_rot:.4f}° (while moving); final "
        f"{final[0]:.4f} mm / {final[1]:.5f}°."
    )
    if converged_at is not None:
        settle = converged_at - move_cycles * period
        write(f"Converged (0.1 mm, 0.01°) {settle:.2f} s after the targets stopped.")
    else:
        write("Not converged (0.1 mm, 0.01°) by the end of the run.")
    write(
        f"Fastest joint step: {100 * peak_speed:.0f} % of its velocity limit; "
        f"median execute() time {cycle_us:.0f} µs over {len(times_ns)} cycles on this machine."
    )
    for problem in problems:
        write(f"PROBLEM: {problem}")
    return not problems
