"""The components of the sample system (spec §5), registered for system files on import.

* ``RedundancySolutionCore`` — :mod:`.core_component`: the redundancy module (spec §2);
* ``SmartPalController`` — :mod:`.controller`: real ↔ virtual model, odometry;
* ``TrajectoryCalculation`` — :mod:`.trajectory`: quintic interpolation of the final targets;
* ``Planner`` — :mod:`.planner`: plays a scenario file (:mod:`.scenario`);
* ``Simulator`` — :mod:`.simulator`: the MuJoCo SmartPal5.

:mod:`.config_codec` carries the core's ``RedundancyConfig`` service over DDS (registered on
import). ``data/sample_system.yaml`` wires them as spec §5.3 does (``docs/sample-system.md``).
Importing this package imports :mod:`redundancy.sim` (through :mod:`.simulator`), which sets
``MUJOCO_GL=egl`` unless it is already set; none of the modules imported before it imports
``mujoco``.
"""

from redundancy.components import (
    config_codec,
    controller,
    core_component,
    planner,
    simulator,
    trajectory,
)

__all__ = ["config_codec", "controller", "core_component", "planner", "simulator", "trajectory"]
