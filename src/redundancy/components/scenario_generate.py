"""The default scenarios of a robot other than SmartPal5, generated from its description.

The bundled scenario files (``default``, ``short``) are SmartPal5's (its slot names, its waist
pitch). For any other robot, :func:`load_scenario <redundancy.components.scenario.load_scenario>`
reads these names as the scenario :func:`generate_scenario` writes for that robot — a scenario
file's text, checked by the same parser as every file:

* ``initial``: the robot file's ``home`` (:meth:`~redundancy.model.RobotDescription.home_port`);
* one phase per (function, type) pair the robot allows, in the order and the shape of
  SmartPal5's ``default`` (see its comments for why this order): [4] self-motion and [5] CP +
  redundant axes for RIGHT, LEFT and DUAL (each [5] bringing the base back where [4] sent it),
  then [1] CP with every redundant axis (the other arm held), [2] CP with the arms alone (base
  and torso locked: PR2's torso lift moves at 13 mm/s, too slow for a hand step in 1 s),
  [3] HOLD with the ranges of ``setRedundantAxesLimit``
  narrowed (base θ ±10°, the first moving torso axis ±50 mm or ±10° about home), for RIGHT and
  LEFT, [1] and [2] for DUAL; RIGHT and LEFT types exist for the arms the robot has, DUAL and
  [3] only with two arms;
* targets are small offsets from home: hand steps of 25–100 mm and 8°, elbow angles ±10° (arms
  of 7 joints or more; a 6-joint arm's elbow angle is fixed by its hand and the torso), base
  steps of 80–100 mm and 5°; every hand comes back to its home pose at the end.
  A differential base never gets a target beside its heading line (it could only approach it):
  its [4]/[5] steps are along x or about θ, one at a time. No torso targets (the torso
  follows the redundancy resolution in mode 0 and holds its value in modes 1 and 2);
* ``default``: 3 s phases (2 s of motion, 1 s at rest); ``short``: the same phases in 1.5 s
  (1 s of motion).

Reachability is not searched for: the offsets are a fixed, deterministic choice, and
``tests/apps/test_run_robots.py`` runs the generated scenario of every shipped robot in the
sample system and checks that every phase passes.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..model import RobotDescription
from ..model.loader import DATA_DIR, DEFAULT_ROBOT

__all__ = ["GENERATED", "generate_scenario", "is_default_robot"]

GENERATED: Mapping[str, tuple[float, float]] = {"default": (3.0, 2.0), "short": (1.5, 1.0)}
"""The generated scenarios: name → (phase duration, motion time) [s]."""

_TORSO_SPAN = {"mm": 50.0, "deg": 10.0}  # the [3] range about home of the first torso axis


def is_default_robot(robot: RobotDescription) -> bool:
    """True for the shipped default robot (SmartPal5), whose scenarios are the bundled files."""
    return robot.source.resolve() == (DATA_DIR / f"{DEFAULT_ROBOT}.yaml").resolve()


def _hand(
    xyz: tuple[float, float, float], rpy: tuple[float, float, float], t: float
) -> dict[str, Any]:
    return {"xyz_mm": list(xyz), "rpy_deg": list(rpy), "time_s": t}


def _mirror(xyz: tuple[float, float, float]) -> tuple[float, float, float]:
    return (xyz[0], -xyz[1], xyz[2])


def _vehicle_steps(robot: RobotDescription) -> list[dict[str, float]]:
    """The base targets of [4] RIGHT, LEFT, DUAL (each [5] sends the opposite)."""
    if robot.base_kind == "differential":
        return [{"x_mm": 100.0}, {"theta_deg": 5.0}, {"x_mm": 80.0}]
    return [
        {"x_mm": 100.0, "y_mm": -50.0, "theta_deg": 5.0},
        {"x_mm": 100.0, "y_mm": 50.0, "theta_deg": -5.0},
        {"x_mm": 80.0, "theta_deg": 5.0},
    ]


def _locked(robot: RobotDescription, *, torso: bool) -> dict[str, bool]:
    """The mask of [2]: the base (and the moving torso axes) not used."""
    axes = list(robot.base_names)
    if torso:
        axes += [n for n in robot.torso_names if not robot.is_dummy(n)]
    return dict.fromkeys(axes, False)


def _limits(robot: RobotDescription) -> dict[str, dict[str, float]]:
    """The ranges of [3]: base θ ±10°, the first moving torso axis about home."""
    out: dict[str, dict[str, float]] = {}
    if robot.base_names:
        out[robot.base_names[2]] = {"lower_deg": -10.0, "upper_deg": 10.0}
    moving = [n for n in robot.torso_names if not robot.is_dummy(n)]
    if moving:
        slot = robot.slot(moving[0])
        lower, upper, _ = robot.slot_limits
        home = float(robot.home_port()[slot.index])
        span = _TORSO_SPAN[slot.unit]
        lo = max(home - span, float(lower[slot.index]) / slot.to_si)
        hi = min(home + span, float(upper[slot.index]) / slot.to_si)
        out[moving[0]] = {f"lower_{slot.unit}": round(lo, 6), f"upper_{slot.unit}": round(hi, 6)}
    return out


def _phases(robot: RobotDescription, duration: float, t: float) -> list[dict[str, Any]]:
    arms = [a for a in ("right", "left") if a in robot.arms]
    dual = len(arms) == 2
    base = bool(robot.base_names)
    # an elbow target only where the arm alone can reach it: 7 joints or more (a 6-joint arm's
    # elbow angle is fixed by its hand pose and the torso, which gets no target)
    elbows = {a: robot.arms[a].has_swivel and len(robot.arms[a].joints) >= 7 for a in arms}
    phases: list[dict[str, Any]] = []

    def phase(name: str, function: int, type_: str, **more: Any) -> None:
        phases.append({"name": name, "function": function, "type": type_, "duration_s": duration,
                       **more})  # fmt: skip

    # ------------------------------------------------ redundant axes commanded ([4], [5])
    steps = _vehicle_steps(robot)
    sign = {"right": 1.0, "left": -1.0}
    for k, type_ in enumerate([*(a.upper() for a in arms), *(["DUAL"] if dual else [])]):
        members = arms if type_ == "DUAL" else [type_.lower()]
        go: dict[str, Any] = {}
        back: dict[str, Any] = {}
        if base:
            go["vehicle"] = {**steps[k], "time_s": t}
            back["vehicle"] = {**{a: -v for a, v in steps[k].items()}, "time_s": t}
        for arm in members:
            if elbows[arm]:
                angle = 10.0 * sign[arm]
                go[f"{arm}_elbow"] = {"elbow_deg": angle, "time_s": t}
                back[f"{arm}_elbow"] = {"elbow_deg": -angle, "time_s": t}
        for arm in members:
            xyz = (50.0, -25.0, 30.0) if type_ != "DUAL" else (-50.0, 25.0, -30.0)
            back[arm] = _hand(xyz if arm == "right" else _mirror(xyz), (0.0, -8.0, 0.0), t)
            if type_ == "DUAL":
                back[arm]["rpy_deg"] = [0.0, 8.0, 0.0]
        phase(f"[4] SELF-MOTION {type_}", 4, type_, **go)
        phase(f"[5] CP + REDUNDANT {type_}", 5, type_, **back)
    # ------------------------------------------ mode 0: redundant axes move by themselves
    for arm in arms:
        side = arm.upper()
        mirror = (lambda v: v) if arm == "right" else _mirror
        phase(f"[1] CP {side}", 1, side, hold_other_arm=dual,
              **{arm: _hand(mirror((60.0, -30.0, 40.0)), (0.0, -8.0, 0.0), t)})  # fmt: skip
        arm_only = _locked(robot, torso=True)
        if not arm_only and dual:
            arm_only = {f"{arms[1 - arms.index(arm)]}_elbow": False}
        phase(f"[2] CP {side}, arm only", 2, side, redundancy=arm_only,
              **{arm: _hand(mirror((-60.0, 30.0, -40.0)), (0.0, 8.0, 0.0), t)})  # fmt: skip
        if dual:
            limits = _limits(robot)
            phase(f"[3] HOLD {side}", 3, side, **({"limits": limits} if limits else {}),
                  **{arm: {"xyz_mm": list(mirror((100.0, 0.0, 30.0))), "time_s": t}})  # fmt: skip
    if dual:
        phase("[1] CP DUAL", 1, "DUAL",
              right=_hand((-100.0, -25.0, 0.0), (0.0, 0.0, -8.0), t),
              left=_hand((-100.0, 25.0, 0.0), (0.0, 0.0, 8.0), t))  # fmt: skip
        locked = _locked(robot, torso=True)
        phase("[2] CP DUAL, arms only", 2, "DUAL", redundancy=locked or {"left_elbow": False},
              right=_hand((0.0, 25.0, -30.0), (0.0, 0.0, 8.0), t),
              left=_hand((0.0, -25.0, -30.0), (0.0, 0.0, -8.0), t))  # fmt: skip
    return phases


def generate_scenario(robot: RobotDescription, name: str = "default") -> str:
    """The text of the scenario file ``name`` (``default`` or ``short``) generated for
    ``robot`` (see the module documentation)."""
    if name not in GENERATED:
        raise ValueError(f"no generated scenario {name!r}: expected one of {', '.join(GENERATED)}")
    duration, motion = GENERATED[name]
    home = robot.home_port()
    initial = {
        f"{slot.name}_{slot.unit}": float(home[slot.index])
        for slot in robot.slots
        if home[slot.index] != 0.0
    }
    doc = {
        "name": name,
        "description": f"generated for {robot.name} ({Path(robot.source).name}): every "
        f"(function, type) pair from home, {duration:g} s per phase",
        "initial": initial,
        "phases": _phases(robot, duration, motion),
    }
    header = (
        f"# Generated by redundancy.components.scenario_generate for {robot.name}: the '{name}'\n"
        "# scenario of a robot other than SmartPal5 (docs/sample-system.md). Format:\n"
        "# docs/scenarios.md.\n"
    )
    body = yaml.safe_dump(
        doc, sort_keys=False, width=100, allow_unicode=True, default_flow_style=None
    )
    return header + body
