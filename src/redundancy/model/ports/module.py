"""The data ports of the redundancy module itself (spec §2), built from a robot description.

The module's component is named :data:`MODULE_NAME` (``RedundancySolutionCore``). Its ports:

* ``q_cur_in`` / ``q_ref_out`` — the virtual model's joints (:func:`~.blocks.virtual_layout`);
* ``xyzR_in`` / ``xyzR_out`` — the hand poses in the original frame O
  (:func:`~.blocks.hand_poses_layout`);
* ``redun_ref_in`` / ``redun_cur_out`` — the redundant axes (:func:`~.blocks.redundant_layout`);
* ``status_out`` — ``converged`` [flag: 1.0 every controlled quantity within tolerance, else
  0.0] and ``condition`` [-: σmin/σmax of the Jacobian inverted in the cycle].

The other components of the sample system and their ports are
:mod:`redundancy.components.ports`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ..description import RobotDescription
from ..units import Unit
from .blocks import IN, OUT, hand_poses_layout, redundant_layout, virtual_layout
from .layout import PortLayout

__all__ = ["MODULE_NAME", "module_ports"]

MODULE_NAME = "RedundancySolutionCore"
"""The component name of the redundancy module (spec §2)."""

VIRTUAL_DOC = "virtual-model joints, slot order of the robot description"
HANDS_DOC = "control-point poses in the original frame O, rotation row-major"
REDUNDANT_DOC = "redundant axes; vehicle x, y, θ in the original frame O"


def module_ports(robot: RobotDescription) -> Mapping[str, PortLayout]:
    """The layouts of the redundancy module's data ports for ``robot``, by port name."""
    layouts = [
        virtual_layout(robot, "q_cur_in", IN, f"current {VIRTUAL_DOC}"),
        virtual_layout(robot, "q_ref_out", OUT, f"target {VIRTUAL_DOC}"),
        hand_poses_layout(robot, "xyzR_in", IN, f"target {HANDS_DOC}"),
        hand_poses_layout(robot, "xyzR_out", OUT, f"current {HANDS_DOC}"),
        redundant_layout(robot, "redun_ref_in", IN, f"target {REDUNDANT_DOC}"),
        redundant_layout(robot, "redun_cur_out", OUT, f"current {REDUNDANT_DOC}"),
        PortLayout.of(
            "status_out",
            OUT,
            [("converged", Unit.FLAG), ("condition", Unit.NONE)],
            doc="[0] 1.0 when every controlled quantity is within tolerance, else 0.0; "
            "[1] σmin/σmax of the Jacobian inverted in the cycle",
        ),
    ]
    return MappingProxyType({layout.port: layout for layout in layouts})
