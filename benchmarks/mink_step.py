"""Issue 3 reference: mink with the DAQP QP solver on a MuJoCo model of the same URDF.

Model: MuJoCo compiles ``smartpal5.urdf`` itself; before parsing, the joints the core does not
move (wheels, grippers, neck) are made fixed — the same reduction as the core's Pinocchio model
— and ``<mujoco><compiler fusestatic="false"/></mujoco>`` keeps the hand links as bodies (the
file on disk is not changed). nq = nv = 19: vehicle x, y (slides), θ (hinge), the two waist
pitch joints, 14 arm joints. The waist coupling (upper = (c_u/c_l)·lower, SmartPal5: −4·lower) is
a MuJoCo joint equality, enforced as a hard constraint (``EqualityConstraintTask`` in
``constraints``).

Tasks mirror :mod:`benchmarks.pink_step`: ``FrameTask`` on the ``r_hand_link`` / ``l_hand_link``
bodies (costs 1 /m, 1 /rad), held hands in ``constraints``, and in DUAL mode 2 a
``PostureTask`` with cost 1 on vehicle x, y, θ and the two waist joints (0 elsewhere) towards
the ``redun_ref_in`` targets; no elbow-angle task (mink has none). Limits:
``ConfigurationLimit`` and ``VelocityLimit`` with the URDF's velocity limits. Tikhonov damping
1e-6.

Timed step: ``set_target`` of the hand (and posture) tasks with precomputed ``mink.SE3``
targets, ``solve_ik`` and ``integrate_inplace`` (MuJoCo kinematics of the next configuration).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from redundancy.model import RobotDescription

from .scenarios import PERIOD, Motion, waist_drives

__all__ = ["DAMPING", "MinkLoop", "build_mujoco_model", "build_mujoco_spec"]

DAMPING = 1e-6


def build_mujoco_model(robot: RobotDescription) -> Any:
    """The reduced MuJoCo model of ``robot``'s URDF with the waist coupling as an equality."""
    return build_mujoco_spec(robot).compile()


def build_mujoco_spec(robot: RobotDescription) -> Any:
    """The ``MjSpec`` of :func:`build_mujoco_model` (not compiled: geoms can be added)."""
    import mujoco

    driven = {joint for slot in robot.slots if slot.kind.is_active for joint, _ in slot.drives}
    root = ET.parse(robot.urdf_path).getroot()
    for joint in root.iter("joint"):
        if joint.get("type") != "fixed" and joint.get("name") not in driven:
            joint.set("type", "fixed")
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", {"fusestatic": "false", "discardvisual": "true"})
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    (lower, c_l), (upper, c_u) = waist_drives(robot)
    eq = spec.add_equality()
    eq.type = mujoco.mjtEq.mjEQ_JOINT
    eq.name = "waist_coupling"
    eq.name1, eq.name2 = upper, lower  # upper − upper0 = a1·(lower − lower0)
    data = np.zeros(len(eq.data))
    data[1] = c_u / c_l
    eq.data = data
    return spec


class MinkLoop:
    """mink chasing a scenario's targets; :meth:`step` runs one differential-IK step."""

    name = "mink"

    def __init__(self, motion: Motion) -> None:
        import mink
        import mujoco

        self._solve_ik = mink.solve_ik
        sc = motion.scenario
        self.motion = motion
        r = motion.robot
        model = build_mujoco_model(r)
        self.model = model
        # the start configuration, joint by joint from the virtual model
        q0 = np.zeros(model.nq)
        for slot_index in r.active:
            slot = r.slots[slot_index]
            for joint, coef in slot.drives:
                q0[model.joint(joint).qposadr[0]] = coef * motion.q0_si[slot_index]
        self.configuration = mink.Configuration(model, q0)
        hands = [arm.hand for arm in r.arms.values()]
        self._frames = hands
        self.tasks: list[Any] = []
        self.constraints: list[Any] = [mink.EqualityConstraintTask(model, cost=1.0)]
        self._moving: list[tuple[int, Any]] = []
        for a in sc.moving_arms:
            task = mink.FrameTask(hands[a], "body", position_cost=1.0, orientation_cost=1.0)
            self.tasks.append(task)
            self._moving.append((a, task))
        for a in sc.held_arms:
            held = mink.FrameTask(hands[a], "body", position_cost=1.0, orientation_cost=1.0)
            held.set_target(mink.SE3.from_matrix(motion.start_poses[a]))
            self.constraints.append(held)
        self._posture: Any = None
        if sc.redundant_targets:
            cost = np.zeros(model.nv)
            v = r.vehicle
            (lower, c_l), (upper, c_u) = waist_drives(r)
            names = (v.x, v.y, v.theta, lower, upper)
            cost[[model.joint(j).dofadr[0] for j in names]] = 1.0
            self._posture_dofs = [model.joint(j).qposadr[0] for j in (v.x, v.y, v.theta)]
            self._waist_dofs = [model.joint(j).qposadr[0] for j in (lower, upper)]
            self._waist_coef = np.array([c_l, c_u])
            self._posture = mink.PostureTask(model, cost=cost)
            self._posture_rows = [r.redundant_index(n) for n in ("vehicle_x", "vehicle_y")]
            self._theta_row = r.redundant_index("vehicle_theta")
            self._ry_row = r.redundant_index("waist_ry")
            self._posture_q = q0.copy()
            self.tasks.append(self._posture)
        velocities = {}
        for slot_index in r.active:
            slot = r.slots[slot_index]
            for joint, _ in slot.drives:
                velocities[joint] = float(r.joints[joint].velocity)
        velocities[r.vehicle.x] = velocities[r.vehicle.y] = r.vehicle.max_speed
        velocities[r.vehicle.theta] = r.vehicle.max_yaw_rate
        self.limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocities)]
        self._targets = [
            [mink.SE3.from_matrix(T) for T in per_cycle] for per_cycle in motion.hand_targets
        ]
        self._redun = motion.redundant_targets
        self._body = [model.body(h).id for h in hands]
        self._mujoco = mujoco
        self.k = 0
        self.errors_mm: list[float] = []

    def step(self) -> None:
        i = self.k % self.motion.cycles
        targets = self._targets[i]
        for a, task in self._moving:
            task.set_target(targets[a])
        if self._posture is not None:
            q = self._posture_q
            redun = self._redun[i]
            q[self._posture_dofs[0]] = redun[self._posture_rows[0]]
            q[self._posture_dofs[1]] = redun[self._posture_rows[1]]
            q[self._posture_dofs[2]] = redun[self._theta_row]
            q[self._waist_dofs] = self._waist_coef * redun[self._ry_row]
            self._posture.set_target(q)
        v = self._solve_ik(
            self.configuration,
            self.tasks,
            PERIOD,
            "daqp",
            damping=DAMPING,
            limits=self.limits,
            constraints=self.constraints,
        )
        self.configuration.integrate_inplace(v, PERIOD)
        self.k += 1

    def record(self) -> None:
        """Position error of the pose reached by this step against the targets it aimed at."""
        i = (self.k - 1) % self.motion.cycles
        sc = self.motion.scenario
        data = self.configuration.data
        err = 0.0
        for a in sc.moving_arms + sc.held_arms:
            p = data.xpos[self._body[a]]
            target = self.motion.hand_targets[i, a, :3, 3]
            err = max(err, 1e3 * float(np.linalg.norm(p - target)))
        self.errors_mm.append(err)
