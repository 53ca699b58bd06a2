"""Self-collision geometry of a robot: convex shapes per link and the pairs to check.

The robot file's ``collision`` section (an extension of format 1, ``docs/robots.md``) gives

* ``shapes``: per link, a list of capsules, spheres and boxes, each in the **link frame**
  (metres): ``{capsule: {from: [x, y, z], to: [x, y, z], radius: r}}``,
  ``{sphere: {center: [x, y, z], radius: r}}``, ``{box: {size: [sx, sy, sz], xyz: [...],
  rpy: [...]}}`` (full edge lengths; ``xyz``/``rpy`` the box centre's pose, URDF convention);
* ``urdf: true`` (or a list of links): also the URDF's primitive ``<collision>`` elements (box,
  sphere, and cylinder as the capsule with the cylinder's axis and length — it contains the
  cylinder) of every link the section does not list (or of the links named); meshes are never
  read (``python -m redundancy.model.collision_fit`` fits shapes to them for a robot file);
* ``srdf``: a path (relative to the robot file) or ``package://`` URI of an SRDF whose
  ``disable_collisions`` pairs are not checked;
* ``disable``: more pairs of links that are not checked (they always touch or cannot meet).

The pairs checked are all pairs of shapes on two different links except: links carried by the
same moving joint (rigidly attached), *adjacent* links (one's moving joint is the nearest
moving joint with shapes on the other's chain to the root), and the disabled pairs.

:class:`CollisionGeometry` is what the kinematics layer (:mod:`redundancy.kinematics.collision`)
computes distances from, and what a viewer draws: ``shapes`` in link frames, ``pairs`` as
index pairs into ``shapes``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .rotations import rpy_matrix

__all__ = [
    "BOX",
    "CAPSULE",
    "CollisionGeometry",
    "CollisionShape",
    "rpy_matrix",
    "srdf_disabled_pairs",
    "urdf_collision_shapes",
]

CAPSULE = "capsule"  # a sphere is a capsule of zero length
BOX = "box"


@dataclass(frozen=True)
class CollisionShape:
    """One convex shape on ``link``: its pose ``local`` (4 × 4) in the link frame and its size.

    * ``kind == "capsule"``: the segment of half-length ``half_length`` along the local z axis
      through the local origin, swept by a sphere of ``radius`` (a sphere: half-length 0);
    * ``kind == "box"``: the box centred at the local origin with half-extents ``half_extents``
      along the local x, y, z axes.

    Metres. ``name`` is ``link`` with the shape's index on that link (``r_gripper_link#0``)."""

    name: str
    link: str
    kind: str
    local: np.ndarray
    radius: float = 0.0
    half_length: float = 0.0
    half_extents: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def bounding_radius(self) -> float:
        """The radius of a sphere about the local origin that contains the shape [m]."""
        if self.kind == CAPSULE:
            return self.half_length + self.radius
        hx, hy, hz = self.half_extents
        return math.sqrt(hx * hx + hy * hy + hz * hz)

    @staticmethod
    def capsule(
        link: str, index: int, a: np.ndarray, b: np.ndarray, radius: float
    ) -> CollisionShape:
        """The capsule of the segment a–b (link frame, m) and ``radius``."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        d = b - a
        length = float(np.linalg.norm(d))
        z = d / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
        # any right-handed frame with z along the segment
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        local = np.eye(4)
        local[:3, 0], local[:3, 1], local[:3, 2] = x, y, z
        local[:3, 3] = 0.5 * (a + b)
        return CollisionShape(f"{link}#{index}", link, CAPSULE, local, radius, 0.5 * length)

    @staticmethod
    def box(
        link: str, index: int, size: tuple[float, float, float], local: np.ndarray
    ) -> CollisionShape:
        """The box of edge lengths ``size`` (m) at pose ``local`` in the link frame."""
        half = (0.5 * size[0], 0.5 * size[1], 0.5 * size[2])
        return CollisionShape(
            f"{link}#{index}", link, BOX, np.asarray(local, float), half_extents=half
        )


@dataclass(frozen=True)
class CollisionGeometry:
    """The shapes of a robot and the pairs to check (indices into ``shapes``, a < b)."""

    shapes: tuple[CollisionShape, ...]
    pairs: tuple[tuple[int, int], ...]

    @property
    def links(self) -> tuple[str, ...]:
        """The links that carry shapes, in the order of their first shape."""
        return tuple(dict.fromkeys(s.link for s in self.shapes))

    def shapes_of(self, link: str) -> tuple[CollisionShape, ...]:
        """The shapes on ``link`` (in its frame)."""
        return tuple(s for s in self.shapes if s.link == link)

    def link_pairs(self) -> tuple[tuple[str, str], ...]:
        """The pairs checked, by link names (each once)."""
        out = dict.fromkeys((self.shapes[a].link, self.shapes[b].link) for a, b in self.pairs)
        return tuple(out)


def _pose(element: ET.Element | None) -> np.ndarray:
    local = np.eye(4)
    if element is None:
        return local
    xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    local[:3, :3] = rpy_matrix((rpy[0], rpy[1], rpy[2]))
    local[:3, 3] = xyz
    return local


def urdf_collision_shapes(urdf: Path, skip: set[str]) -> list[CollisionShape]:
    """The primitive ``<collision>`` shapes of the URDF at ``urdf`` (boxes, spheres, cylinders
    as capsules that contain them), for every link not in ``skip``; meshes are left out."""
    root = ET.parse(urdf).getroot()
    shapes: list[CollisionShape] = []
    for link in root.findall("link"):
        name = link.get("name", "")
        if name in skip:
            continue
        index = 0
        for collision in link.findall("collision"):
            geometry = collision.find("geometry")
            if geometry is None or not len(geometry):
                continue
            shape = geometry[0]
            local = _pose(collision.find("origin"))
            if shape.tag == "box":
                size = [float(v) for v in shape.get("size", "0 0 0").split()]
                shapes.append(CollisionShape.box(name, index, (size[0], size[1], size[2]), local))
            elif shape.tag == "sphere":
                c = local[:3, 3]
                shapes.append(
                    CollisionShape.capsule(name, index, c, c, float(shape.get("radius", "0")))
                )
            elif shape.tag == "cylinder":
                half = 0.5 * float(shape.get("length", "0"))
                a = local[:3, 3] - half * local[:3, 2]
                b = local[:3, 3] + half * local[:3, 2]
                shapes.append(
                    CollisionShape.capsule(name, index, a, b, float(shape.get("radius", "0")))
                )
            else:
                continue
            index += 1
    return shapes


def srdf_disabled_pairs(srdf: Path) -> list[tuple[str, str]]:
    """The ``disable_collisions`` link pairs of the SRDF at ``srdf``."""
    root = ET.parse(srdf).getroot()
    return [
        (str(e.get("link1")), str(e.get("link2")))
        for e in root.iter("disable_collisions")
        if e.get("link1") and e.get("link2")
    ]
