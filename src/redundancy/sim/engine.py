"""MuJoCo simulation engine of a robot's real model (no component framework).

Two modes, chosen at construction:

``"high_gain"`` (default)
    As OpenHRP's high-gain mode: every :meth:`Simulator.step` *imposes* the reference — joint
    positions ``qpos = q_ref`` and velocities ``qvel = dq_ref`` are written and only
    ``mj_forward`` runs (kinematics, no integration), so ``q_cur()`` equals ``q_ref`` exactly
    (after clamping to the joint ranges).

``"dynamic"``
    Rigid-body dynamics with gravity, integrated with ``dt / timestep`` MuJoCo steps per call.
    Every driven joint has a stiff position servo (:class:`~redundancy.sim.mjcf.ServoParams`)
    with velocity feed-forward (``ctrl = q_ref + kv/kp · dq_ref``, so the servo force is
    ``kp (q_ref − q) + kv (dq_ref − dq)``) and a model-based feed-forward applied as
    generalised force at every physics step: ``M(q) ddq_ref + c(q, dq) + g(q)``.

In both modes the reference handed to :meth:`Simulator.step` is the state wanted at the *end*
of the step (time ``time + dt``). Within a dynamic step the reference is extrapolated backwards
along its own velocity and acceleration to each physics sub-step.

The planar base x → y → θ (the odometry ground truth; the URDF's own joints, or the ones the
MuJoCo model adds, :mod:`redundancy.sim.mjcf`) is one of two kinds (:class:`SimJoints`):

* with a drive (SmartPal5), the base is not part of the real-model vector: the simulator
  component sets it from the controller's wheel odometry with :meth:`Simulator.set_vehicle_pose`,
  while the wheels, which are in the real vector, rotate as commanded (their floor contact is
  not simulated);
* without one (TIAGo++, PR2, TIAGo Pro), its x, y, θ are real slots, driven like any joint.

A fixed base has no base joints.

Units: rad, rad/s, rad/s² for joints; m, m/s and rad, rad/s for the vehicle pose in the odometry
frame (MuJoCo's world frame: x, y on the floor, z up); s for time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Final, Literal

import mujoco
import numpy as np
import numpy.typing as npt

from redundancy.arrays import FloatArray
from redundancy.model import RobotDescription, load_robot
from redundancy.sim.joints import SimJoints, sim_joints
from redundancy.sim.mjcf import SERVO_SUFFIX, ServoParams, build_model

__all__ = ["DEFAULT_URDF", "Mode", "Simulator"]

Mode = Literal["high_gain", "dynamic"]
ArrayLike = Sequence[float] | npt.NDArray[np.floating]

DEFAULT_URDF: Final[Path] = load_robot().urdf_path
"""The URDF of the default robot (SmartPal5)."""


def _vector(values: ArrayLike | None, n: int, what: str) -> FloatArray:
    if values is None:
        return np.zeros(n)
    out = np.asarray(values, dtype=np.float64).reshape(-1)
    if out.shape != (n,):
        raise ValueError(f"{what}: expected {n} values, got {out.size}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{what}: non-finite value")
    return out


class Simulator:
    """MuJoCo simulation of a robot's real model, driven by real-model joint references.

    Attributes:
        mode: ``"high_gain"`` or ``"dynamic"``.
        timestep: MuJoCo physics timestep [s].
        spec: the edited :class:`mujoco.MjSpec` (``spec.to_xml()`` is the MJCF).
        model: the compiled :class:`mujoco.MjModel` (read-only use).
        data: the :class:`mujoco.MjData` state (read-only use; call :meth:`sync` first).
        limit_clamps: number of :meth:`step` calls whose reference had to be clamped into the
            joint ranges.
    """

    def __init__(
        self,
        robot: RobotDescription | None = None,
        timestep: float = 0.001,
        mode: Mode = "high_gain",
        *,
        servo: ServoParams | None = None,
        offscreen_size: tuple[int, int] = (1280, 960),
    ) -> None:
        """Build the model from the URDF of ``robot``.

        Args:
            robot: the robot description (default: the default robot, SmartPal5); its URDF and
                its real model (``real_slots``, the vehicle's joints).
            timestep: physics timestep [s]; every ``dt`` given to :meth:`step` must be a whole
                multiple of it.
            mode: ``"high_gain"`` (imposed joints) or ``"dynamic"`` (servoed dynamics).
            servo: servo gains of the dynamic mode (default :class:`ServoParams`).
            offscreen_size: largest (width, height) [px] a renderer of this model may use.
        """
        if mode not in ("high_gain", "dynamic"):
            raise ValueError(f"mode must be 'high_gain' or 'dynamic', got {mode!r}")
        self.mode: Mode = mode
        self.timestep = float(timestep)
        self.servo = servo or ServoParams()
        robot = robot if robot is not None else load_robot()
        self.joints: SimJoints = sim_joints(robot)
        n_real = self.joints.n_real
        self.spec, self.model = build_model(
            robot.urdf_path,
            self.joints,
            timestep=self.timestep,
            servo=self.servo,
            offscreen_size=offscreen_size,
        )
        self.data = mujoco.MjData(self.model)
        self.limit_clamps = 0

        model = self.model
        names = self.joints.driven
        jids = np.array([model.joint(n).id for n in names])
        self._qadr = model.jnt_qposadr[jids].astype(np.intp)
        self._vadr = model.jnt_dofadr[jids].astype(np.intp)
        self._act = np.array([model.actuator(n + SERVO_SUFFIX).id for n in names], dtype=np.intp)
        in_model = {model.joint(i).name for i in range(model.njnt)}
        held = [(n, v) for n, v in self.joints.held if n in in_model]
        self._held_qadr = np.array(
            [model.jnt_qposadr[model.joint(n).id] for n, _ in held], dtype=np.intp
        )
        self._held_act = np.array(
            [model.actuator(n + SERVO_SUFFIX).id for n, _ in held], dtype=np.intp
        )
        self._held_q = np.array([v for _, v in held], dtype=np.float64)
        # real index of every driven URDF joint (the gripper appears twice), then the vehicle
        base = self.joints.base
        self._base_qadr = (
            model.jnt_qposadr[[model.joint(n).id for n in base]].astype(np.intp)
            if base is not None
            else np.zeros(0, dtype=np.intp)
        )
        real_of = [i for i, rj in enumerate(self.joints.real) for _ in rj.urdf_joints]
        self._n_robot = len(real_of)
        self._robot_qadr = self._qadr[: self._n_robot]  # the robot's driven joints in qpos
        self._vehicle_qadr = self._qadr[self._n_robot :]  # the vehicle's x, y, θ in qpos
        self._vehicle_vadr = self._vadr[self._n_robot :]  # and in qvel
        self._real_of = np.array(real_of, dtype=np.intp)
        self._real_count = np.bincount(self._real_of, minlength=n_real).astype(np.float64)
        limited = model.jnt_limited[jids].astype(bool)
        self._lower = np.where(limited, model.jnt_range[jids, 0], -np.inf)
        self._upper = np.where(limited, model.jnt_range[jids, 1], np.inf)
        first = np.array([real_of.index(i) for i in range(n_real)], dtype=np.intp)
        self._real_lower = self._lower[first]
        self._real_upper = self._upper[first]
        kp = model.actuator_gainprm[self._act, 0]
        kv = -model.actuator_biasprm[self._act, 2]
        self._kv_over_kp = kv / kp
        self._qacc_ref = np.zeros(model.nv)
        self._qfrc_ff = np.zeros(model.nv)
        n_vehicle = len(self.joints.vehicle)  # 3, or 0: no base, or the base in the real model
        self._vehicle = np.zeros(n_vehicle)
        self._vehicle_vel = np.zeros(n_vehicle)
        self._vehicle_acc = np.zeros(n_vehicle)
        self._dirty = True
        self.reset()

    # ------------------------------------------------------------------ properties
    @property
    def joint_names(self) -> tuple[str, ...]:
        """Real-model joint names, in port order (the description's ``real_slots``)."""
        return tuple(rj.name for rj in self.joints.real)

    @property
    def n_real(self) -> int:
        """Number of real-model joint values."""
        return self.joints.n_real

    @property
    def time(self) -> float:
        """Simulated time [s] since the last :meth:`reset`."""
        return float(self.data.time)

    @property
    def joint_limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) position limits of the real joints [rad, m]; ±inf where unlimited."""
        return self._real_lower.copy(), self._real_upper.copy()

    # ------------------------------------------------------------------ state
    def reset(
        self,
        q: ArrayLike | None = None,
        vehicle_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Reset time to 0 and teleport to a state at rest (both modes).

        Args:
            q: the real-model joint values [rad, m] (default: all zero, the URDF's zero pose).
            vehicle_pose: (x [m], y [m], θ [rad]) in the odometry frame, for a base with a drive
                (ignored otherwise: a base without a drive is in ``q``).
        """
        q_real = self._clamped(_vector(q, self.n_real, "q"))
        pose = _vector(vehicle_pose, 3, "vehicle_pose")
        mujoco.mj_resetData(self.model, self.data)
        self._vehicle[:] = pose[: len(self._vehicle)]
        self._vehicle_vel[:] = 0.0
        self._vehicle_acc[:] = 0.0
        self.data.qpos[self._qadr[: self._n_robot]] = q_real[self._real_of]
        self.data.qpos[self._qadr[self._n_robot :]] = self._vehicle
        self.data.qpos[self._held_qadr] = self._held_q
        self.data.ctrl[self._act] = self.data.qpos[self._qadr]
        self.data.ctrl[self._held_act] = self._held_q
        self.limit_clamps = 0
        mujoco.mj_forward(self.model, self.data)
        self._dirty = False

    def set_vehicle_pose(
        self,
        x: float,
        y: float,
        theta: float,
        *,
        velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
        acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Set the vehicle pose in the odometry frame (from the controller's wheel odometry).

        Args:
            x, y: position of ``base_link`` [m]; theta: heading about +z [rad].
            velocity: (ẋ [m/s], ẏ [m/s], θ̇ [rad/s]) in the odometry frame.
            acceleration: (ẍ [m/s²], ÿ [m/s²], θ̈ [rad/s²]), used as feed-forward in dynamic mode.

        High-gain mode: imposed at once (and kept by later steps). Dynamic mode: the servo target
        for the end of the next :meth:`step` (use :meth:`reset` to teleport).
        """
        if not len(self._vehicle):
            raise RuntimeError("this robot's base is not set by pose (no drive, or fixed)")
        state = (x, y, theta, *velocity, *acceleration)
        try:  # the common case, without an array: 9 finite numbers
            good = len(state) == 9 and all(math.isfinite(v) for v in state)
        except TypeError:
            good = False
        if not good:
            raise ValueError("vehicle pose, velocity and acceleration must be 3 finite values each")
        self._vehicle[:] = state[0:3]
        self._vehicle_vel[:] = state[3:6]
        self._vehicle_acc[:] = state[6:9]
        if self.mode == "high_gain":
            self.data.qpos[self._vehicle_qadr] = self._vehicle
            self.data.qvel[self._vehicle_vadr] = self._vehicle_vel
            self._dirty = True

    def vehicle_pose(self) -> tuple[float, float, float]:
        """Current vehicle (x [m], y [m], θ [rad]) in the odometry frame (simulated state);
        (0, 0, 0) for a fixed base."""
        if not len(self._base_qadr):
            return 0.0, 0.0, 0.0
        x, y, theta = self.data.qpos[self._base_qadr]
        return float(x), float(y), float(theta)

    def q_cur(self) -> FloatArray:
        """The current real-model joint values [rad, m] (a slot of several joints: their
        mean, e.g. SmartPal5's gripper)."""
        q = self.data.qpos[self._robot_qadr]
        return np.bincount(self._real_of, weights=q, minlength=self.n_real) / self._real_count

    def dq_cur(self) -> FloatArray:
        """The current real-model joint velocities [rad/s]."""
        dq = self.data.qvel[self._vadr[: self._n_robot]]
        return np.bincount(self._real_of, weights=dq, minlength=self.n_real) / self._real_count

    def sync(self) -> None:
        """Bring derived quantities (body poses, cameras) up to date with the state."""
        if self._dirty:
            mujoco.mj_forward(self.model, self.data)
            self._dirty = False

    def body_pose(self, name: str) -> tuple[FloatArray, FloatArray]:
        """World (odometry-frame) pose of a body's frame: position [m], 3×3 rotation matrix."""
        self.sync()
        body = self.data.body(name)
        return body.xpos.copy(), body.xmat.reshape(3, 3).copy()

    # ------------------------------------------------------------------ stepping
    def _clamped(self, q_real: FloatArray) -> FloatArray:
        """Clamp the real values into the joint ranges (of the first URDF joint of each)."""
        return np.clip(q_real, self._real_lower, self._real_upper)

    def _substeps(self, dt: float) -> int:
        n = round(dt / self.timestep)
        if n < 1 or not math.isclose(n * self.timestep, dt, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"dt={dt} s is not a positive multiple of timestep={self.timestep} s")
        return n

    def step(
        self,
        q_ref: ArrayLike,
        dq_ref: ArrayLike | None,
        ddq_ref: ArrayLike | None,
        dt: float,
    ) -> None:
        """Advance by ``dt`` [s] towards the real-model reference for time ``time + dt``.

        Args:
            q_ref: the real joint positions [rad, m] (port ``q_ref_in``); clamped into the
                joint ranges.
            dq_ref: the joint velocities [rad/s] (``dq_ref_in``); None = zeros.
            ddq_ref: the joint accelerations [rad/s²] (``ddq_ref_in``); None = zeros.
            dt: step length [s], a whole multiple of ``timestep``.
        """
        n = self._substeps(dt)
        q = _vector(q_ref, self.n_real, "q_ref")
        q_in = self._clamped(q)
        if not np.array_equal(q_in, q):
            self.limit_clamps += 1
        dq = _vector(dq_ref, self.n_real, "dq_ref")
        ddq = _vector(ddq_ref, self.n_real, "ddq_ref")
        r = self._real_of
        q_all = np.concatenate((q_in[r], self._vehicle))
        dq_all = np.concatenate((dq[r], self._vehicle_vel))
        ddq_all = np.concatenate((ddq[r], self._vehicle_acc))
        if self.mode == "high_gain":
            self._impose(q_all, dq_all, n * self.timestep)
        else:
            self._integrate(q_all, dq_all, ddq_all, n)

    def _impose(self, q_all: FloatArray, dq_all: FloatArray, dt: float) -> None:
        d = self.data
        d.qpos[self._qadr] = q_all
        d.qvel[self._vadr] = dq_all
        d.ctrl[self._act] = q_all
        d.time += dt
        mujoco.mj_forward(self.model, d)
        self._dirty = False

    def _integrate(
        self, q_all: FloatArray, dq_all: FloatArray, ddq_all: FloatArray, n: int
    ) -> None:
        m, d = self.model, self.data
        for k in range(n):
            tau = (k - n) * self.timestep  # < 0: sub-step start relative to the step end
            q_k = np.clip(
                q_all + dq_all * tau + 0.5 * ddq_all * tau * tau, self._lower, self._upper
            )
            dq_k = dq_all + ddq_all * tau
            d.ctrl[self._act] = q_k + self._kv_over_kp * dq_k
            mujoco.mj_step1(m, d)
            self._qacc_ref[self._vadr] = ddq_all
            mujoco.mj_mulM(m, d, self._qfrc_ff, self._qacc_ref)
            d.qfrc_applied[:] = self._qfrc_ff + d.qfrc_bias
            mujoco.mj_step2(m, d)
        if not np.all(np.isfinite(d.qpos)):
            raise FloatingPointError(f"dynamic simulation diverged at t = {d.time:.6f} s")
        self._dirty = True
