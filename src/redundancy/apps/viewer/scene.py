"""The 3-D scene: the robot, the original frame O, targets and control points, the S–E–W
triangles with the elbow angles.

Scene tree (viser node names; world = the odometry frame, z up, metres):

* ``/floor`` — a grid on the floor;
* ``/robot/<link>`` — one node per URDF link that has a visual, posed every frame from the
  forward kinematics of the full URDF (:class:`~.geometry.RobotPoser`);
  ``/robot/<link>/visual<i>`` — its boxes, cylinders, spheres and meshes, at their URDF
  origins, in their URDF colours;
* ``/O`` — the original frame O (axes, label "O"). Everything the ports give in O hangs below
  it, in O coordinates: ``/O/target/<arm>`` — the control-point target (``xyzR_in``, orange
  origin), ``/O/current/<arm>`` — the current control point (``xyzR_out``, blue origin);
* ``/sew/<arm>`` — the shoulder–elbow–wrist triangle of each arm (from
  :class:`~redundancy.kinematics.Kinematics` at ``q_cur``) with spheres at S, E, W and the
  elbow (swivel) angle ψ as a label at E;
* ``/collision/<i>`` — the robot's self-collision shapes (``robot.collision``: boxes and
  capsules, translucent violet), posed by the core's collision kinematics at ``q_cur``; hidden
  until the panel's "Collision shapes" box is ticked (:meth:`RobotScene.show_collision`);
* ``/closest`` — the closest pair of shapes: a magenta segment between their surfaces, labelled
  with the two links and the distance [mm] (the same distances as the core's
  ``out.min_distance_mm`` / ``out.closest_pair``).
"""

from __future__ import annotations

import logging
import math

import numpy as np
import numpy.typing as npt
import viser

from redundancy.components.names import ComponentType
from redundancy.components.ports import port_catalog
from redundancy.kinematics import Kinematics
from redundancy.kinematics.collision import CollisionKinematics
from redundancy.model import RobotDescription
from redundancy.model.meshes import MeshError, load_mesh
from redundancy.model.ports import PortLayout, poses_from_port

from .geometry import RobotPoser, matrix_to_wxyz, planar_transform
from .session import Snapshot

__all__ = ["ARM_COLORS", "RobotScene", "capsule_mesh"]

logger = logging.getLogger("redundancy.viewer")

ARM_COLORS: dict[str, tuple[int, int, int]] = {"right": (220, 60, 60), "left": (40, 150, 60)}
"""Colour of each arm's triangle and labels."""
COLLISION_COLOR = (150, 90, 220)
"""Colour of the self-collision shapes."""
CLOSEST_COLOR = (230, 0, 200)
"""Colour of the closest pair's segment."""
COLLISION_OPACITY = 0.35
COLLISION_INFLUENCE_M = 0.10
"""Only the distances the scene draws need exact values (the closest pair is always exact)."""
TARGET_COLOR = (255, 140, 0)
CURRENT_COLOR = (30, 120, 255)


class RobotScene:
    """Draws a :class:`~.session.Snapshot` (see the module documentation)."""

    def __init__(self, server: viser.ViserServer, robot: RobotDescription) -> None:
        self.server = server
        self.robot = robot
        self.poser = RobotPoser(robot)
        self.kinematics = Kinematics(robot)
        self.layout: PortLayout = port_catalog(robot).layout(ComponentType.CORE, "xyzR_out")
        self.arms: tuple[str, ...] = self.layout.pose_names
        scene = server.scene
        scene.set_up_direction("+z")
        scene.add_grid(
            "/floor", width=6.0, height=6.0, cell_size=0.25, section_size=1.0, plane="xy"
        )
        self.root = scene.add_frame("/robot", show_axes=False)
        self.links: dict[str, viser.FrameHandle] = {}
        for link in self.poser.links:
            self.links[link] = scene.add_frame(f"/robot/{link}", show_axes=False)
        for v in self.poser.visuals:
            name = f"/robot/{v.link}/visual{v.index}"
            wxyz, position = matrix_to_wxyz(v.origin), v.origin[:3, 3]
            opacity = None if v.rgba[3] >= 1.0 else float(v.rgba[3])
            if v.kind == "box":
                sx, sy, sz = v.size
                scene.add_box(
                    name, color=v.rgb255, dimensions=(sx, sy, sz), opacity=opacity,
                    wxyz=wxyz, position=position,
                )  # fmt: skip
            elif v.kind == "cylinder":
                scene.add_cylinder(
                    name, radius=v.size[0], height=v.size[1], color=v.rgb255, opacity=opacity,
                    wxyz=wxyz, position=position,
                )  # fmt: skip
            elif v.kind == "sphere":
                scene.add_icosphere(
                    name, radius=v.size[0], color=v.rgb255, opacity=opacity, subdivisions=2,
                    wxyz=wxyz, position=position,
                )  # fmt: skip
            elif v.mesh is not None:
                try:
                    mesh = load_mesh(v.mesh, (v.size[0], v.size[1], v.size[2]))
                except MeshError as error:
                    logger.warning("viewer: link %s: %s (not drawn)", v.link, error)
                    continue
                scene.add_mesh_simple(
                    name, vertices=mesh.vertices, faces=mesh.faces, color=v.rgb255,
                    opacity=opacity, wxyz=wxyz, position=position,
                )  # fmt: skip
        self.frame_O = scene.add_frame("/O", axes_length=0.5, axes_radius=0.01)
        scene.add_label("/O/label", "O", position=(0.0, 0.0, 0.04))
        self.targets: dict[str, viser.FrameHandle] = {}
        self.currents: dict[str, viser.FrameHandle] = {}
        self.triangles: dict[str, viser.LineSegmentsHandle] = {}
        self.points: dict[str, list[viser.IcosphereHandle]] = {}
        self.elbow_labels: dict[str, viser.LabelHandle] = {}
        for arm in self.arms:
            short = arm[0].upper()
            self.targets[arm] = scene.add_frame(
                f"/O/target/{arm}", axes_length=0.1, axes_radius=0.005,
                origin_radius=0.014, origin_color=TARGET_COLOR, visible=False,
            )  # fmt: skip
            scene.add_label(f"/O/target/{arm}/label", f"{short} target", position=(0, 0, 0.03))
            self.currents[arm] = scene.add_frame(
                f"/O/current/{arm}", axes_length=0.07, axes_radius=0.0035,
                origin_radius=0.01, origin_color=CURRENT_COLOR, visible=False,
            )  # fmt: skip
            color = ARM_COLORS.get(arm, (200, 200, 0))
            self.triangles[arm] = scene.add_line_segments(
                f"/sew/{arm}", points=np.zeros((3, 2, 3)), colors=color, thickness=0.006,
                visible=False,
            )  # fmt: skip
            self.points[arm] = [
                scene.add_icosphere(
                    f"/sew/{arm}_{p}", radius=0.018, color=color, subdivisions=1, visible=False
                )
                for p in "SEW"
            ]
            self.elbow_labels[arm] = scene.add_label(
                f"/sew/{arm}_elbow", f"ψ{short}", visible=False, anchor="bottom-left"
            )
        self._build_collision(scene)
        self._last_q: tuple[float, ...] | None = None

    def _build_collision(self, scene: viser.SceneApi) -> None:
        geometry = self.robot.collision
        self.collision: CollisionKinematics | None = None
        self.closest: tuple[str, str, float] | None = None
        """The closest pair's links and distance [mm] at the last ``q_cur`` (None: no pairs)."""
        self.collision_root = scene.add_frame("/collision", show_axes=False, visible=False)
        self.collision_frames: list[viser.FrameHandle] = []
        self.closest_segment = scene.add_line_segments(
            "/closest", points=np.zeros((1, 2, 3)), colors=CLOSEST_COLOR, thickness=5.0,
            visible=False,
        )  # fmt: skip
        self.closest_label = scene.add_label("/closest_label", "", visible=False)
        if not geometry.pairs:
            return
        self.collision = CollisionKinematics(self.robot, self.kinematics.pin, COLLISION_INFLUENCE_M)
        for s, shape in enumerate(geometry.shapes):
            name = f"/collision/{s}"
            self.collision_frames.append(scene.add_frame(name, show_axes=False))
            if shape.kind == "box":
                hx, hy, hz = shape.half_extents
                scene.add_box(
                    f"{name}/shape", dimensions=(2 * hx, 2 * hy, 2 * hz), color=COLLISION_COLOR,
                    opacity=COLLISION_OPACITY,
                )  # fmt: skip
            elif shape.half_length <= 0.0:
                scene.add_icosphere(
                    f"{name}/shape", radius=shape.radius, color=COLLISION_COLOR,
                    opacity=COLLISION_OPACITY, subdivisions=2,
                )  # fmt: skip
            else:
                vertices, faces = capsule_mesh(shape.half_length, shape.radius)
                scene.add_mesh_simple(
                    f"{name}/shape", vertices=vertices, faces=faces, color=COLLISION_COLOR,
                    opacity=COLLISION_OPACITY,
                )  # fmt: skip

    def show_collision(self, visible: bool) -> None:
        """Show or hide the self-collision shapes (the closest pair stays drawn)."""
        self.collision_root.visible = bool(visible)

    # ------------------------------------------------------------------ drawing
    def update(self, snap: Snapshot) -> None:
        """Move everything to the values of ``snap`` (cheap when nothing changed)."""
        x, y, theta = snap.frame_O
        T_O = planar_transform(x, y, theta)
        self.frame_O.position = T_O[:3, 3]
        self.frame_O.wxyz = matrix_to_wxyz(T_O)
        self._robot(snap)
        for values, frames in ((snap.xyzR_in, self.targets), (snap.xyzR_out, self.currents)):
            if values is None:
                continue
            poses = poses_from_port(self.layout, values)
            for arm, T in zip(self.arms, poses, strict=True):
                frame = frames[arm]
                frame.position = T[:3, 3]
                frame.wxyz = matrix_to_wxyz(T)
                frame.visible = True

    def _robot(self, snap: Snapshot) -> None:
        if snap.q_cur is None:
            return
        key = tuple(snap.q_cur.tolist()) + (
            () if snap.q_real is None else tuple(snap.q_real.tolist())
        )
        if key == self._last_q:
            return
        self._last_q = key
        poses = self.poser.link_poses(snap.q_cur, snap.q_real)
        for link, T in zip(self.poser.links, poses, strict=True):
            handle = self.links[link]
            handle.position = T[:3, 3]
            handle.wxyz = matrix_to_wxyz(T)
        kin = self.kinematics
        kin.update(snap.q_cur * self.robot.to_si)
        for a, arm in enumerate(kin.arm_names):
            if arm not in self.triangles:
                continue
            S, E, W = (np.array(p) for p in kin.points[a])
            self.triangles[arm].points = np.array([[S, E], [E, W], [W, S]])
            self.triangles[arm].visible = True
            for sphere, point in zip(self.points[arm], (S, E, W), strict=True):
                sphere.position = point
                sphere.visible = True
            label = self.elbow_labels[arm]
            psi = math.degrees(float(kin.swivel[a]))
            defined = bool(kin.swivel_defined[a])
            label.text = f"ψ{arm[0].upper()} {psi:+.1f}°" + ("" if defined else " (undefined)")
            label.position = E + np.array([0.0, 0.0, 0.03])
            label.visible = True
        self._collision()

    def _collision(self) -> None:
        """Pose the collision shapes and draw the closest pair at the kinematics' configuration."""
        col = self.collision
        if col is None:
            return
        col.update_pinocchio(self.kinematics.data)
        for frame, T in zip(self.collision_frames, col.world, strict=True):
            frame.position = T[:3, 3]
            frame.wxyz = matrix_to_wxyz(T)
        k = col.closest
        if k < 0:
            return
        a, b = (int(i) for i in col.pairs[k])
        shapes = self.robot.collision.shapes
        n = col.normal[k]
        pa = col.witness_a[k] + shapes[a].radius * n  # from the cores to the surfaces
        pb = col.witness_b[k] - shapes[b].radius * n
        distance_mm = 1e3 * float(col.distance[k])
        link_a, link_b = col.link_pairs[k]
        self.closest = (link_a, link_b, distance_mm)
        self.closest_segment.points = np.array([[pa, pb]])
        self.closest_segment.visible = True
        self.closest_label.text = f"{link_a} ↔ {link_b} {distance_mm:.0f} mm"
        self.closest_label.position = 0.5 * (pa + pb) + np.array([0.0, 0.0, 0.03])
        self.closest_label.visible = True


def capsule_mesh(
    half_length: float, radius: float, segments: int = 16
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int32]]:
    """Triangles of a capsule along z, centred at the origin: a cylinder of half-length
    ``half_length`` [m] with hemispheres of ``radius`` [m] (vertices, faces)."""
    import trimesh

    mesh = trimesh.creation.capsule(
        height=2.0 * half_length, radius=radius, count=[segments, segments]
    )
    return (
        np.asarray(mesh.vertices, dtype=np.float32),
        np.asarray(mesh.faces, dtype=np.int32),
    )
