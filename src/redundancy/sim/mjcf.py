"""Build the MuJoCo model of a robot from its URDF (any robot with a robot file).

MuJoCo compiles URDF itself. Before parsing, the URDF is edited *in memory* (the file is never
changed, :func:`prepare_urdf`):

* every mesh file is resolved to an absolute path (``package://PKG/PATH`` through the installed
  data packages, :func:`redundancy.model.resolve_package_uri`; a relative path from the URDF's
  folder), since MuJoCo parses the XML from a string;
* meshes MuJoCo cannot read (it reads STL, OBJ and MSH; TIAGo++'s and Baxter's URDFs have
  Collada ``.dae`` files) are converted to triangles with the model layer's mesh reader
  (:func:`redundancy.model.meshes.load_mesh`: trimesh and pycollada, as the viewer draws them)
  and given to MuJoCo as vertices and faces (:attr:`PreparedUrdf.converted`); a file that
  cannot be read at all is left out if it is collision geometry (inert here) and, if visual,
  replaced by the link's readable collision geometry (:attr:`PreparedUrdf.replaced`,
  :attr:`PreparedUrdf.dropped`);
* inertias MuJoCo refuses (not positive definite, or violating the triangle inequality; some
  published URDFs have such) get the diagonal of the same trace, and a moving link without mass
  gets 1 g (MuJoCo refuses massless moving bodies); no other inertia is changed;
* a ``<mujoco><compiler .../></mujoco>`` element keeps the primitive visual geometry
  (``discardvisual="false"``) and the bodies joined by fixed joints separate
  (``fusestatic="false"``: hand and tool frames remain bodies whose frames can be queried).

The parsed :class:`mujoco.MjSpec` is then edited:

* the planar base the robot file adds (``base`` without ``joints``): slide x, slide y and hinge
  θ (about z) joints on the URDF's root body, named as the robot file's base axes, so the root
  sits at Trans(x, y, 0)·Rz(θ) in the world as in Pinocchio's model; a fixed base gets none and a
  URDF that models its base (SmartPal5) keeps its own;
* physics: the given timestep, gravity (0, 0, −9.81) m/s², the ``implicitfast`` integrator,
  contacts disabled — every robot geom has ``contype = conaffinity = 0``, so no self-collision
  and no floor contact can disturb the dynamic mode;
* the URDF's collision geometry is kept as non-colliding geoms in group 3 (hidden by default);
* scene: a checker floor plane at z = 0, a skybox, a directional light, a ``tracking`` camera
  on the body the base's θ joint carries (the root body for a fixed base; MuJoCo "track" mode:
  constant world-frame offset and orientation, so it follows the vehicle's translation without
  spinning with it) and, where the URDF has ``camera_link``, a ``head`` camera looking along its
  +x;
* one position servo per driven joint (the URDF joints behind the real model and the planar
  base joints) and per joint in no port (held at its home value: fingers, casters), tuned by
  :func:`servo_gains`.

Frames: MuJoCo's world is the odometry frame (x, y on the floor, z up, metres).
"""

from __future__ import annotations

import contextlib
import copy
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

import mujoco
import numpy as np
import numpy.typing as npt

from redundancy.model.meshes import MeshError, TriangleMesh, load_mesh, mesh_path
from redundancy.model.urdf_model import AddedBase
from redundancy.sim.joints import SimJoints

__all__ = [
    "HEAD_CAMERA",
    "MESH_FORMATS",
    "SERVO_SUFFIX",
    "TRACKING_CAMERA",
    "PreparedUrdf",
    "ServoParams",
    "build_model",
    "build_spec",
    "load_urdf_spec",
    "prepare_urdf",
    "servo_gains",
]

TRACKING_CAMERA: Final = "tracking"
"""Name of the camera that follows the vehicle."""
HEAD_CAMERA: Final = "head"
"""Name of the camera on ``camera_link`` (looks along the link's +x, image up = link +z)."""
SERVO_SUFFIX: Final = "_servo"
"""Actuator name = driven joint name + this suffix."""

MESH_FORMATS: Final = frozenset({".stl", ".obj", ".msh"})
"""Mesh file formats MuJoCo reads (by suffix, case-insensitive)."""
_MIN_MASS: Final = 1e-3  # kg: a moving link without mass gets this
_MIN_INERTIA: Final = 1e-8  # kg·m²: the smallest principal inertia of a repaired inertia
_COLLISION_GROUP: Final = 3
_TRACKING_OFFSET: Final = (2.1, -1.6, 1.45)  # m, from the tracked body's origin, world axes
_TRACKING_TARGET: Final = (0.0, 0.0, 0.7)  # m, from the tracked body's origin, world axes


@dataclass(frozen=True)
class ServoParams:
    """Stiff position servos of the dynamic mode.

    Each driven joint i gets ``kp_i = I_i ω²`` and ``kv_i = 2 ζ I_i ω`` with ω = 2π·bandwidth and
    I_i the diagonal of the joint-space inertia matrix at q = 0 (kg·m² for revolute joints, kg
    for the prismatic vehicle joints), so every joint has about the same closed-loop bandwidth.

    Attributes:
        bandwidth_hz: servo natural frequency [Hz]. Stability of the explicit position term
            needs 2π·bandwidth·timestep well below 1 (0.19 at the defaults).
        damping_ratio: ζ, 1.0 = critically damped (the velocity term is integrated implicitly).
        effort_limits: keep the URDF ``effort`` values as joint actuator-force limits. Off by
            default: the published efforts are placeholders (fact sheet §1) and would let the
            waist sag in deep bends.
    """

    bandwidth_hz: float = 30.0
    damping_ratio: float = 1.0
    effort_limits: bool = False

    def __post_init__(self) -> None:
        if not (self.bandwidth_hz > 0.0 and math.isfinite(self.bandwidth_hz)):
            raise ValueError(f"bandwidth_hz must be positive, got {self.bandwidth_hz}")
        if not (self.damping_ratio >= 0.0 and math.isfinite(self.damping_ratio)):
            raise ValueError(f"damping_ratio must be >= 0, got {self.damping_ratio}")


@dataclass(frozen=True)
class PreparedUrdf:
    """The URDF as MuJoCo is given it (:func:`prepare_urdf`).

    Attributes:
        xml: the edited URDF text.
        replaced: ``link: file`` of visual meshes that cannot be read, replaced by the link's
            collision geometry.
        dropped: ``link (visual|collision): file`` of meshes left out (unreadable, and no
            readable collision geometry to show instead).
        repaired: links whose inertia or mass was repaired (see the module documentation).
        converted: the files MuJoCo does not read (Collada) converted to triangles with
            :func:`redundancy.model.meshes.load_mesh` (trimesh, pycollada).
        meshes: those triangles by the file's path in :attr:`xml`.
    """

    xml: str
    replaced: tuple[str, ...] = ()
    dropped: tuple[str, ...] = ()
    repaired: tuple[str, ...] = ()
    converted: tuple[str, ...] = ()
    meshes: Mapping[str, TriangleMesh] = field(default_factory=dict, repr=False, compare=False)


def _readable(element: ET.Element, converted: Mapping[str, TriangleMesh] | None = None) -> bool:
    """The element has no mesh, a mesh MuJoCo reads, or one converted to triangles."""
    mesh = element.find("geometry/mesh")
    if mesh is None:
        return True
    file = mesh.get("filename", "")
    return Path(file).suffix.lower() in MESH_FORMATS or file in (converted or {})


def _inertia_ok(values: npt.NDArray[np.float64]) -> bool:
    eig = np.linalg.eigvalsh(values)
    a, b, c = np.sort(eig)
    return bool(a > 0.0 and a + b >= c * (1.0 - 1e-9))


def _repair_inertial(link: ET.Element, moving: bool) -> bool:
    """Fix an inertia MuJoCo refuses and a massless moving link; True when changed."""
    inertial = link.find("inertial")
    if inertial is None:
        if not moving:
            return False
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "mass", value=repr(_MIN_MASS))
        keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        values = (_MIN_INERTIA,) * 3 + (0.0,) * 3
        ET.SubElement(inertial, "inertia", {k: repr(v) for k, v in zip(keys, values, strict=True)})
        return True
    changed = False
    mass = inertial.find("mass")
    if mass is None:
        mass = ET.SubElement(inertial, "mass", value="0")
    if moving and not float(mass.get("value", "0")) >= _MIN_MASS:
        mass.set("value", repr(_MIN_MASS))
        changed = True
    inertia = inertial.find("inertia")
    if inertia is None:
        inertia = ET.SubElement(inertial, "inertia")
    get = {k: float(inertia.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    matrix = np.array(
        [
            [get["ixx"], get["ixy"], get["ixz"]],
            [get["ixy"], get["iyy"], get["iyz"]],
            [get["ixz"], get["iyz"], get["izz"]],
        ]
    )
    if not _inertia_ok(matrix):
        value = max(float(np.trace(matrix)) / 3.0, _MIN_INERTIA)
        for k in ("ixx", "iyy", "izz"):
            inertia.set(k, repr(value))
        for k in ("ixy", "ixz", "iyz"):
            inertia.set(k, "0")
        changed = True
    return changed


def prepare_urdf(urdf_path: str | Path, *, moving_root: bool = False) -> PreparedUrdf:
    """The URDF at ``urdf_path`` edited for MuJoCo (see the module documentation).

    Args:
        urdf_path: the robot's URDF.
        moving_root: the root link moves (planar base joints are added to it), so it needs a
            mass.
    """
    path = Path(urdf_path)
    root = ET.parse(path).getroot()
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF (root element <{root.tag}>)")
    folder = path.resolve().parent
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename")
        if filename:
            mesh.set("filename", str(mesh_path(filename, path)))
    replaced: list[str] = []
    dropped: list[str] = []
    repaired: list[str] = []
    converted: dict[str, TriangleMesh] = {}
    children = {
        c.get("link", "")
        for j in root.findall("joint")
        if j.get("type") not in ("fixed", None)
        for c in j.findall("child")
    }
    links = root.findall("link")
    for k, link in enumerate(links):
        name = link.get("name", "")
        for element in [*link.findall("visual"), *link.findall("collision")]:
            found = element.find("geometry/mesh")
            if found is None or _readable(element):
                continue
            filename = found.get("filename", "")
            with contextlib.suppress(MeshError):  # Collada …: triangles given to MuJoCo
                converted.setdefault(filename, load_mesh(Path(filename)))
        readable = [c for c in link.findall("collision") if _readable(c, converted)]
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                if _readable(element, converted):
                    continue
                found = element.find("geometry/mesh")
                file = Path(found.get("filename", "") if found is not None else "")
                link.remove(element)
                if kind == "visual" and readable:
                    for c in readable:
                        visual = ET.SubElement(link, "visual")
                        for part in c:
                            visual.append(copy.deepcopy(part))
                    readable = []  # shown once
                    replaced.append(f"{name}: {file.name}")
                else:
                    dropped.append(f"{name} ({kind}): {file.name}")
        # the links whose inertias are repaired: a moving one, or an invalid one anywhere
        if _repair_inertial(link, name in children or (moving_root and k == 0)):
            repaired.append(name)
    ext = root.find("mujoco")
    if ext is None:
        ext = ET.SubElement(root, "mujoco")
    compiler = ext.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(ext, "compiler")
    compiler.set("discardvisual", "false")
    compiler.set("fusestatic", "false")
    compiler.attrib.setdefault("meshdir", str(folder))
    return PreparedUrdf(
        ET.tostring(root, encoding="unicode"),
        tuple(replaced),
        tuple(dropped),
        tuple(repaired),
        tuple(Path(f).name for f in converted),
        converted,
    )


def load_urdf_spec(urdf_path: str | Path, *, moving_root: bool = False) -> mujoco.MjSpec:
    """Parse the URDF into an :class:`mujoco.MjSpec` (edited by :func:`prepare_urdf`).

    An existing ``<mujoco>`` extension element in the URDF is kept; its ``<compiler>`` gets
    ``discardvisual="false"``, ``fusestatic="false"`` and, if unset, ``meshdir`` = the URDF's
    folder.
    """
    prepared = prepare_urdf(urdf_path, moving_root=moving_root)
    spec = mujoco.MjSpec.from_string(prepared.xml)
    for mesh in spec.meshes:
        triangles = prepared.meshes.get(mesh.file)
        if triangles is not None:  # converted: the triangles instead of the file
            mesh.file = ""
            mesh.uservert = triangles.vertices.astype(np.float64).ravel().tolist()
            mesh.userface = triangles.faces.ravel().tolist()
    return spec


def _add_planar_base(spec: mujoco.MjSpec, base: AddedBase) -> mujoco.MjsBody:
    """Slide x, slide y, hinge θ joints on the URDF's root body (named ``base.names``); the
    root body."""
    root = spec.worldbody.first_body()
    if root is None:
        raise ValueError("the URDF has no link")
    for name, kind, axis in (
        (base.names[0], mujoco.mjtJoint.mjJNT_SLIDE, (1.0, 0.0, 0.0)),
        (base.names[1], mujoco.mjtJoint.mjJNT_SLIDE, (0.0, 1.0, 0.0)),
        (base.names[2], mujoco.mjtJoint.mjJNT_HINGE, (0.0, 0.0, 1.0)),
    ):
        joint = root.add_joint()
        joint.name = name
        joint.type = kind
        joint.axis = axis
        if kind == mujoco.mjtJoint.mjJNT_SLIDE:
            joint.range = (-base.range, base.range)
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        else:
            joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    return root


def _look_at_quat(eye: Sequence[float], target: Sequence[float]) -> npt.NDArray[np.float64]:
    """Quaternion (w, x, y, z) of a MuJoCo camera at ``eye`` looking at ``target``, world z up.

    A MuJoCo camera looks along its −z axis with image-up = +y.
    """
    forward = np.asarray(target, dtype=np.float64) - np.asarray(eye, dtype=np.float64)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rot = np.column_stack((right, up, -forward))
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.reshape(-1))
    return quat


def _add_scene(spec: mujoco.MjSpec, carrier: mujoco.MjsBody) -> None:
    """Floor, sky, light and the cameras; the tracking camera on ``carrier`` (the body the
    base's θ joint moves, or the root body)."""
    texture, builtin = mujoco.mjtTexture, mujoco.mjtBuiltin
    spec.add_texture(
        name="skybox", type=texture.mjTEXTURE_SKYBOX, builtin=builtin.mjBUILTIN_GRADIENT,
        rgb1=(0.55, 0.68, 0.85), rgb2=(0.95, 0.95, 0.97), width=256, height=256,
    )  # fmt: skip
    spec.add_texture(
        name="floor_checker", type=texture.mjTEXTURE_2D, builtin=builtin.mjBUILTIN_CHECKER,
        rgb1=(0.82, 0.82, 0.80), rgb2=(0.62, 0.64, 0.66), width=512, height=512,
    )  # fmt: skip

    floor_mat = spec.add_material()
    floor_mat.name = "floor"
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_checker"
    floor_mat.texrepeat = (1.0, 1.0)  # one checker square (half a texture) = 0.5 m
    floor_mat.texuniform = True

    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = (12.0, 12.0, 0.05)
    floor.material = "floor"
    floor.contype = 0
    floor.conaffinity = 0

    sun = spec.worldbody.add_light()
    sun.name = "sun"
    sun.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    sun.pos = (1.0, -1.0, 4.0)
    sun.dir = (-0.3, 0.3, -1.0)
    sun.diffuse = (0.75, 0.75, 0.75)
    sun.specular = (0.15, 0.15, 0.15)
    sun.castshadow = True
    spec.visual.headlight.ambient = (0.35, 0.35, 0.35)
    spec.visual.headlight.diffuse = (0.35, 0.35, 0.35)

    track = carrier.add_camera()
    track.name = TRACKING_CAMERA
    track.mode = mujoco.mjtCamLight.mjCAMLIGHT_TRACK
    track.pos = _TRACKING_OFFSET
    track.quat = _look_at_quat(_TRACKING_OFFSET, _TRACKING_TARGET)
    track.fovy = 45.0

    head_link = spec.body("camera_link")
    if head_link is not None:
        head = head_link.add_camera()
        head.name = HEAD_CAMERA
        head.pos = (0.026, 0.0, 0.0)
        head.quat = (0.5, 0.5, -0.5, -0.5)  # camera -z = link +x, camera +y = link +z
        head.fovy = 60.0


def build_spec(
    urdf_path: str | Path,
    joints: SimJoints,
    *,
    timestep: float = 0.001,
    servo: ServoParams | None = None,
    offscreen_size: tuple[int, int] = (1280, 960),
) -> mujoco.MjSpec:
    """Build the simulation spec (physics options, scene, servos with unit gains).

    Args:
        urdf_path: the robot's URDF.
        joints: the real model and base joints to servo, and the planar base to add
            (:func:`redundancy.sim.sim_joints`).
        timestep: physics timestep [s].
        servo: servo options (only ``effort_limits`` is used here; gains come from
            :func:`build_model`).
        offscreen_size: (width, height) [px] of MuJoCo's offscreen framebuffer, the largest
            image a renderer of this model can produce.
    """
    if not (timestep > 0.0 and math.isfinite(timestep)):
        raise ValueError(f"timestep must be positive, got {timestep}")
    servo = servo or ServoParams()
    spec = load_urdf_spec(urdf_path, moving_root=joints.added_base is not None)
    spec.modelname = spec.modelname or Path(urdf_path).stem
    carrier = spec.worldbody.first_body()
    if carrier is None:
        raise ValueError(f"{urdf_path}: the URDF has no link")
    if joints.added_base is not None:
        carrier = _add_planar_base(spec, joints.added_base)

    spec.option.timestep = timestep
    spec.option.gravity = (0.0, 0.0, -9.81)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    spec.visual.global_.offwidth = int(offscreen_size[0])
    spec.visual.global_.offheight = int(offscreen_size[1])

    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
        if geom.group == 0:  # URDF <collision>: keep, hidden and inert
            geom.group = _COLLISION_GROUP

    names = joints.driven
    by_name = {j.name: j for j in spec.joints}
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"{urdf_path}: joints missing from the URDF: {missing}")
    if joints.base is not None and joints.added_base is None:  # the URDF's own base joints
        carrier = by_name[joints.base[2]].parent
    held = [name for name, _ in joints.held if name in by_name]
    for name in (*names, *held):
        joint = by_name[name]
        if not servo.effort_limits:
            joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act = spec.add_actuator()
        act.name = name + SERVO_SUFFIX
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.target = name
        act.set_to_position(kp=1.0, kv=0.0)

    _add_scene(spec, carrier)
    return spec


def servo_gains(
    model: mujoco.MjModel, servo: ServoParams
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Per-actuator (kp, kv) for the servos of ``model`` (see :class:`ServoParams`).

    Units: kp in N·m/rad (N/m), kv in N·m·s/rad (N·s/m); computed at ``model.qpos0``.
    """
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    omega = 2.0 * math.pi * servo.bandwidth_hz
    dofs = model.jnt_dofadr[model.actuator_trnid[:, 0]]
    inertia = np.diag(mass)[dofs] + model.dof_armature[dofs]
    kp = inertia * omega**2
    kv = 2.0 * servo.damping_ratio * inertia * omega
    return kp.astype(np.float64), kv.astype(np.float64)


def build_model(
    urdf_path: str | Path,
    joints: SimJoints,
    *,
    timestep: float = 0.001,
    servo: ServoParams | None = None,
    offscreen_size: tuple[int, int] = (1280, 960),
) -> tuple[mujoco.MjSpec, mujoco.MjModel]:
    """Build and compile the simulation model with tuned servos.

    Returns the edited spec (``spec.to_xml()`` gives the full MJCF) and the compiled model.
    Arguments as in :func:`build_spec`.
    """
    servo = servo or ServoParams()
    spec = build_spec(
        urdf_path, joints, timestep=timestep, servo=servo, offscreen_size=offscreen_size
    )
    kp, kv = servo_gains(spec.compile(), servo)
    for act, kp_i, kv_i in zip(spec.actuators, kp, kv, strict=True):
        act.set_to_position(kp=float(kp_i), kv=float(kv_i))
    return spec, spec.compile()
