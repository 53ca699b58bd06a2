"""MuJoCo simulation engine of the real SmartPal5 (a pure library, no component framework).

* :mod:`redundancy.sim.joints` — the real model it drives, from the robot description
  (:func:`sim_joints`).
* :mod:`redundancy.sim.mjcf` — the MuJoCo model built from the URDF (scene, cameras, servos).
* :mod:`redundancy.sim.engine` — :class:`Simulator`, high-gain and dynamic modes.
* :mod:`redundancy.sim.render` — offscreen rendering and MP4 writing (import it explicitly;
  only it needs OpenGL, and only when a renderer is created).

``MUJOCO_GL`` defaults to ``egl`` here (offscreen rendering without a display; Mesa's software
renderer needs no GPU). It is read when ``mujoco`` is first imported, so import this package
before anything else imports ``mujoco``, or set the variable yourself.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from redundancy.sim.engine import DEFAULT_URDF, Mode, Simulator
from redundancy.sim.joints import RealJoint, SimJoints, sim_joints
from redundancy.sim.mjcf import ServoParams, build_model

__all__ = [
    "DEFAULT_URDF",
    "Mode",
    "RealJoint",
    "ServoParams",
    "SimJoints",
    "Simulator",
    "build_model",
    "sim_joints",
]
