"""``load_robot``: a robot file (format 1) and its URDF → :class:`RobotDescription`.

The file is read and schema-checked by :mod:`redundancy.model.robot_file`; this module checks
it against the URDF (read by Pinocchio, :mod:`redundancy.model.urdf_model`) and builds the
virtual model of ``shared/spec/robot-file.md``:

* ``q_cur_in`` / ``q_ref_out``: the base axes (x, y [mm], θ [deg]; none for a fixed base), the
  torso axes, the right arm's joints, the left arm's joints, the passthrough joints — or the
  explicit ``q_ports`` order, where a name that is no axis or joint is a dummy slot;
* ``redun_ref_in`` / ``redun_cur_out``: the base axes, the torso axes, ``<arm>_elbow`` for
  each arm with a swivel.

Every problem — a schema violation, a joint or frame the URDF does not have, a joint used
twice, a home pose outside the limits — is a :class:`RobotFileError` naming the file, the line
and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from .collision import (
    CollisionGeometry,
    CollisionShape,
    rpy_matrix,
    srdf_disabled_pairs,
    urdf_collision_shapes,
)
from .description import (
    ArmDescription,
    RealSlot,
    RedundantAxis,
    RobotDescription,
    SlotKind,
    VehicleDescription,
    VirtualSlot,
    WheelDescription,
)
from .packages import PACKAGE_SCHEME, PackageNotFoundError, resolve_package_uri
from .robot_file import Locations, RobotFileError, read_robot_file
from .urdf_model import AddedBase, UrdfJoint, UrdfModel, read_urdf

__all__ = ["DATA_DIR", "DEFAULT_ROBOT", "RobotFileError", "load_robot", "shipped_robots"]

DATA_DIR = Path(__file__).parent / "data"
DEFAULT_ROBOT = "smartpal5"
DEFAULT_BASE_NAMES = ("base_x", "base_y", "base_theta")
DEFAULT_BASE_RANGE = 10.0  # m: |x|, |y| of added base axes (SmartPal5's odometry range)
_UNIT_OF_JOINT = {"revolute": "deg", "continuous": "deg", "prismatic": "mm"}


def shipped_robots() -> tuple[str, ...]:
    """The names :func:`load_robot` accepts without a path, sorted."""
    return tuple(sorted(p.stem for p in DATA_DIR.glob("*.yaml")))


def _robot_path(spec: str | Path) -> Path:
    text = str(spec)
    if text in shipped_robots():
        return DATA_DIR / f"{text}.yaml"
    path = Path(spec)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    raise RobotFileError(
        path, 0, "(document)", f"no such robot; shipped robots: {', '.join(shipped_robots())}"
    )


def _coefficient(value: Any) -> float:
    return float(Fraction(str(value)))


@dataclass
class _Builder:
    """The state of one load: the document, its lines and the URDF's joints and frames."""

    doc: dict[str, Any]
    where: Locations
    urdf: UrdfModel
    used: dict[str, tuple[str | int, ...]] = field(default_factory=dict)
    port_names: dict[str, str] = field(default_factory=dict)  # joint → port name

    def error(self, path: tuple[str | int, ...], problem: str) -> RobotFileError:
        return self.where.error(path, problem)

    def joint(self, name: str, path: tuple[str | int, ...], role: str | None = None) -> UrdfJoint:
        """The URDF joint ``name`` (at ``path``); with ``role``, claimed for that role once."""
        joint = self.urdf.joints.get(name)
        if joint is None:
            fixed = " (a fixed joint)" if name in self.urdf.frames else ""
            raise self.error(path, f"no moving joint {name!r} in {self.urdf.path.name}{fixed}")
        if role is not None:
            if name in self.used:
                other = self.where.line(self.used[name])
                raise self.error(path, f"joint {name!r} is already used (line {other})")
            self.used[name] = path
        return joint

    def frame(self, name: str, path: tuple[str | int, ...]) -> str:
        if name not in self.urdf.frames:
            raise self.error(path, f"no link or frame {name!r} in {self.urdf.path.name}")
        return name

    def port_name(self, joint: str) -> str:
        return self.port_names.get(joint, joint)


def _urdf_path(doc: dict[str, Any], where: Locations) -> Path:
    text = str(doc["urdf"])
    if text.startswith(PACKAGE_SCHEME):
        try:
            return resolve_package_uri(text)
        except PackageNotFoundError as exc:
            raise where.error(("urdf",), str(exc)) from None
    path = (where.file.parent / text).resolve()
    if not path.is_file():
        raise where.error(("urdf",), f"no URDF file at {path}")
    return path


def _added_base(doc: dict[str, Any]) -> AddedBase | None:
    base = doc.get("base")
    if base is None or base["kind"] == "fixed" or "joints" in base:
        return None
    names = tuple(base.get("names", DEFAULT_BASE_NAMES))
    return AddedBase(
        names=(str(names[0]), str(names[1]), str(names[2])),
        range=float(base.get("range", DEFAULT_BASE_RANGE)),
        max_speed=float(base["max_speed"]),
        max_yaw_rate=math.radians(float(base["max_yaw_rate"])),
    )


def _wheel(
    b: _Builder, name: str, path: tuple[str | int, ...], theta: str, radius: float
) -> WheelDescription:
    joint = b.joint(name, path, "wheel")
    if joint.parent != theta:
        raise b.error(path, f"wheel {name!r} is not carried by the base joint {theta!r}")
    axle = joint.placement[:3, :3] @ [float(a) for a in joint.axis]
    axle /= math.sqrt(float(axle @ axle))
    return WheelDescription(
        joint=name,
        position=joint.xyz,
        axle=(float(axle[0]), float(axle[1]), float(axle[2])),
        radius=radius,
    )


def _vehicle(b: _Builder, added: AddedBase | None) -> tuple[VehicleDescription | None, list[str]]:
    base = b.doc.get("base")
    if base is None or base["kind"] == "fixed":
        return None, []
    names = [str(n) for n in base.get("names", DEFAULT_BASE_NAMES)]
    if added is not None:
        joints = list(added.names)
        for name in joints:
            b.used[name] = ("base",)
    else:
        joints = []
        for axis, kind in (("x", "prismatic"), ("y", "prismatic"), ("theta", "continuous")):
            path: tuple[str | int, ...] = ("base", "joints", axis)
            joint = b.joint(str(base["joints"][axis]), path, "base")
            if joint.type != kind and not (axis == "theta" and joint.type == "revolute"):
                raise b.error(path, f"base {axis} joint {joint.name!r} is {joint.type}")
            joints.append(joint.name)
    wheels: tuple[WheelDescription, ...] = ()
    drive = base.get("drive")
    if drive is not None:
        radius = float(drive["wheel_radius"])
        wheels = tuple(
            _wheel(b, str(w), ("base", "drive", "wheels", i), joints[2], radius)
            for i, w in enumerate(drive["wheels"])
        )
    vehicle = VehicleDescription(
        kind=str(base["kind"]),
        x=joints[0],
        y=joints[1],
        theta=joints[2],
        max_speed=float(base["max_speed"]),
        max_yaw_rate=math.radians(float(base["max_yaw_rate"])),
        drive_kind=str(drive["kind"]) if drive is not None else "none",
        wheels=wheels,
    )
    return vehicle, names


def _arms(b: _Builder) -> dict[str, ArmDescription]:
    arms: dict[str, ArmDescription] = {}
    for side in ("right", "left"):
        entry = b.doc["arms"].get(side)
        if entry is None:
            continue
        here: tuple[str | int, ...] = ("arms", side)
        joints = [str(j) for j in entry["joints"]]
        for i, name in enumerate(joints):
            b.joint(name, (*here, "joints", i), f"arm {side}")
        hand = b.frame(str(entry["hand"]), (*here, "hand"))
        chain = b.urdf.chain(hand)
        for i, name in enumerate(joints):
            if name not in chain:
                raise b.error((*here, "joints", i), f"joint {name!r} does not carry {hand!r}")
        positions = [chain.index(j) for j in joints]
        if positions != sorted(positions):
            raise b.error((*here, "joints"), "the joints are not in order from root to tip")
        swivel = entry.get("swivel", "default")
        points: list[str | None] = [None, None, None]
        if isinstance(swivel, dict):
            for k, key in enumerate(("shoulder", "elbow", "wrist")):
                name = str(swivel[key])
                b.joint(name, (*here, "swivel", key))
                if name not in joints:
                    raise b.error((*here, "swivel", key), f"{name!r} is not a joint of this arm")
                points[k] = name
            if (
                not joints.index(points[0] or "")
                < joints.index(points[1] or "")
                < joints.index(points[2] or "")
            ):
                raise b.error((*here, "swivel"), "expected shoulder, elbow, wrist root to tip")
        elif swivel == "default" and len(joints) == 7:
            points = [joints[0], joints[3], joints[5]]
        arms[side] = ArmDescription(
            name=side,
            joints=tuple(joints),
            shoulder=points[0],
            elbow=points[1],
            wrist=points[2],
            hand=hand,
        )
    return arms


def _trunk(b: _Builder, arms: dict[str, ArmDescription]) -> tuple[str, tuple[float, float, float]]:
    trunk = b.doc.get("trunk")
    if trunk is None:
        if any(a.has_swivel for a in arms.values()):
            raise b.error(("trunk",), "required key is missing (an arm has a swivel)")
        return "universe", (0.0, 0.0, -1.0)
    frame = b.frame(str(trunk["frame"]), ("trunk", "frame"))
    down = [float(v) for v in trunk["down"]]
    norm = math.sqrt(sum(v * v for v in down))
    if not norm > 1e-9:
        raise b.error(("trunk", "down"), "the down direction is the zero vector")
    return frame, (down[0] / norm, down[1] / norm, down[2] / norm)


@dataclass(frozen=True)
class _Slot:
    """A q-port slot before its index is known."""

    name: str
    unit: str
    kind: SlotKind
    drives: tuple[tuple[str, float], ...] = ()
    arm: str | None = None


def _torso(b: _Builder) -> list[_Slot]:
    slots = []
    for i, entry in enumerate(b.doc.get("torso", [])):
        here: tuple[str | int, ...] = ("torso", i)
        drives = []
        for name, coef in entry["joints"].items():
            b.joint(str(name), (*here, "joints", str(name)), "torso")
            drives.append((str(name), _coefficient(coef)))
        if not drives:
            slots.append(_Slot(str(entry["name"]), "deg", SlotKind.DUMMY))
            continue
        units = {_UNIT_OF_JOINT[b.urdf.joints[j].type] for j, _ in drives}
        if len(units) != 1:
            raise b.error((*here, "joints"), "a coupled axis mixes prismatic and revolute joints")
        slots.append(_Slot(str(entry["name"]), units.pop(), SlotKind.WAIST, tuple(drives)))
    return slots


def _joint_slot(b: _Builder, joint: str, kind: SlotKind, arm: str | None = None) -> _Slot:
    unit = _UNIT_OF_JOINT[b.urdf.joints[joint].type]
    return _Slot(b.port_name(joint), unit, kind, ((joint, 1.0),), arm)


def _ordered(b: _Builder, slots: list[_Slot]) -> list[_Slot]:
    names = [s.name for s in slots]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise b.error(("slot_names",), f"two slots are called {duplicates[0]!r}")
    explicit = b.doc.get("q_ports")
    if explicit is None:
        return slots
    by_name = {s.name: s for s in slots}
    missing = [n for n in names if n not in explicit]
    if missing:
        raise b.error(("q_ports",), f"{missing[0]!r} is missing (every axis and joint once)")
    return [by_name.get(str(n), _Slot(str(n), "deg", SlotKind.DUMMY)) for n in explicit]


def _real_slots(
    b: _Builder, slots: list[_Slot], vehicle: VehicleDescription | None
) -> tuple[RealSlot, ...]:
    entries = b.doc.get("real_joints")
    if entries is None:
        joints = [j for s in slots if not s.kind.is_vehicle for j, _ in s.drives]
        joints += [w.joint for w in vehicle.wheels] if vehicle is not None else []
        return tuple(RealSlot(i, b.port_name(j), (j,)) for i, j in enumerate(joints))
    real = []
    for i, entry in enumerate(entries):
        for k, name in enumerate(entry["joints"]):
            b.joint(str(name), ("real_joints", i, "joints", k))
        driven = tuple(str(j) for j in entry["joints"])
        real.append(RealSlot(i, str(entry["name"]), driven, bool(entry.get("gripper", False))))
    return tuple(real)


def _home(b: _Builder, slots: list[_Slot]) -> dict[str, float]:
    home: dict[str, float] = {}
    for name, value in b.doc.get("home", {}).items():
        path: tuple[str | int, ...] = ("home", str(name))
        joint = b.joint(str(name), path)
        v = float(value)
        if not joint.lower - 1e-12 <= v <= joint.upper + 1e-12:
            raise b.error(
                path, f"{v:g} is outside the joint's range {joint.lower:g} … {joint.upper:g}"
            )
        home[joint.name] = v
    for slot in slots:
        if len(slot.drives) > 1:
            (first, c0), *rest = slot.drives
            axis = home.get(first, 0.0) / c0
            for other, c in rest:
                if not math.isclose(home.get(other, 0.0), c * axis, abs_tol=1e-9):
                    raise b.error(
                        ("home", other), f"does not follow the coupled axis {slot.name!r}"
                    )
    return home


def _file_or_package(where: Locations, text: str, key: tuple[str | int, ...]) -> Path:
    if text.startswith(PACKAGE_SCHEME):
        try:
            return resolve_package_uri(text)
        except PackageNotFoundError as exc:
            raise where.error(key, str(exc)) from None
    path = (where.file.parent / text).resolve()
    if not path.is_file():
        raise where.error(key, f"no file at {path}")
    return path


def _shape(link: str, index: int, entry: dict[str, Any]) -> CollisionShape:
    (kind, spec), *_ = entry.items()
    if kind == "capsule":
        a, b = np.array(spec["from"], dtype=float), np.array(spec["to"], dtype=float)
        return CollisionShape.capsule(link, index, a, b, float(spec["radius"]))
    if kind == "sphere":
        c = np.array([float(v) for v in spec["center"]])
        return CollisionShape.capsule(link, index, c, c, float(spec["radius"]))
    local = np.eye(4)
    rpy = [float(v) for v in spec.get("rpy", (0.0, 0.0, 0.0))]
    local[:3, :3] = rpy_matrix((rpy[0], rpy[1], rpy[2]))
    local[:3, 3] = [float(v) for v in spec.get("xyz", (0.0, 0.0, 0.0))]
    size = [float(v) for v in spec["size"]]
    return CollisionShape.box(link, index, (size[0], size[1], size[2]), local)


def _collision(b: _Builder, urdf_path: Path, moving: set[str]) -> CollisionGeometry:
    """The ``collision`` section: shapes per link, and the pairs to check (every pair of shapes
    on two links that are neither carried by the same moving joint, nor adjacent, nor
    disabled by the SRDF or ``disable``). ``moving``: the joints of the ports (the others —
    fingers, wheels — are held at home, so the links they carry are rigid with their parent)."""
    section = b.doc.get("collision")
    if section is None:
        return CollisionGeometry((), ())
    here: tuple[str | int, ...] = ("collision",)
    shapes: list[CollisionShape] = []
    for link, entries in section.get("shapes", {}).items():
        b.frame(str(link), (*here, "shapes", str(link)))
        shapes += [_shape(str(link), i, e) for i, e in enumerate(entries)]
    from_urdf = section.get("urdf", False)
    if from_urdf is not False:
        listed = {str(k) for k in section.get("shapes", {})}
        if isinstance(from_urdf, list):
            for i, link in enumerate(from_urdf):
                b.frame(str(link), (*here, "urdf", i))
        wanted = None if from_urdf is True else {str(v) for v in from_urdf}
        shapes += [
            s
            for s in urdf_collision_shapes(urdf_path, listed)
            if s.link in b.urdf.frames and (wanted is None or s.link in wanted)
        ]
    disabled: set[frozenset[str]] = set()
    if "srdf" in section:
        srdf = _file_or_package(b.where, str(section["srdf"]), (*here, "srdf"))
        disabled |= {frozenset(p) for p in srdf_disabled_pairs(srdf)}
    for i, pair in enumerate(section.get("disable", [])):
        for k, link in enumerate(pair):
            b.frame(str(link), (*here, "disable", i, k))
        disabled.add(frozenset(str(v) for v in pair))

    # the moving joint of each link, and the nearest moving joint with shapes above it
    def chain(link: str) -> tuple[str, ...]:
        return ("universe", *(j for j in b.urdf.chain(link) if j in moving))

    joint_of = {s.link: chain(s.link)[-1] for s in shapes}
    with_shapes = set(joint_of.values())

    def parent_body(link: str) -> str:
        for joint in reversed(chain(link)[:-1]):
            if joint in with_shapes:
                return joint
        return ""

    parent = {link: parent_body(link) for link in joint_of}
    pairs: list[tuple[int, int]] = []
    for i, si in enumerate(shapes):
        for j in range(i + 1, len(shapes)):
            sj = shapes[j]
            ji, jj = joint_of[si.link], joint_of[sj.link]
            if ji == jj or parent[si.link] == jj or parent[sj.link] == ji:
                continue
            if frozenset((si.link, sj.link)) in disabled:
                continue
            pairs.append((i, j))
    return CollisionGeometry(tuple(shapes), tuple(pairs))


def load_robot(spec: str | Path = DEFAULT_ROBOT) -> RobotDescription:
    """Load a robot: a shipped name (:func:`shipped_robots`; default ``smartpal5``) or the path
    of a robot file. Raises :class:`RobotFileError` (file, line, key) for a bad file."""
    path = _robot_path(spec).resolve()
    doc, where = read_robot_file(path)
    added = _added_base(doc)
    urdf_path = _urdf_path(doc, where)
    try:
        urdf = read_urdf(urdf_path, added)
    except (RuntimeError, ValueError, NotImplementedError) as exc:
        raise where.error(("urdf",), f"Pinocchio cannot read {urdf_path}: {exc}") from None
    b = _Builder(
        doc, where, urdf, port_names={str(k): str(v) for k, v in doc.get("slot_names", {}).items()}
    )
    for joint in b.port_names:
        b.joint(joint, ("slot_names", joint))
    vehicle, base_names = _vehicle(b, added)
    arms = _arms(b)
    trunk_frame, trunk_down = _trunk(b, arms)
    slots: list[_Slot] = []
    if vehicle is not None:
        kinds = (SlotKind.VEHICLE_X, SlotKind.VEHICLE_Y, SlotKind.VEHICLE_THETA)
        joints = (vehicle.x, vehicle.y, vehicle.theta)
        for name, kind, joint in zip(base_names, kinds, joints, strict=True):
            unit = "deg" if kind == SlotKind.VEHICLE_THETA else "mm"
            slots.append(_Slot(name, unit, kind, ((joint, 1.0),)))
    torso = _torso(b)
    slots += torso
    for side, arm in arms.items():
        slots += [_joint_slot(b, j, SlotKind.ARM, side) for j in arm.joints]
    for i, name in enumerate(doc.get("passthrough", [])):
        b.joint(str(name), ("passthrough", i), "passthrough")
        slots.append(_joint_slot(b, str(name), SlotKind.PASSTHROUGH))
    ordered = _ordered(b, slots)
    virtual = tuple(
        VirtualSlot(i, s.name, s.unit, s.kind, s.drives, s.arm) for i, s in enumerate(ordered)
    )
    index = {s.name: s.index for s in virtual}
    axes = [*base_names, *(s.name for s in torso)]
    redundant = [
        RedundantAxis(i, n, virtual[index[n]].unit, slot=index[n]) for i, n in enumerate(axes)
    ]
    for side, arm in arms.items():
        if arm.has_swivel:
            redundant.append(RedundantAxis(len(redundant), f"{side}_elbow", "deg", arm=side))
    return RobotDescription(
        name=str(doc["name"]),
        source=path,
        urdf_path=urdf_path,
        added_base=added,
        joints=urdf.joints,
        frames=urdf.frames,
        slots=virtual,
        arms=arms,
        trunk_frame=trunk_frame,
        trunk_down=trunk_down,
        vehicle=vehicle,
        real_slots=_real_slots(b, slots, vehicle),
        redundant=tuple(redundant),
        home=_home(b, slots),
        collision=_collision(b, urdf_path, {j for s in slots for j, _ in s.drives}),
    )
