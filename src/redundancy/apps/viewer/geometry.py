"""The robot's visual geometry from its URDF, and the poses of its links from joint values.

* :func:`read_visuals` parses every ``<visual>`` of the URDF: its link, its origin (``xyz``,
  ``rpy``), its primitive (box, cylinder, sphere) or mesh (the file, resolved by
  :func:`redundancy.model.meshes.mesh_path`, and its ``scale``) and its colour (a named
  ``<material>`` of the robot or an inline ``<color>``).
* :class:`RobotPoser` builds the *full* URDF with Pinocchio (``buildModelFromUrdf``: every
  joint, SmartPal5's ODV wheels and grippers included) and computes the world pose of every link
  that carries a visual with ``framesForwardKinematics``. Joint values come from the virtual
  model (``q`` in port units, the layout of ``q_cur_in``) and, when available, from the real
  model (the simulator's ``q_cur_out`` in rad: also wheels and grippers); joints in neither
  stay at the robot's ``home``. A base the robot file *adds* (x, y, θ between the odometry frame
  and the URDF root: TIAGo++, PR2, TIAGo Pro) places the whole model.

World frame: the odometry frame in which the base coordinates of ``q_cur_in`` are measured (the
URDF's root ``odom`` for SmartPal5; the root at x = y = θ = 0 for an added base). Units: m, rad.
"""

from __future__ import annotations

import logging
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from redundancy.arrays import FloatArray
from redundancy.model import RobotDescription
from redundancy.model.meshes import MeshError, mesh_path
from redundancy.model.rotations import rpy_matrix

__all__ = [
    "RobotPoser",
    "Visual",
    "matrix_to_wxyz",
    "planar_transform",
    "read_visuals",
    "rpy_matrix",
    "wxyz_to_matrix",
]

logger = logging.getLogger("redundancy.viewer")

DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)
"""Colour of a visual without a material."""


@dataclass(frozen=True)
class Visual:
    """One URDF visual: a primitive or a mesh attached to ``link`` at ``origin`` (4×4, in the link
    frame).

    ``size``: box (x, y, z) [m]; cylinder (radius, length) [m], axis along z; sphere (radius,);
    mesh: the scale (x, y, z) of the file's vertices. ``mesh``: the mesh file (meshes only).
    ``rgba``: colour, components in [0, 1]."""

    link: str
    index: int
    kind: Literal["box", "cylinder", "sphere", "mesh"]
    size: tuple[float, ...]
    origin: FloatArray
    rgba: tuple[float, float, float, float]
    mesh: Path | None = None

    @property
    def rgb255(self) -> tuple[int, int, int]:
        r, g, b, _ = self.rgba
        return (round(255 * r), round(255 * g), round(255 * b))


def matrix_to_wxyz(R: npt.ArrayLike) -> FloatArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method), w ≥ 0."""
    m = np.asarray(R, dtype=np.float64)[:3, :3]
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = np.array(
            [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(max(1e-300, 1.0 + m[0, 0] - m[1, 1] - m[2, 2]))
        q = np.array(
            [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        )
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(max(1e-300, 1.0 + m[1, 1] - m[0, 0] - m[2, 2]))
        q = np.array(
            [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        )
    else:
        s = 2.0 * math.sqrt(max(1e-300, 1.0 + m[2, 2] - m[0, 0] - m[1, 1]))
        q = np.array(
            [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
        )
    if q[0] < 0.0:
        q = -q
    norm = float(np.linalg.norm(q))
    return q / norm if norm > 0.0 else np.array([1.0, 0.0, 0.0, 0.0])


def wxyz_to_matrix(wxyz: npt.ArrayLike) -> FloatArray:
    """Rotation matrix of a quaternion (w, x, y, z); normalised first."""
    q = np.asarray(wxyz, dtype=np.float64)
    norm = float(np.linalg.norm(q))
    w, x, y, z = q / norm if norm > 0.0 else (1.0, 0.0, 0.0, 0.0)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def planar_transform(x: float, y: float, theta: float) -> FloatArray:
    """4×4 transform of a planar pose (x, y [m], θ [rad] about z)."""
    c, s = math.cos(theta), math.sin(theta)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[0, 3], T[1, 3] = x, y
    return T


def _floats(text: str | None, n: int, default: tuple[float, ...]) -> tuple[float, ...]:
    if text is None:
        return default
    values = tuple(float(v) for v in text.split())
    if len(values) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return values


def _rgba(element: ET.Element | None) -> tuple[float, float, float, float] | None:
    if element is None:
        return None
    color = element.find("color")
    if color is None or "rgba" not in color.attrib:
        return None
    r, g, b, a = _floats(color.attrib["rgba"], 4, DEFAULT_RGBA)
    return (r, g, b, a)


def read_visuals(urdf: str | Path) -> list[Visual]:
    """Every box, cylinder, sphere and mesh ``<visual>`` of the URDF at ``urdf``, in file order.

    A mesh whose file is missing (and any other geometry) is skipped with a logged warning."""
    root = ET.parse(urdf).getroot()
    materials: dict[str, tuple[float, float, float, float]] = {}
    for named in root.findall("material"):
        rgba = _rgba(named)
        if rgba is not None:
            materials[named.attrib.get("name", "")] = rgba
    visuals: list[Visual] = []
    for link in root.iter("link"):
        name = link.attrib["name"]
        for index, visual in enumerate(link.findall("visual")):
            origin_el = visual.find("origin")
            xyz = _floats(None if origin_el is None else origin_el.get("xyz"), 3, (0.0, 0.0, 0.0))
            rpy = _floats(None if origin_el is None else origin_el.get("rpy"), 3, (0.0, 0.0, 0.0))
            origin = np.eye(4)
            origin[:3, :3] = rpy_matrix(rpy)
            origin[:3, 3] = xyz
            material = visual.find("material")
            rgba = _rgba(material)
            if rgba is None and material is not None:
                rgba = materials.get(material.attrib.get("name", ""))
            rgba = rgba if rgba is not None else DEFAULT_RGBA
            geometry = visual.find("geometry")
            shape = None if geometry is None or len(geometry) == 0 else geometry[0]
            if shape is None:
                continue
            if shape.tag == "box":
                size = _floats(shape.get("size"), 3, (0.1, 0.1, 0.1))
                visuals.append(Visual(name, index, "box", size, origin, rgba))
            elif shape.tag == "cylinder":
                size = (float(shape.get("radius", "0.05")), float(shape.get("length", "0.1")))
                visuals.append(Visual(name, index, "cylinder", size, origin, rgba))
            elif shape.tag == "sphere":
                size = (float(shape.get("radius", "0.05")),)
                visuals.append(Visual(name, index, "sphere", size, origin, rgba))
            elif shape.tag == "mesh" and shape.get("filename"):
                try:
                    path = mesh_path(shape.attrib["filename"], urdf)
                except MeshError as error:
                    logger.warning("viewer: link %s: %s (not drawn)", name, error)
                    continue
                scale = _floats(shape.get("scale"), 3, (1.0, 1.0, 1.0))
                visuals.append(Visual(name, index, "mesh", scale, origin, rgba, path))
            else:
                logger.warning("viewer: link %s: <%s> visual not drawn", name, shape.tag)
    return visuals


class RobotPoser:
    """World poses of the URDF links from virtual-model and real-model joint values.

    ``links``: the links that carry a visual (the nodes the scene updates)."""

    def __init__(self, robot: RobotDescription, visuals: list[Visual] | None = None) -> None:
        self.robot = robot
        self.visuals = visuals if visuals is not None else read_visuals(robot.urdf_path)
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path))
        self.data = self.model.createData()
        self._q: FloatArray = np.array(robot.home_configuration(self.model), dtype=np.float64)
        self._joint_q: dict[str, tuple[int, int]] = {}
        for jid in range(1, self.model.njoints):
            joint = self.model.joints[jid]
            self._joint_q[str(self.model.names[jid])] = (int(joint.idx_q), int(joint.nq))
        self.links: tuple[str, ...] = tuple(dict.fromkeys(v.link for v in self.visuals))
        self._frame_ids: list[int] = []
        for link in self.links:
            if not self.model.existFrame(link):
                raise ValueError(f"URDF link {link!r} is not a frame of the Pinocchio model")
            self._frame_ids.append(int(self.model.getFrameId(link)))
        # virtual slot → (joint, coefficient) pairs; real slot → joints
        self._virtual = [
            (slot.index, joint, coef)
            for slot in robot.slots
            for joint, coef in slot.drives
            if joint in self._joint_q
        ]
        self._real = [
            (slot.index, joint)
            for slot in robot.real_slots
            for joint in slot.joints
            if joint in self._joint_q
        ]
        self._to_si = robot.to_si
        self._added_base = (
            tuple(robot.index(n) for n in robot.base_names) if robot.added_base else None
        )
        self._base = np.eye(4)

    def _set(self, joint: str, value: float) -> None:
        idx, nq = self._joint_q[joint]
        if nq == 1:
            self._q[idx] = value
        else:  # continuous joint: (cos, sin)
            self._q[idx], self._q[idx + 1] = math.cos(value), math.sin(value)

    def configuration(
        self, q_virtual: npt.ArrayLike | None, q_real: npt.ArrayLike | None = None
    ) -> FloatArray:
        """The Pinocchio configuration: the real model's joints first (rad), then the virtual
        model's (port units) on top, so the arms, waist and vehicle are the virtual model's."""
        if q_real is not None:
            real = np.asarray(q_real, dtype=np.float64)
            for slot, joint in self._real:
                if slot < len(real) and math.isfinite(real[slot]):
                    self._set(joint, float(real[slot]))
        if q_virtual is not None:
            virtual = np.asarray(q_virtual, dtype=np.float64) * self._to_si
            for slot, joint, coef in self._virtual:
                if math.isfinite(virtual[slot]):
                    self._set(joint, coef * float(virtual[slot]))
            if self._added_base is not None:
                x, y, theta = (float(virtual[k]) for k in self._added_base)
                if math.isfinite(x + y + theta):
                    self._base = planar_transform(x, y, theta)
        return self._q.copy()

    def link_poses(
        self, q_virtual: npt.ArrayLike | None, q_real: npt.ArrayLike | None = None
    ) -> FloatArray:
        """4×4 world poses of :attr:`links`, shape ``(len(links), 4, 4)``."""
        return self._poses(self._frame_ids, q_virtual, q_real)

    def frame_poses(
        self,
        frames: tuple[str, ...],
        q_virtual: npt.ArrayLike | None,
        q_real: npt.ArrayLike | None = None,
    ) -> FloatArray:
        """4×4 world poses of any URDF links or frames, shape ``(len(frames), 4, 4)``."""
        for frame in frames:
            if not self.model.existFrame(frame):
                raise ValueError(f"{frame!r} is no frame of the URDF")
        return self._poses([int(self.model.getFrameId(f)) for f in frames], q_virtual, q_real)

    def _poses(
        self, ids: list[int], q_virtual: npt.ArrayLike | None, q_real: npt.ArrayLike | None
    ) -> FloatArray:
        q = self.configuration(q_virtual, q_real)
        pin.framesForwardKinematics(self.model, self.data, q)
        base = self._base
        return np.stack([base @ self.data.oMf[f].homogeneous for f in ids])
