"""The layouts of every data port of the sample system (spec §2 and §5), by component.

:func:`port_catalog` builds them from a robot description, so another dual-arm mobile
manipulator gets its own layouts from its own description (the building blocks are
:mod:`redundancy.model.ports.blocks`):

* the redundancy module's own ports (:func:`redundancy.model.ports.module.module_ports`);
* the controller: real-model ``q_cur_in`` (current), ``q_ref_out``, ``dq_ref_out``,
  ``ddq_ref_out`` (targets), the virtual ``q_arm_ref_in`` (from the core's ``q_ref_out``) and
  ``q_cur_out``;
* the simulator: real-model ``q_ref_in``, ``dq_ref_in``, ``ddq_ref_in``, ``q_cur_out``;
* the trajectory module and the planner: current hand poses and redundant axes, the final
  targets (a hand pose and ``time`` [s]; the vehicle, each elbow and the waist with ``time``)
  and the synchronisation trigger;
* ``plan_flag_out`` / ``flag_arm_in`` (the synchronisation trigger, defined here): one value,
  ``time`` [s], the trajectory module's clock (seconds since it was activated, on the execution
  context's clock) at the cycle it was written; the planner derives its scenario time from it.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType

from redundancy.model import RobotDescription, load_robot
from redundancy.model.ports import PortLayout, Unit
from redundancy.model.ports.blocks import (
    IN,
    OUT,
    TIME_BOUNDS,
    final_axes_layout,
    final_pose_layout,
    hand_poses_layout,
    real_layout,
    redundant_groups,
    redundant_layout,
    virtual_layout,
)
from redundancy.model.ports.module import HANDS_DOC, REDUNDANT_DOC, VIRTUAL_DOC, module_ports

from .names import ComponentType

__all__ = ["PortCatalog", "build_port_catalog", "port_catalog"]


@dataclass(frozen=True)
class PortCatalog:
    """Every port layout of one robot's sample system, looked up by (component, port)."""

    robot: str
    components: Mapping[str, Mapping[str, PortLayout]]

    def layout(self, component: str, port: str) -> PortLayout:
        """The layout of ``port`` on ``component`` (KeyError listing what exists otherwise)."""
        ports = self.ports(component)
        try:
            return ports[port]
        except KeyError:
            raise KeyError(
                f"{component} has no data port {port!r}; ports: {sorted(ports)}"
            ) from None

    def __getitem__(self, key: tuple[str, str]) -> PortLayout:
        return self.layout(*key)

    def ports(self, component: str) -> Mapping[str, PortLayout]:
        """The data ports of ``component``, by name."""
        try:
            return self.components[component]
        except KeyError:
            known = sorted(self.components)
            raise KeyError(f"no component {component!r}; components: {known}") from None

    def __iter__(self) -> Iterator[tuple[str, PortLayout]]:
        """``(component, layout)`` for every port."""
        for component, ports in self.components.items():
            for layout in ports.values():
                yield component, layout

    def __len__(self) -> int:
        return sum(len(ports) for ports in self.components.values())


def build_port_catalog(robot: RobotDescription) -> PortCatalog:
    """The layouts of every port of spec §2 and §5 for ``robot``."""
    real_doc = "real-model joints, real-slot order of the robot description"
    final_hand = "final control-point target in O (rotation row-major) and interpolation time"
    final_odv = "vehicle final target in O, time"
    groups = redundant_groups(robot)
    missing = {"right_elbow", "left_elbow"} - set(groups)
    if missing:
        raise ValueError(f"{robot.name}: the sample system needs redundant axes {sorted(missing)}")
    right, left = groups["right_elbow"], groups["left_elbow"]
    controller = [
        real_layout(robot, "q_cur_in", IN, 0, f"current {real_doc}"),
        virtual_layout(robot, "q_arm_ref_in", IN, f"target {VIRTUAL_DOC} (from q_ref_out)"),
        real_layout(robot, "q_ref_out", OUT, 0, f"target {real_doc}"),
        real_layout(robot, "dq_ref_out", OUT, 1, f"target velocities, {real_doc}"),
        real_layout(robot, "ddq_ref_out", OUT, 2, f"target accelerations, {real_doc}"),
        virtual_layout(robot, "q_cur_out", OUT, f"current {VIRTUAL_DOC}"),
    ]
    simulator = [
        real_layout(robot, "q_ref_in", IN, 0, f"target {real_doc} (imposed in high-gain mode)"),
        real_layout(robot, "dq_ref_in", IN, 1, f"target velocities, {real_doc}"),
        real_layout(robot, "ddq_ref_in", IN, 2, f"target accelerations, {real_doc}"),
        real_layout(robot, "q_cur_out", OUT, 0, f"current {real_doc} of the simulated robot"),
    ]
    trigger = "the trajectory module's clock [s] at the cycle (synchronisation trigger)"
    flag = [("time", Unit.S)]
    trajectory = [
        hand_poses_layout(robot, "xyzR_cur_in", IN, f"current {HANDS_DOC}"),
        redundant_layout(robot, "redun_cur_in", IN, f"current {REDUNDANT_DOC}"),
        final_pose_layout(robot, "xyzR_R_final_in", IN, f"right arm: {final_hand}"),
        final_pose_layout(robot, "xyzR_L_final_in", IN, f"left arm: {final_hand}"),
        final_axes_layout(robot, groups["vehicle"], "odv_final_in", IN, final_odv),
        final_axes_layout(robot, right, "relbow_final_in", IN, "right elbow final target, time"),
        final_axes_layout(robot, left, "lelbow_final_in", IN, "left elbow final target, time"),
        final_axes_layout(robot, groups["waist"], "waist_final_in", IN, "waist final target, time"),
        hand_poses_layout(robot, "xyzR_ref_out", OUT, f"target {HANDS_DOC}"),
        redundant_layout(robot, "redun_ref_out", OUT, f"target {REDUNDANT_DOC}"),
        PortLayout.of("plan_flag_out", OUT, flag, doc=trigger, bounds=[TIME_BOUNDS]),
    ]
    planner = [
        PortLayout.of("flag_arm_in", IN, flag, doc=trigger, bounds=[TIME_BOUNDS]),
        final_pose_layout(robot, "plan_rarm_out", OUT, f"right arm: {final_hand}"),
        final_pose_layout(robot, "plan_larm_out", OUT, f"left arm: {final_hand}"),
        final_axes_layout(robot, groups["vehicle"], "plan_odv_out", OUT, final_odv),
        final_axes_layout(robot, right, "plan_relbow_out", OUT, "right elbow final target, time"),
        final_axes_layout(robot, left, "plan_lelbow_out", OUT, "left elbow final target, time"),
        final_axes_layout(
            robot, groups["waist"], "plan_waist_out", OUT, "waist final target, time"
        ),
    ]
    table = {
        ComponentType.CONTROLLER: controller,
        ComponentType.SIMULATOR: simulator,
        ComponentType.TRAJECTORY: trajectory,
        ComponentType.PLANNER: planner,
    }
    components: dict[str, Mapping[str, PortLayout]] = {str(ComponentType.CORE): module_ports(robot)}
    for name, layouts in table.items():
        components[str(name)] = MappingProxyType({layout.port: layout for layout in layouts})
    return PortCatalog(robot=robot.name, components=MappingProxyType(components))


@cache
def _default_catalog() -> PortCatalog:
    return build_port_catalog(load_robot())


def port_catalog(robot: RobotDescription | None = None) -> PortCatalog:
    """The port catalog of ``robot``; without one, of the bundled SmartPal5 (built once)."""
    return _default_catalog() if robot is None else build_port_catalog(robot)
