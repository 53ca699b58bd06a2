"""``PortLayout``: the names, order and units of the values of one data port.

A layout is built once (see :mod:`redundancy.model.ports.blocks`) and precomputes what the
control cycle needs: the scale vectors port units → SI and back, and the index arrays of the
poses (position + row-major rotation) it contains. Nothing outside the model layer indexes a
port by number: it asks ``layout.index("waist_ry")``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from redundancy.arrays import FloatArray, IndexArray

from ..units import Unit

__all__ = ["Direction", "PortLayout", "PoseBlock"]


_LENGTH_UNITS = (Unit.MM, Unit.M)


class Direction(StrEnum):
    """Whether a port is a data in-port or out-port of its component."""

    IN = "in"
    OUT = "out"


@dataclass(frozen=True)
class PoseBlock:
    """A pose carried by a port: three consecutive position fields x, y, z (a length unit) from
    ``position`` and nine consecutive rotation-matrix fields from ``rotation``, stored row-major
    ``R00, R01, R02, R10, …, R22`` (dimensionless). ``name`` is the pose's name ("right",
    "left"; "" for the single pose of a final target)."""

    name: str
    position: int
    rotation: int

    @property
    def label(self) -> str:
        """How reasons and docs name the rotation: ``right_R`` or ``R``."""
        return f"{self.name}_R" if self.name else "R"


@dataclass(frozen=True)
class PortLayout:
    """The values of one port, in order: ``fields[i]`` has unit ``units[i]``.

    ``port`` is the port's name on its component (``q_cur_in``), ``poses`` the poses among the
    fields, ``doc`` what the port carries (frames, meaning). Build with :meth:`of`. Equality and
    hashing use the declared fields only.

    ``bounds`` are the plausible ranges ``(lower, upper)`` of the fields in port units (see
    :mod:`.plausible`; empty: unbounded); a value outside is bad input.

    Precomputed (read-only numpy arrays): ``lower``/``upper`` (the bounds), ``scale_to_si``
    (``si = values * scale_to_si``), ``scale_from_si``, ``position_index`` (shape
    ``(len(poses), 3)``) and ``rotation_index`` (shape ``(len(poses), 9)``, row-major).
    """

    port: str
    direction: Direction
    fields: tuple[str, ...]
    units: tuple[Unit, ...]
    poses: tuple[PoseBlock, ...] = ()
    doc: str = ""
    bounds: tuple[tuple[float, float], ...] = field(default=(), compare=False)
    scale_to_si: FloatArray = field(init=False, repr=False, compare=False)
    scale_from_si: FloatArray = field(init=False, repr=False, compare=False)
    position_index: IndexArray = field(init=False, repr=False, compare=False)
    rotation_index: IndexArray = field(init=False, repr=False, compare=False)
    lower: FloatArray = field(init=False, repr=False, compare=False)
    upper: FloatArray = field(init=False, repr=False, compare=False)
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    @classmethod
    def of(
        cls,
        port: str,
        direction: Direction | str,
        fields: Iterable[tuple[str, Unit | str]],
        *,
        poses: Sequence[PoseBlock] = (),
        doc: str = "",
        bounds: Sequence[tuple[float, float]] = (),
    ) -> PortLayout:
        """A layout from ``(field name, unit)`` pairs; units may be spelled as strings;
        ``bounds`` the plausible range of each field in port units (empty: unbounded)."""
        pairs = list(fields)
        return cls(
            port=port,
            direction=Direction(direction),
            fields=tuple(name for name, _ in pairs),
            units=tuple(Unit(unit) for _, unit in pairs),
            poses=tuple(poses),
            doc=doc,
            bounds=tuple((float(lo), float(hi)) for lo, hi in bounds),
        )

    def __post_init__(self) -> None:
        n = len(self.fields)
        if len(self.units) != n:
            raise ValueError(f"{self.port}: {n} fields but {len(self.units)} units")
        index = {name: i for i, name in enumerate(self.fields)}
        if len(index) != n:
            duplicated = sorted({f for f in self.fields if self.fields.count(f) > 1})
            raise ValueError(f"{self.port}: duplicated field names {duplicated}")
        for pose in self.poses:
            self._check_pose(pose)
        if self.bounds and len(self.bounds) != n:
            raise ValueError(f"{self.port}: {n} fields but {len(self.bounds)} bounds")
        if any(not lo <= hi for lo, hi in self.bounds):
            raise ValueError(f"{self.port}: a plausible range with lower > upper")
        pairs = self.bounds or ((-np.inf, np.inf),) * n
        lower = np.array([lo for lo, _ in pairs], dtype=np.float64).reshape(n)
        upper = np.array([hi for _, hi in pairs], dtype=np.float64).reshape(n)
        to_si = np.array([u.to_si for u in self.units], dtype=np.float64)
        from_si = np.array([u.from_si for u in self.units], dtype=np.float64)
        positions = np.array(
            [range(p.position, p.position + 3) for p in self.poses], dtype=np.intp
        ).reshape(len(self.poses), 3)
        rotations = np.array(
            [range(p.rotation, p.rotation + 9) for p in self.poses], dtype=np.intp
        ).reshape(len(self.poses), 9)
        for array in (to_si, from_si, positions, rotations, lower, upper):
            array.setflags(write=False)
        object.__setattr__(self, "scale_to_si", to_si)
        object.__setattr__(self, "scale_from_si", from_si)
        object.__setattr__(self, "position_index", positions)
        object.__setattr__(self, "rotation_index", rotations)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        object.__setattr__(self, "_index", index)

    def _check_pose(self, pose: PoseBlock) -> None:
        n = len(self.fields)
        if not (0 <= pose.position <= n - 3 and 0 <= pose.rotation <= n - 9):
            raise ValueError(f"{self.port}: pose {pose.name!r} lies outside the {n} fields")
        position_units = self.units[pose.position : pose.position + 3]
        rotation_units = self.units[pose.rotation : pose.rotation + 9]
        if any(u not in _LENGTH_UNITS for u in position_units):
            raise ValueError(f"{self.port}: pose {pose.name!r} position is not a length")
        if any(u != Unit.NONE for u in rotation_units):
            raise ValueError(f"{self.port}: pose {pose.name!r} rotation is not dimensionless")

    # ------------------------------------------------------------------------ queries
    def __len__(self) -> int:
        return len(self.fields)

    def index(self, name: str) -> int:
        """Position of the field ``name`` (KeyError naming the port and its fields otherwise)."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(
                f"port {self.port} has no field {name!r}; fields: {self.fields}"
            ) from None

    def indices(self, names: Iterable[str]) -> IndexArray:
        """Positions of several fields, in the order given, as an index array for numpy (build
        it once, outside the control cycle)."""
        return np.array([self.index(name) for name in names], dtype=np.intp)

    def unit(self, name: str) -> Unit:
        """Port unit of the field ``name``."""
        return self.units[self.index(name)]

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def pose(self, name: str) -> PoseBlock:
        """The pose called ``name`` ("right", "left", or "" for a single pose)."""
        for pose in self.poses:
            if pose.name == name:
                return pose
        raise KeyError(f"port {self.port} has no pose {name!r}; poses: {self.pose_names}")

    @property
    def pose_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.poses)

    def matches(self, other: PortLayout) -> bool:
        """True when ``other`` carries the same fields, units and poses (a connection between
        the two ports is meaningful); the port names and directions may differ."""
        return (self.fields, self.units, self.poses) == (other.fields, other.units, other.poses)

    def renamed(self, port: str, direction: Direction | str, doc: str | None = None) -> PortLayout:
        """The same fields on another port."""
        return dataclasses.replace(
            self, port=port, direction=Direction(direction), doc=self.doc if doc is None else doc
        )

    def describe(self) -> str:
        """A one-line-per-field table of the layout (for docs and error messages)."""
        rows = [f"{self.port} ({self.direction}, {len(self)} values): {self.doc}".rstrip(": ")]
        rows += [f"  [{i}] {name} [{unit}]" for i, (name, unit) in enumerate(self.items())]
        return "\n".join(rows)

    def items(self) -> tuple[tuple[str, Unit], ...]:
        """``(field, unit)`` pairs in port order."""
        return tuple(zip(self.fields, self.units, strict=True))
