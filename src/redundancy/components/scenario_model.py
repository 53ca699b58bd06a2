"""The data of a checked scenario (format: ``docs/scenarios.md``): its phases, their targets and
service calls, and the rules that tie a motion function to a mode and an arm type.

Numbers are in the ports' units (mm, degree, seconds), as written in the file;
:mod:`.scenario` reads and checks a file into these types, :mod:`.scenario_plan` compiles them
into the Planner's timeline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from ..core.types import LimitValue, Mode, RedundantAxesMask, RightLeft
from ..model import RobotDescription
from ..model.rotations import rpy_matrix
from ..rtc.errors import SourceLocation

__all__ = [
    "ARM_OF_TYPE",
    "FUNCTION_MODE",
    "FUNCTION_NAMES",
    "ROTATION_INPUT_TOLERANCE",
    "AxisTarget",
    "HandTarget",
    "OffsetSpec",
    "PhaseHeader",
    "PhaseSpec",
    "Reference",
    "Scenario",
    "VehicleTarget",
    "rpy_to_matrix",
]

ROTATION_INPUT_TOLERANCE = 1e-4
"""A rotation matrix ``R`` written in a scenario must satisfy max|RᵀR − I| ≤ this (hand-typed
decimals); it is then made exactly orthonormal (nearest rotation, by SVD) before it is sent."""

FUNCTION_MODE: Mapping[int, Mode] = MappingProxyType(
    {1: Mode.CP, 2: Mode.CP, 3: Mode.CP, 4: Mode.REDUNDANT, 5: Mode.CP_AND_REDUNDANT}
)
"""The ``selectMode`` mode each motion function implies (spec §3)."""

ARM_OF_TYPE: Mapping[RightLeft, tuple[str, ...]] = MappingProxyType(
    {RightLeft.RIGHT: ("right",), RightLeft.LEFT: ("left",), RightLeft.DUAL: ("right", "left")}
)
"""The arms a ``RightLeft`` type controls."""

FUNCTION_NAMES: Mapping[int, str] = MappingProxyType(
    {
        1: "CP motion",
        2: "CP motion with chosen redundant axes",
        3: "HOLD motion of the other arm",
        4: "self-motion, redundant axes specified",
        5: "CP motion and redundant-axis motion",
    }
)


class Reference(StrEnum):
    """What a target's numbers are measured from.

    ``previous``: the previous target of the same thing (the initial pose before any), so
    targets accumulate phase after phase; ``initial``: the pose of the initial configuration;
    ``absolute``: the numbers are the target itself, in the original frame O."""

    PREVIOUS = "previous"
    INITIAL = "initial"
    ABSOLUTE = "absolute"


@dataclass(frozen=True)
class HandTarget:
    """A control-point target of one hand. ``xyz_mm``: translation [mm] along the axes of frame
    O (relative) or position in O (absolute); ``rotation``: 3×3 row-major, applied in O's axes
    about the control point (relative: R = R_rel·R_ref) or the orientation in O (absolute); None
    keeps the reference's. ``time_s``: interpolation time [s]."""

    xyz_mm: tuple[float, float, float] | None
    rotation: tuple[float, ...] | None
    time_s: float
    reference: Reference


@dataclass(frozen=True)
class VehicleTarget:
    """Vehicle target in frame O: x, y [mm] (along O's axes when relative), θ [deg]; None keeps
    the reference's value. ``time_s``: interpolation time [s]."""

    x_mm: float | None
    y_mm: float | None
    theta_deg: float | None
    time_s: float
    reference: Reference


@dataclass(frozen=True)
class AxisTarget:
    """An elbow angle ψ or the waist pitch ry target [deg], with its interpolation time [s]."""

    value_deg: float
    time_s: float
    reference: Reference


@dataclass(frozen=True)
class OffsetSpec:
    """A ``setControlPointOffset`` call: control point = hand frame ∘ (R, xyz_mm) for ``type``."""

    type: RightLeft
    xyz_mm: tuple[float, float, float]
    rotation: tuple[float, ...]


@dataclass(frozen=True)
class PhaseHeader:
    """What names a phase and its motion: its position and name in the file, the spec's
    motion function (1–5), ``type`` (which hand), ``mode`` and whether the other hand is held."""

    index: int
    name: str
    function: int
    type: RightLeft
    mode: Mode
    hold_other_arm: bool


@dataclass(frozen=True)
class PhaseSpec(PhaseHeader):
    """One checked phase.

    ``start_s`` is its start on the trajectory module's clock [s] (the sum of the durations
    before it). ``redundancy`` is the mask ``selectRedundancy`` receives at its start (functions
    1–3; None for 4 and 5, which ignore it): the IDL's :class:`RedundantAxesMask` on SmartPal5,
    whose axes it names, else ``{axis: bool}`` for every redundant axis of the robot (axes the
    file leaves out: true); ``limits`` the ranges it lists (port units; the other axes keep the
    robot model's limits). ``hands``, ``vehicle``, ``elbows`` (by arm name)
    and ``waist`` are the targets the file gives."""

    duration_s: float
    start_s: float
    redundancy: RedundantAxesMask | Mapping[str, bool] | None
    limits: Mapping[str, LimitValue]
    offsets: tuple[OffsetSpec, ...]
    reset_original_frame: bool
    hands: Mapping[str, HandTarget]
    vehicle: VehicleTarget | None
    elbows: Mapping[str, AxisTarget]
    waist: AxisTarget | None
    description: str = ""
    location: SourceLocation | None = None

    @property
    def end_s(self) -> float:
        """End of the phase on the trajectory module's clock [s]."""
        return self.start_s + self.duration_s

    @property
    def arms(self) -> tuple[str, ...]:
        """The arms of the phase's type ("right", "left")."""
        return ARM_OF_TYPE[self.type]

    @property
    def label(self) -> str:
        """``[3] HOLD RIGHT``-like summary: function, its name and the type."""
        return f"[{self.function}] {FUNCTION_NAMES[self.function]}, {self.type.name}"


@dataclass(frozen=True)
class Scenario:
    """A checked scenario. ``initial`` maps virtual-model slot names to their start values in
    port units (mm for vehicle x/y, degree otherwise); unlisted slots start at 0."""

    name: str
    description: str
    file: str
    initial: Mapping[str, float]
    phases: tuple[PhaseSpec, ...]
    robot: RobotDescription = field(repr=False, compare=False)

    def initial_q(self) -> npt.NDArray[np.float64]:
        """The initial virtual-model configuration (``q_cur_in`` layout, port units: mm, deg):
        the simulator's start configuration."""
        q = np.zeros(self.robot.n_slots)
        for slot, value in self.initial.items():
            q[self.robot.index(slot)] = value
        return q

    @property
    def total_duration_s(self) -> float:
        """Sum of the phase durations [s]."""
        return self.phases[-1].end_s

    def phase_at(self, t: float) -> PhaseSpec | None:
        """The phase running at time ``t`` [s] on the trajectory's clock (None before 0 or after
        the end)."""
        for phase in self.phases:
            if phase.start_s <= t < phase.end_s:
                return phase
        return None


def rpy_to_matrix(rpy_deg: tuple[float, float, float] | list[float]) -> npt.NDArray[np.float64]:
    """Roll, pitch, yaw [deg] → R = Rz(yaw)·Ry(pitch)·Rx(roll) (rotations about fixed axes x,
    then y, then z; the URDF convention)."""
    return rpy_matrix([math.radians(float(v)) for v in rpy_deg])
