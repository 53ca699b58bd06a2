"""Robot description: the URDF plus the virtual-model map of the redundancy module.

A robot is described by a robot file (format 1, ``shared/spec/robot-file.md``; the shipped ones
are ``data/*.yaml``) and loaded by :func:`redundancy.model.load_robot`. The description knows

* the *virtual model*: the slots of ``q_cur_in`` / ``q_ref_out`` (spec §2), their port units,
  which model joints each slot drives (with coefficients: the SmartPal5 waist pitch ``ry`` drives
  the lower joint by −ry/3 and the upper joint by 4·ry/3), dummies and pass-through slots;
* the *active coordinates*: the virtual slots the solver moves (vehicle x, y, θ, waist, arm
  joints), in slot order — 18 for SmartPal5;
* the arms (the joints whose origins are shoulder, elbow and wrist, the hand frame), the trunk
  frame and its downward direction, the vehicle and its drive;
* the *real model*: the joint order of the controller's and simulator's ports.

Nothing outside this layer hard-codes a slot index: ask the description
(``robot.index("waist_ry")``, ``robot.arm_slots("right")``, ``robot.active``).

Units: SI inside (m, rad, m/s, rad/s). ``VirtualSlot.to_si`` is the factor from port units
(mm, degree) to SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from .collision import CollisionGeometry
from .urdf_model import AddedBase, UrdfJoint, build_model

__all__ = [
    "ArmDescription",
    "RealSlot",
    "RedundantAxis",
    "RobotDescription",
    "SlotKind",
    "VehicleDescription",
    "VirtualSlot",
    "WheelDescription",
]

UNIT_TO_SI = {"mm": 1e-3, "m": 1.0, "deg": math.pi / 180.0, "rad": 1.0}


class SlotKind(StrEnum):
    """What a virtual slot is."""

    VEHICLE_X = "vehicle_x"
    VEHICLE_Y = "vehicle_y"
    VEHICLE_THETA = "vehicle_theta"
    WAIST = "waist"
    ARM = "arm"
    PASSTHROUGH = "passthrough"  # carried from q_cur_in to q_ref_out, never moved by the solver
    DUMMY = "dummy"  # no joint behind it; passed through unchanged

    @property
    def is_active(self) -> bool:
        """True when the solver moves slots of this kind."""
        return self not in (SlotKind.PASSTHROUGH, SlotKind.DUMMY)

    @property
    def is_vehicle(self) -> bool:
        return self in (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y, SlotKind.VEHICLE_THETA)


class _PortUnit:
    """A value with a port unit (``unit``: "mm" or "deg")."""

    unit: str

    @property
    def to_si(self) -> float:
        """Factor from the port unit to SI (mm → m, degree → rad)."""
        return UNIT_TO_SI[self.unit]


@dataclass(frozen=True)
class VirtualSlot(_PortUnit):
    """One slot of the virtual model (``q_cur_in``/``q_ref_out``)."""

    index: int
    name: str
    unit: str  # port unit: "mm" or "deg"
    kind: SlotKind
    drives: tuple[tuple[str, float], ...] = ()  # (model joint, coefficient): joint = coef * slot
    arm: str | None = None


@dataclass(frozen=True)
class ArmDescription:
    """An arm: its joints (root → tip), the joints whose origins are the shoulder centre S,
    elbow point E and wrist centre W of the swivel angle (``None`` for an arm without an elbow
    axis), and the hand frame (the control point)."""

    name: str
    joints: tuple[str, ...]
    shoulder: str | None
    elbow: str | None
    wrist: str | None
    hand: str

    @property
    def has_swivel(self) -> bool:
        """True when the arm has an elbow (swivel) axis."""
        return self.shoulder is not None


@dataclass(frozen=True)
class WheelDescription:
    """A drive wheel: its joint, centre and axle (unit vector) in the vehicle frame, radius [m].

    A positive wheel rotation (right-hand rule about the axle) rolls the wheel centre along
    ``rolling = axle × z``."""

    joint: str
    position: tuple[float, float, float]
    axle: tuple[float, float, float]
    radius: float

    @property
    def rolling(self) -> tuple[float, float, float]:
        ax, ay, _ = self.axle
        return (ay, -ax, 0.0)


@dataclass(frozen=True)
class VehicleDescription:
    """The planar base: ``kind`` (holonomic or differential), its x, y, θ joints, speed limits
    and drive (``drive_kind`` ``"none"`` without wheels)."""

    kind: str
    x: str
    y: str
    theta: str
    max_speed: float  # m/s, norm of the (x, y) velocity
    max_yaw_rate: float  # rad/s
    drive_kind: str
    wheels: tuple[WheelDescription, ...]


@dataclass(frozen=True)
class RedundantAxis(_PortUnit):
    """One redundant axis of ``redun_ref_in`` / ``redun_cur_out``: a virtual slot (``slot`` is its
    index) or an arm's elbow angle (``arm`` is the arm's name). ``unit`` is the port unit."""

    index: int
    name: str
    unit: str
    slot: int | None = None
    arm: str | None = None


@dataclass(frozen=True)
class RealSlot:
    """One slot of the real model's joint vector (controller/simulator ports, rad)."""

    index: int
    name: str
    joints: tuple[str, ...]
    gripper: bool = False  # the sample system's controller drives it to its gripper_deg target


@dataclass(frozen=True)
class RobotDescription:
    """A dual-arm mobile manipulator: URDF, virtual model, arms, base, real model.

    ``joints`` are the moving joints of the model (the URDF's, and the base axes the robot file
    adds); ``home`` the comfortable pose (joint → m or rad; joints left out are 0); ``vehicle``
    is ``None`` for a fixed base; ``collision`` the self-collision shapes (in link frames) and
    the pairs checked (:mod:`redundancy.model.collision`; empty without a ``collision``
    section)."""

    name: str
    source: Path
    urdf_path: Path
    added_base: AddedBase | None
    joints: dict[str, UrdfJoint]
    frames: frozenset[str]
    slots: tuple[VirtualSlot, ...]
    arms: dict[str, ArmDescription]
    trunk_frame: str
    trunk_down: tuple[float, float, float]
    vehicle: VehicleDescription | None
    real_slots: tuple[RealSlot, ...]
    redundant: tuple[RedundantAxis, ...]
    home: dict[str, float]
    collision: CollisionGeometry = field(default_factory=lambda: CollisionGeometry((), ()))
    _by_name: dict[str, VirtualSlot] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._by_name.update({slot.name: slot for slot in self.slots})

    # ------------------------------------------------------------------------ model
    def build_model(self) -> pin.Model:
        """A new Pinocchio model of the whole robot (the URDF, with the added base axes)."""
        return build_model(self.urdf_path, self.added_base)

    @property
    def base_kind(self) -> str:
        """``fixed``, ``holonomic`` or ``differential``."""
        return "fixed" if self.vehicle is None else self.vehicle.kind

    @property
    def slot_names(self) -> tuple[str, ...]:
        """The names of ``q_cur_in`` / ``q_ref_out``, in port order."""
        return tuple(s.name for s in self.slots)

    @property
    def redundant_names(self) -> tuple[str, ...]:
        """The names of ``redun_ref_in`` / ``redun_cur_out``, in port order."""
        return tuple(a.name for a in self.redundant)

    def home_virtual(self) -> np.ndarray:
        """The home pose as a virtual-model vector (SI, shape (n_slots,)): each slot's value
        from its first joint (base axes and dummies 0)."""
        x = np.zeros(self.n_slots)
        for slot in self.slots:
            if slot.drives and not slot.kind.is_vehicle:
                joint, coef = slot.drives[0]
                x[slot.index] = self.home.get(joint, 0.0) / coef + 0.0  # no −0.0
        return x

    def home_port(self) -> np.ndarray:
        """The home pose in port units (``q_cur_in``: mm, degree), rounded to 1e-9 (so that a
        home written in rad as 60° is 60.0 degrees, not 59.99999999999999)."""
        port: np.ndarray = np.round(self.home_virtual() / self.to_si, 9)
        return port

    def home_configuration(self, model: pin.Model) -> np.ndarray:
        """Pinocchio's configuration of ``model`` at the home pose (joints not listed: 0)."""
        q: np.ndarray = pin.neutral(model)
        for name, value in self.home.items():
            if not model.existJointName(name):
                continue
            joint = model.joints[model.getJointId(name)]
            if joint.nq == 2:
                q[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
            else:
                q[joint.idx_q] = value
        return q

    # ----------------------------------------------------------------- virtual slots
    @property
    def n_slots(self) -> int:
        """Length of ``q_cur_in`` / ``q_ref_out`` (23 for SmartPal5)."""
        return len(self.slots)

    def slot(self, name: str) -> VirtualSlot:
        """The virtual slot called ``name`` (KeyError with the known names otherwise)."""
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no virtual slot {name!r}; known: {sorted(self._by_name)}") from None

    def index(self, name: str) -> int:
        """Index of the virtual slot called ``name`` in ``q_cur_in``."""
        return self.slot(name).index

    def slots_of_kind(self, kind: SlotKind) -> tuple[int, ...]:
        return tuple(s.index for s in self.slots if s.kind == kind)

    def arm_slots(self, arm: str) -> tuple[int, ...]:
        """Virtual-slot indices of the joints of ``arm`` ("right" or "left"), in order."""
        found = tuple(s.index for s in self.slots if s.kind == SlotKind.ARM and s.arm == arm)
        if not found:
            raise KeyError(f"no arm {arm!r}; known: {sorted(self.arms)}")
        return found

    @cached_property
    def to_si(self) -> np.ndarray:
        """Per-slot factor from port units to SI, shape (n_slots,)."""
        return np.array([s.to_si for s in self.slots])

    # ----------------------------------------------------------- active coordinates
    @cached_property
    def active(self) -> tuple[int, ...]:
        """Virtual-slot indices of the active coordinates (what the solver moves), in order."""
        return tuple(s.index for s in self.slots if s.kind.is_active)

    @property
    def n_active(self) -> int:
        return len(self.active)

    def active_index(self, name: str) -> int:
        """Position of the virtual slot ``name`` among the active coordinates."""
        return self.active.index(self.index(name))

    def active_arm(self, arm: str) -> tuple[int, ...]:
        """Positions of ``arm``'s joints among the active coordinates."""
        return tuple(self.active.index(i) for i in self.arm_slots(arm))

    @cached_property
    def active_vehicle(self) -> tuple[int, int, int]:
        """Positions of vehicle x, y, θ among the active coordinates."""
        kinds = (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y, SlotKind.VEHICLE_THETA)
        pos = [self.active.index(self.slots_of_kind(k)[0]) for k in kinds]
        return (pos[0], pos[1], pos[2])

    @cached_property
    def active_waist(self) -> tuple[int, ...]:
        """Positions of the waist coordinate(s) among the active coordinates."""
        return tuple(self.active.index(i) for i in self.slots_of_kind(SlotKind.WAIST))

    def _slot_limits(self, slot: VirtualSlot) -> tuple[float, float, float]:
        lower, upper, velocity = -math.inf, math.inf, math.inf
        for joint_name, coef in slot.drives:
            joint = self.joints[joint_name]
            lo, hi = sorted((joint.lower / coef, joint.upper / coef))
            lower, upper = max(lower, lo), min(upper, hi)
            velocity = min(velocity, joint.velocity / abs(coef))
        if self.vehicle is not None and slot.kind in (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y):
            velocity = self.vehicle.max_speed
        elif self.vehicle is not None and slot.kind == SlotKind.VEHICLE_THETA:
            velocity = self.vehicle.max_yaw_rate
        return lower, upper, velocity

    @cached_property
    def slot_limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lower, upper, velocity) of every virtual slot in SI, shape (n_slots,) each: as
        :attr:`active_limits`, and ±inf for what has no joint behind it (dummies) or no range
        (vehicle θ)."""
        rows = [self._slot_limits(slot) for slot in self.slots]
        arr = np.array(rows, dtype=float)
        return arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy()

    @cached_property
    def active_limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lower, upper, velocity) of the active coordinates in SI, from the coupled joints.

        A slot driving several joints (the waist) gets the intersection of their ranges divided
        by the coefficients, and the smallest velocity limit divided by |coefficient|. The vehicle
        translation's velocity limit applies to the norm of (x, y)."""
        rows = [self._slot_limits(self.slots[i]) for i in self.active]
        arr = np.array(rows, dtype=float)
        return arr[:, 0].copy(), arr[:, 1].copy(), arr[:, 2].copy()

    # ------------------------------------------------------------------ redundant axes
    @property
    def n_redundant(self) -> int:
        """Length of ``redun_ref_in`` / ``redun_cur_out`` (8 for SmartPal5)."""
        return len(self.redundant)

    @cached_property
    def base_names(self) -> tuple[str, ...]:
        """The base axes' names, x, y, θ (SmartPal5: ``vehicle_x`` …); () for a fixed base."""
        kinds = (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y, SlotKind.VEHICLE_THETA)
        return tuple(s.name for k in kinds for s in self.slots if s.kind == k)

    @cached_property
    def torso_names(self) -> tuple[str, ...]:
        """The torso axes' names in port order, dummies included (SmartPal5: ``waist_rx``,
        ``waist_ry``, ``waist_rz``)."""
        base = set(self.base_names)
        return tuple(a.name for a in self.redundant if a.slot is not None and a.name not in base)

    def is_dummy(self, name: str) -> bool:
        """True when the slot or axis ``name`` has no joint behind it."""
        return self.slot(name).kind == SlotKind.DUMMY

    @cached_property
    def redundant_coordinates(self) -> tuple[str, ...]:
        """The redundant axes that are active coordinates of the solver (base axes and moving
        torso axes; the dummies never move), in port order."""
        active = set(self.active)
        return tuple(a.name for a in self.redundant if a.slot is not None and a.slot in active)

    def redundant_index(self, name: str) -> int:
        for axis in self.redundant:
            if axis.name == name:
                return axis.index
        raise KeyError(f"no redundant axis {name!r}; known: {[a.name for a in self.redundant]}")

    # -------------------------------------------------------------------- real model
    @property
    def n_real(self) -> int:
        return len(self.real_slots)

    @property
    def gripper_slot(self) -> int | None:
        """The real slot of the gripper (``real_joints`` entry with ``gripper: true``), if any."""
        return next((s.index for s in self.real_slots if s.gripper), None)

    def real_index(self, name: str) -> int:
        for slot in self.real_slots:
            if slot.name == name:
                return slot.index
        raise KeyError(f"no real slot {name!r}")
