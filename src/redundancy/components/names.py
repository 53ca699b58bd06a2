"""The component types of the sample system (spec §2 and §5), by their registered type names.

One place for the names the system file, the registry, the port catalog and the sessions use
(``RedundancySolutionCore``, ``SmartPalController``, ``Simulator``, ``TrajectoryCalculation``,
``Planner``).
"""

from __future__ import annotations

from enum import StrEnum

from redundancy.model.ports.module import MODULE_NAME

__all__ = ["ComponentType"]


class ComponentType(StrEnum):
    """The components of the sample system (spec §2 and §5), by their component type names."""

    CORE = MODULE_NAME
    CONTROLLER = "SmartPalController"
    SIMULATOR = "Simulator"
    TRAJECTORY = "TrajectoryCalculation"
    PLANNER = "Planner"
