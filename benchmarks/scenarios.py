"""The closed-loop scenarios shared by every contender of the issue-3 benchmark.

All contenders (the core, pink, mink) start from the same comfortable pose and chase the same
targets, precomputed for one period of the motion (so generating them costs nothing in the
timed region):

* ``dual-cp``: DUAL mode 0 — both hands along a slow circle (radius 30 mm, one turn in 4 s,
  in the trunk's lateral–vertical plane, mirrored for the left hand), orientation kept;
* ``right-hold``: RIGHT mode 0 with HOLD of the left arm — the right hand on the circle, the left
  hand's pose held (a strict constraint);
* ``dual-redundant``: DUAL mode 2 — both hands on the circle while ``redun_ref_in`` moves the
  vehicle forward and back (±40 mm) and swings both elbow angles (±10°, mirrored), waist pitch kept.

The motions are feasible within the joint limits (a 50 mm circle drives J6 into its limit, and
mode 2, which fixes the elbow and the waist, then cannot follow).

The comfortable pose: arm J1 = 20°, J2 = −10°, J4 = 60° on both arms, everything else 0 (q = 0
with hanging arms is a degenerate case: the swivel angle is undefined for a straight arm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

import redundancy as rd
from redundancy.components.ports import port_catalog
from redundancy.kinematics import Kinematics
from redundancy.model import RobotDescription, SlotKind
from redundancy.model.ports import poses_to_port

__all__ = [
    "PERIOD",
    "SCENARIOS",
    "Motion",
    "Scenario",
    "comfortable_pose",
    "waist_drives",
]

FloatArray = npt.NDArray[np.float64]
PERIOD = 0.01  # control period [s]
CIRCLE_RADIUS = 0.03  # m
CIRCLE_TIME = 4.0  # s per turn
VEHICLE_SWING = 0.04  # m
ELBOW_SWING = math.radians(10.0)


def comfortable_pose(robot: RobotDescription) -> FloatArray:
    """The start pose in port units (mm, degree): the robot file's ``home`` (SmartPal5: J1 = 20°,
    J2 = −10°, J4 = 60° on both arms)."""
    return robot.home_port()


def waist_drives(robot: RobotDescription) -> tuple[tuple[str, float], tuple[str, float]]:
    """``((lower joint, c_l), (upper joint, c_u))`` of the coupled waist coordinate:
    lower = c_l·ry, upper = c_u·ry (SmartPal5: −1/3 and 4/3)."""
    (slot,) = robot.slots_of_kind(SlotKind.WAIST)
    lower, upper = robot.slots[slot].drives
    return lower, upper


@dataclass(frozen=True)
class Scenario:
    """One motion function of the core and what the contenders must do in it."""

    key: str
    title: str
    mode: rd.Mode
    type: rd.RightLeft
    hold: bool

    @property
    def moving_arms(self) -> tuple[int, ...]:
        return (0, 1) if self.type == rd.RightLeft.DUAL else (int(self.type),)

    @property
    def held_arms(self) -> tuple[int, ...]:
        if not self.hold:
            return ()
        return tuple(a for a in (0, 1) if a not in self.moving_arms)

    @property
    def redundant_targets(self) -> bool:
        """True when ``redun_ref_in`` drives the redundant axes (modes 1 and 2)."""
        return self.mode != rd.Mode.CP


SCENARIOS: tuple[Scenario, ...] = (
    Scenario(
        "dual-cp", "DUAL mode 0 (both hands on a circle)", rd.Mode.CP, rd.RightLeft.DUAL, False
    ),
    Scenario(
        "right-hold",
        "RIGHT mode 0, HOLD left (right hand on a circle)",
        rd.Mode.CP,
        rd.RightLeft.RIGHT,
        True,
    ),
    Scenario(
        "dual-redundant",
        "DUAL mode 2 (hands on a circle + vehicle/elbows from redun_ref_in)",
        rd.Mode.CP_AND_REDUNDANT,
        rd.RightLeft.DUAL,
        False,
    ),
)


class Motion:
    """The targets of a scenario for one turn of the circle (``cycles`` control periods), in SI
    (4 × 4 hand poses in the original frame O = the world at start) and in port units."""

    def __init__(self, scenario: Scenario, robot: RobotDescription | None = None) -> None:
        self.scenario = scenario
        self.robot = robot if robot is not None else rd.load_robot()
        self.q0_port = comfortable_pose(self.robot)
        self.q0_si = self.q0_port * self.robot.to_si
        kin = Kinematics(self.robot)
        kin.update(self.q0_si)
        self.start_poses = kin.control_point.copy()  # (2, 4, 4)
        self.start_redundant = kin.redundant.copy()  # SI, redun_cur_out order
        self.cycles = round(CIRCLE_TIME / PERIOD)
        self._ports = port_catalog(self.robot)

    def time(self, k: int) -> float:
        return (k % self.cycles) * PERIOD

    @cached_property
    def hand_targets(self) -> FloatArray:
        """(cycles, 2, 4, 4): the target pose of each hand per cycle (held/still hands: their
        start pose)."""
        out = np.repeat(self.start_poses[None], self.cycles, axis=0)
        w = 2.0 * math.pi / CIRCLE_TIME
        for k in range(self.cycles):
            t = k * PERIOD
            for arm in self.scenario.moving_arms:
                side = 1.0 if arm == 0 else -1.0  # mirror the left hand (y)
                out[k, arm, 1, 3] += side * CIRCLE_RADIUS * math.sin(w * t)
                out[k, arm, 2, 3] += CIRCLE_RADIUS * (1.0 - math.cos(w * t))
        return out

    @cached_property
    def redundant_targets(self) -> FloatArray:
        """(cycles, n_redundant): the redundant-axis targets per cycle [SI]."""
        r = self.robot
        out = np.repeat(self.start_redundant[None], self.cycles, axis=0)
        w = 2.0 * math.pi / CIRCLE_TIME
        ix = r.redundant_index("vehicle_x")
        elbows = [r.redundant_index(f"{arm}_elbow") for arm in r.arms]
        for k in range(self.cycles):
            s = math.sin(w * k * PERIOD)
            out[k, ix] += VEHICLE_SWING * s
            for side, i in zip((1.0, -1.0), elbows, strict=True):  # mirrored elbows
                out[k, i] += side * ELBOW_SWING * s
        return out

    @cached_property
    def xyzr_port(self) -> FloatArray:
        """(cycles, 24): ``xyzR_in`` per cycle [mm, row-major rotation]."""
        layout = self._ports.layout("RedundancySolutionCore", "xyzR_in")
        return np.stack([poses_to_port(layout, T) for T in self.hand_targets])

    @cached_property
    def redun_port(self) -> FloatArray:
        """(cycles, 8): ``redun_ref_in`` per cycle [mm, degree]."""
        scale = np.array([1.0 / a.to_si for a in self.robot.redundant])
        out: FloatArray = self.redundant_targets * scale
        return out
