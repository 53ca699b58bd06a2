"""TimedDoubleSeq, port layouts and the port catalog (spec §2, §5; issue 2 "Port layouts")."""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest
import yaml

from redundancy.components.names import ComponentType as Component
from redundancy.components.ports import PortCatalog, port_catalog
from redundancy.model import RobotDescription, SlotKind, load_robot
from redundancy.model.loader import DATA_DIR
from redundancy.model.ports import Direction, PortLayout, PoseBlock, Unit
from redundancy.rtc import TimedDoubleSeq

CORE, CTRL, SIM = Component.CORE, Component.CONTROLLER, Component.SIMULATOR
TRAJ, PLAN = Component.TRAJECTORY, Component.PLANNER


@pytest.fixture(scope="module")
def robot() -> RobotDescription:
    return load_robot()


@pytest.fixture(scope="module")
def catalog() -> PortCatalog:
    return port_catalog()


# --------------------------------------------------------------------- TimedDoubleSeq
def test_timed_double_seq_from_any_sequence() -> None:
    expected = TimedDoubleSeq(1.5, (1.0, 2.0, 3.0))
    assert TimedDoubleSeq(1.5, [1, 2, 3]) == expected
    assert TimedDoubleSeq(1.5, np.array([1.0, 2.0, 3.0])) == expected
    assert TimedDoubleSeq(1.5, range(1, 4)) == expected
    assert TimedDoubleSeq(1.5, (v for v in (1.0, 2.0, 3.0))) == expected
    assert TimedDoubleSeq.of(1.5, 1.0, 2.0, 3.0) == expected
    assert all(type(v) is float for v in TimedDoubleSeq(0, np.arange(3)).data)
    assert TimedDoubleSeq(0.0) == TimedDoubleSeq(0.0, ())


def test_timed_double_seq_behaves_as_a_value() -> None:
    msg = TimedDoubleSeq(2.0, [4.0, 5.0])
    assert len(msg) == 2 and list(msg) == [4.0, 5.0] and msg[1] == 5.0 and msg[:1] == (4.0,)
    assert msg != TimedDoubleSeq(2.5, [4.0, 5.0]) and msg != TimedDoubleSeq(2.0, [4.0, 5.5])
    assert hash(msg) == hash(TimedDoubleSeq(2, [4, 5]))
    assert dataclasses.is_dataclass(msg)
    with pytest.raises(dataclasses.FrozenInstanceError):
        msg.tm = 3.0  # type: ignore[misc]
    assert pickle.loads(pickle.dumps(msg)) == msg
    assert dataclasses.replace(msg, tm=3.0) == TimedDoubleSeq(3.0, [4.0, 5.0])
    array = msg.to_array()
    array[0] = 9.0
    assert msg.data == (4.0, 5.0)
    np.testing.assert_array_equal(np.asarray(msg), [4.0, 5.0])


def test_timed_double_seq_keeps_non_finite_and_rejects_2d() -> None:
    msg = TimedDoubleSeq(0.0, [math.nan, math.inf])
    assert math.isnan(msg[0]) and msg[1] == math.inf
    with pytest.raises(ValueError, match="1-D"):
        TimedDoubleSeq(0.0, [[1.0, 2.0]])


# -------------------------------------------------------------------------- PortLayout
def test_port_layout_queries() -> None:
    layout = PortLayout.of("p_in", "in", [("a", "mm"), ("b", Unit.DEG), ("c", "-")], doc="x")
    assert len(layout) == 3 and layout.index("b") == 1 and layout.unit("a") is Unit.MM
    assert layout.direction is Direction.IN and "c" in layout and "d" not in layout
    assert layout.indices(["c", "a"]).tolist() == [2, 0]
    np.testing.assert_allclose(layout.scale_to_si, [1e-3, math.pi / 180, 1.0])
    assert not layout.scale_to_si.flags.writeable
    with pytest.raises(KeyError, match=r"p_in has no field 'd'"):
        layout.index("d")
    other = layout.renamed("p_out", "out")
    assert other.matches(layout) and other != layout and other.port == "p_out"
    assert hash(layout) == hash(PortLayout.of("p_in", "in", layout.items(), doc="x"))
    assert "[1] b [deg]" in layout.describe()


def test_port_layout_rejects_inconsistent_definitions() -> None:
    with pytest.raises(ValueError, match="duplicated"):
        PortLayout.of("p", "in", [("a", "mm"), ("a", "mm")])
    with pytest.raises(ValueError, match=r"is not a valid Unit"):
        PortLayout.of("p", "in", [("a", "furlong")])
    fields = [("x", "mm"), ("y", "mm"), ("z", "deg")] + [(f"r{i}", "-") for i in range(9)]
    with pytest.raises(ValueError, match="position is not a length"):
        PortLayout.of("p", "in", fields, poses=[PoseBlock("", 0, 3)])
    with pytest.raises(ValueError, match="outside"):
        PortLayout.of("p", "in", fields, poses=[PoseBlock("", 0, 4)])


# ------------------------------------------------------------------------ the catalog
SPEC_PORTS: dict[str, dict[str, int]] = {
    CORE: {
        "q_cur_in": 23,
        "xyzR_in": 24,
        "redun_ref_in": 8,
        "q_ref_out": 23,
        "xyzR_out": 24,
        "redun_cur_out": 8,
        "status_out": 2,
    },
    CTRL: {
        "q_cur_in": 23,
        "q_arm_ref_in": 23,
        "q_ref_out": 23,
        "dq_ref_out": 23,
        "ddq_ref_out": 23,
        "q_cur_out": 23,
    },
    SIM: {"q_ref_in": 23, "dq_ref_in": 23, "ddq_ref_in": 23, "q_cur_out": 23},
    TRAJ: {
        "xyzR_cur_in": 24,
        "redun_cur_in": 8,
        "xyzR_R_final_in": 13,
        "xyzR_L_final_in": 13,
        "odv_final_in": 4,
        "relbow_final_in": 2,
        "lelbow_final_in": 2,
        "waist_final_in": 4,
        "xyzR_ref_out": 24,
        "redun_ref_out": 8,
        "plan_flag_out": 1,
    },
    PLAN: {
        "flag_arm_in": 1,
        "plan_rarm_out": 13,
        "plan_larm_out": 13,
        "plan_odv_out": 4,
        "plan_relbow_out": 2,
        "plan_lelbow_out": 2,
        "plan_waist_out": 4,
    },
}

# Spec §5.3 (RT System Editor) plus the simulator's links to the controller.
CONNECTIONS = [
    (CTRL, "q_cur_out", CORE, "q_cur_in"),
    (CORE, "q_ref_out", CTRL, "q_arm_ref_in"),
    (CORE, "xyzR_out", TRAJ, "xyzR_cur_in"),
    (CORE, "redun_cur_out", TRAJ, "redun_cur_in"),
    (TRAJ, "xyzR_ref_out", CORE, "xyzR_in"),
    (TRAJ, "redun_ref_out", CORE, "redun_ref_in"),
    (TRAJ, "plan_flag_out", PLAN, "flag_arm_in"),
    (PLAN, "plan_rarm_out", TRAJ, "xyzR_R_final_in"),
    (PLAN, "plan_larm_out", TRAJ, "xyzR_L_final_in"),
    (PLAN, "plan_odv_out", TRAJ, "odv_final_in"),
    (PLAN, "plan_relbow_out", TRAJ, "relbow_final_in"),
    (PLAN, "plan_lelbow_out", TRAJ, "lelbow_final_in"),
    (PLAN, "plan_waist_out", TRAJ, "waist_final_in"),
    (CTRL, "q_ref_out", SIM, "q_ref_in"),
    (CTRL, "dq_ref_out", SIM, "dq_ref_in"),
    (CTRL, "ddq_ref_out", SIM, "ddq_ref_in"),
    (SIM, "q_cur_out", CTRL, "q_cur_in"),
]


def test_catalog_has_exactly_the_spec_ports(catalog: PortCatalog) -> None:
    found = {c: {p: len(layout) for p, layout in catalog.ports(c).items()} for c in Component}
    assert found == SPEC_PORTS
    assert len(catalog) == sum(len(ports) for ports in SPEC_PORTS.values())
    for component, layout in catalog:
        assert catalog[component, layout.port] is layout
        assert layout.direction == layout.port.rsplit("_", 1)[1]
    assert port_catalog() is catalog


def test_catalog_lookup_errors_name_what_exists(catalog: PortCatalog) -> None:
    with pytest.raises(KeyError, match=r"RedundancySolutionCore has no data port 'q_in'.*q_cur_in"):
        catalog.layout("RedundancySolutionCore", "q_in")
    with pytest.raises(KeyError, match=r"no component 'Core'.*Planner"):
        catalog.ports("Core")


@pytest.mark.parametrize(("src", "out_port", "dst", "in_port"), CONNECTIONS)
def test_connected_ports_carry_the_same_layout(
    catalog: PortCatalog, src: str, out_port: str, dst: str, in_port: str
) -> None:
    out_layout, in_layout = catalog[src, out_port], catalog[dst, in_port]
    assert out_layout.direction is Direction.OUT and in_layout.direction is Direction.IN
    assert out_layout.matches(in_layout)


VIRTUAL_PORTS = [
    (CORE, "q_cur_in"),
    (CORE, "q_ref_out"),
    (CTRL, "q_arm_ref_in"),
    (CTRL, "q_cur_out"),
]


@pytest.mark.parametrize(("component", "port"), VIRTUAL_PORTS)
def test_virtual_joint_layouts_follow_the_description(
    catalog: PortCatalog, robot: RobotDescription, component: str, port: str
) -> None:
    layout = catalog[component, port]
    assert len(layout) == robot.n_slots == 23
    assert layout.index("waist_ry") == robot.index("waist_ry")
    for slot in robot.slots:
        assert layout.index(slot.name) == slot.index
        assert layout.unit(slot.name) == slot.unit
        assert layout.scale_to_si[slot.index] == pytest.approx(slot.to_si, rel=1e-15)
    for name in ("vehicle_x", "vehicle_y"):
        assert layout.unit(name) is Unit.MM
    others = {u for f, u in layout.items() if f not in ("vehicle_x", "vehicle_y")}
    assert others == {Unit.DEG}


REAL_PORTS = [
    (CTRL, "q_cur_in", Unit.RAD),
    (CTRL, "q_ref_out", Unit.RAD),
    (CTRL, "dq_ref_out", Unit.RAD_S),
    (CTRL, "ddq_ref_out", Unit.RAD_S2),
    (SIM, "q_ref_in", Unit.RAD),
    (SIM, "dq_ref_in", Unit.RAD_S),
    (SIM, "ddq_ref_in", Unit.RAD_S2),
    (SIM, "q_cur_out", Unit.RAD),
]


@pytest.mark.parametrize(("component", "port", "unit"), REAL_PORTS)
def test_real_joint_layouts_follow_the_description(
    catalog: PortCatalog, robot: RobotDescription, component: str, port: str, unit: Unit
) -> None:
    layout = catalog[component, port]
    assert len(layout) == robot.n_real == 23
    assert layout.fields == tuple(s.name for s in robot.real_slots)
    assert set(layout.units) == {unit}
    for name in ("waist_lower", "right_j1", "left_j7", "odv_j1", "gripper", "neck_j2"):
        assert layout.index(name) == robot.real_index(name)
    # spec §5: [0..1] waist, [2..8] right arm, [9..15] left arm, [16..19] ODV, [20] gripper
    names = ["waist_upper", "right_j7", "left_j1", "odv_j4", "gripper"]
    assert layout.indices(names).tolist() == [1, 8, 9, 19, 20]


@pytest.mark.parametrize("port", ["xyzR_in", "xyzR_out"])
def test_hand_pose_layout(catalog: PortCatalog, port: str) -> None:
    layout = catalog[CORE, port]
    assert layout.fields[:3] == ("right_x", "right_y", "right_z")
    assert layout.fields[3:12] == tuple(f"right_R{r}{c}" for r in range(3) for c in range(3))
    assert layout.index("left_x") == 12 and layout.index("left_R00") == 15
    assert layout.index("left_R22") == 23
    assert layout.poses == (PoseBlock("right", 0, 3), PoseBlock("left", 12, 15))
    assert {layout.unit(f) for f in layout.fields if f[-1] in "xyz"} == {Unit.MM}
    assert {layout.unit(f) for f in layout.fields if "_R" in f} == {Unit.NONE}


def test_redundant_axes_layout_follows_the_description(
    catalog: PortCatalog, robot: RobotDescription
) -> None:
    layout = catalog[CORE, "redun_ref_in"]
    expected = [
        ("vehicle_x", Unit.MM),
        ("vehicle_y", Unit.MM),
        ("vehicle_theta", Unit.DEG),
        ("waist_rx", Unit.DEG),
        ("waist_ry", Unit.DEG),
        ("waist_rz", Unit.DEG),
        ("right_elbow", Unit.DEG),
        ("left_elbow", Unit.DEG),
    ]
    assert list(layout.items()) == expected
    for axis in robot.redundant:
        assert layout.index(axis.name) == axis.index


def test_status_and_trigger_layouts(catalog: PortCatalog) -> None:
    assert catalog[CORE, "status_out"].items() == (("converged", Unit.FLAG), ("condition", "-"))
    assert catalog[TRAJ, "plan_flag_out"].items() == (("time", Unit.S),)


@pytest.mark.parametrize(
    ("component", "port"),
    [(TRAJ, "xyzR_R_final_in"), (TRAJ, "xyzR_L_final_in"), (PLAN, "plan_rarm_out")],
)
def test_final_hand_target_layout(catalog: PortCatalog, component: str, port: str) -> None:
    layout = catalog[component, port]
    rotation = tuple(f"R{r}{c}" for r in range(3) for c in range(3))
    assert layout.fields == ("x", "y", "z", *rotation, "time")
    assert layout.units[:3] == (Unit.MM,) * 3 and layout.units[12] is Unit.S
    assert layout.poses == (PoseBlock("", 0, 3),)


def test_final_axis_targets_use_the_redundant_axis_names(catalog: PortCatalog) -> None:
    redun = catalog[CORE, "redun_ref_in"]
    expected = {
        "odv_final_in": ("vehicle_x", "vehicle_y", "vehicle_theta"),
        "relbow_final_in": ("right_elbow",),
        "lelbow_final_in": ("left_elbow",),
        "waist_final_in": ("waist_rx", "waist_ry", "waist_rz"),
    }
    for port, axes in expected.items():
        layout = catalog[TRAJ, port]
        assert layout.fields == (*axes, "time") and layout.unit("time") is Unit.S
        assert all(layout.unit(a) == redun.unit(a) for a in axes)
    assert catalog[TRAJ, "odv_final_in"].units == (Unit.MM, Unit.MM, Unit.DEG, Unit.S)


def test_layouts_are_derived_from_another_description(tmp_path: Path) -> None:
    """A robot described with its slots in another order gets layouts in that order."""
    doc = yaml.safe_load((DATA_DIR / "smartpal5.yaml").read_text())
    doc["urdf"] = str((DATA_DIR / doc["urdf"]).resolve())
    doc["name"] = "NeckFirst"
    slots = doc["q_ports"]
    doc["q_ports"] = slots[-3:] + slots[:-3]
    doc["real_joints"] = doc["real_joints"][::-1]
    path = tmp_path / "neck_first.yaml"
    path.write_text(yaml.safe_dump(doc))
    other = load_robot(path)
    catalog = port_catalog(other)
    q = catalog[CORE, "q_cur_in"]
    assert catalog.robot == "NeckFirst"
    assert q.index("neck_j1") == 0 and q.index("vehicle_x") == 3
    assert q.index("waist_ry") == other.index("waist_ry") == 7
    assert q.unit("vehicle_x") is Unit.MM
    assert catalog[SIM, "q_cur_out"].index("waist_lower") == 22
    assert next(s.index for s in other.slots if s.kind == SlotKind.ARM) == q.index("right_j1")
