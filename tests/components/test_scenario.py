"""Scenario files: the bundled scenarios, validation with file:line messages, the compiled plan,
and the feasibility of the bundled scenarios in closed loop with the redundancy core."""

from __future__ import annotations

import math
from pathlib import Path
from textwrap import dedent

import jsonschema  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin
import pytest

import redundancy as rd
from redundancy.components.ports import port_catalog
from redundancy.components.quintic import quintic_blend
from redundancy.components.scenario import (
    ROTATION_INPUT_TOLERANCE,
    Scenario,
    ScenarioError,
    bundled_scenarios,
    initial_configuration,
    load_scenario,
    parse_scenario,
    rpy_to_matrix,
)
from redundancy.components.scenario_model import Reference
from redundancy.components.scenario_plan import PlannedPhase, compile_plan
from redundancy.components.scenario_schema import schema
from redundancy.kinematics import Kinematics
from redundancy.model.ports import final_target_to_pose

DATA = Path(__file__).parent / "data"
RIGHT, LEFT, DUAL = rd.RightLeft.RIGHT, rd.RightLeft.LEFT, rd.RightLeft.DUAL
PAIRS = {(f, t) for t in (RIGHT, LEFT) for f in (1, 2, 3, 4, 5)} | {(f, DUAL) for f in (1, 2, 4, 5)}

HEADER = """\
initial: {waist_ry_deg: 10, right_j1_deg: 20, right_j2_deg: -10, right_j4_deg: 60,
          left_j1_deg: 20, left_j2_deg: -10, left_j4_deg: 60}
phases:
"""


def scenario(text: str) -> Scenario:
    return parse_scenario(HEADER + dedent(text), "test.yaml")


def line_of(path: Path, marker: str) -> int:
    """1-based number of the line of ``path`` that ends with the comment ``# marker``."""
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if line.rstrip().endswith(f"# {marker}"):
            return number
    raise AssertionError(f"no line marked {marker!r} in {path}")


def problems_of(path: Path) -> list[str]:
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    return [str(p) for p in caught.value.problems]


# ----------------------------------------------------------------------- bundled scenarios
def test_bundled_scenarios_are_listed_and_valid() -> None:
    assert {"default", "short"} <= set(bundled_scenarios())
    for name in bundled_scenarios():
        assert load_scenario(name).phases


def test_default_plays_every_function_type_pair_once() -> None:
    sc = load_scenario("default")
    pairs = [(p.function, p.type) for p in sc.phases]
    assert len(pairs) == 14 and set(pairs) == PAIRS
    assert len({p.name for p in sc.phases}) == 14
    for p in sc.phases:
        assert 2.0 <= p.duration_s <= 5.0, p.name
        times = [t.time_s for t in p.hands.values()] + [t.time_s for t in p.elbows.values()]
        times += [t.time_s for t in (p.vehicle, p.waist) if t is not None]
        assert times and p.duration_s - max(times) >= 0.9, p.name  # ~1 s at rest
        assert f"[{p.function}]" in p.name and p.type.name in p.name
        assert p.mode == {1: 0, 2: 0, 3: 0, 4: 1, 5: 2}[p.function]
        assert p.hold_other_arm == (p.function in (1, 3) and p.type != DUAL)


def test_default_motions_are_moderate() -> None:
    """Hand moves ≤ 150 mm and ≤ 15°, elbow swings ≤ 30°, vehicle moves ≤ 300 mm."""
    for p in load_scenario("default").phases:
        for hand in p.hands.values():
            assert hand.reference == Reference.PREVIOUS
            assert hand.xyz_mm is None or np.linalg.norm(hand.xyz_mm) <= 160.0
            if hand.rotation is not None:
                angle = np.linalg.norm(pin.log3(np.reshape(hand.rotation, (3, 3))))
                assert math.degrees(angle) <= 15.0
        for elbow in p.elbows.values():
            assert abs(elbow.value_deg) <= 30.0
        if p.vehicle is not None:
            assert math.hypot(p.vehicle.x_mm or 0.0, p.vehicle.y_mm or 0.0) <= 300.0


def test_short_is_short() -> None:
    sc = load_scenario("short")
    assert 3 <= len(sc.phases) <= 4
    assert all(p.duration_s <= 2.0 for p in sc.phases)
    assert sc.total_duration_s <= 8.0


def test_initial_configuration_in_port_units() -> None:
    robot = rd.load_robot()
    q = initial_configuration("default")
    assert q.shape == (robot.n_slots,)
    expected = np.zeros(robot.n_slots)
    for arm in ("right", "left"):
        j = robot.arm_slots(arm)
        expected[j[0]], expected[j[1]], expected[j[3]] = 20.0, -10.0, 60.0
    expected[robot.index("waist_ry")] = 10.0
    np.testing.assert_array_equal(q, expected)


def test_schema_file_is_a_valid_json_schema() -> None:
    jsonschema.Draft202012Validator.check_schema(schema())


# -------------------------------------------------------------------------- bad files
def expect(path: Path, marker: str, *fragments: str) -> None:
    """A problem at the marked line of ``path``, its message holding every fragment."""
    line = line_of(path, marker)
    found = [p for p in problems_of(path) if p.startswith(f"{path}:{line}:")]
    assert found, f"no problem at {path.name}:{line} ({marker}); got {problems_of(path)}"
    assert any(all(f in p for f in fragments) for p in found), (marker, found)


@pytest.mark.parametrize(
    ("marker", "fragments"),
    [
        ("E-top", ("unknown key 'colour'", "allowed keys: name, description, initial, phases")),
        ("E-nounit", ("'right_j4' has no unit", "expected right_j4_deg")),
        ("E-slotunit", ("wrong unit in 'left_j4_rad'", "expected left_j4_deg")),
        ("E-slot", ("unknown key 'neck_j9_deg'", "did you mean neck_j3_deg", "allowed keys")),
        ("E-duration", ("wrong unit in 'duration_ms'", "expected duration_s")),
        ("E-xyz", ("phases[0].right", "wrong unit in 'xyz_m'", "expected xyz_mm")),
        ("E-elbow", ("unknown key 'elbow'", "right_elbow, left_elbow")),
        ("E-vehicle", ("wrong unit in 'theta_rad'", "expected theta_deg")),
        ("E-vehicle", ("'time' has no unit", "expected time_s")),
    ],
)
def test_unknown_keys_and_units(marker: str, fragments: tuple[str, ...]) -> None:
    expect(DATA / "bad_keys_and_units.yaml", marker, *fragments)


def test_a_key_with_a_wrong_unit_is_not_also_missing() -> None:
    problems = problems_of(DATA / "bad_keys_and_units.yaml")
    assert not [p for p in problems if "missing key" in p], problems


@pytest.mark.parametrize(
    ("marker", "fragments"),
    [
        ("E-function", ("phases[0].function", "expected a motion function 1-5", "number 7")),
        ("E-type", ("expected one of RIGHT, LEFT, DUAL", "'BOTH'")),
        ("E-duration", ("expected a duration in seconds > 0", "the text 'three'")),
        ("E-xyz", ("expected 3 numbers [x, y, z] in mm", "a list of 2 items")),
        ("E-zero", ("duration_s", "> 0", "the number 0")),
        ("E-R8", ("left.R", "expected 9 numbers", "row-major", "a list of 8 items")),
        ("E-R8", ("left.time_s", "> 0", "the number -1")),
        ("E-negative", ("duration_s", "> 0", "-2.5")),
        ("E-bool", ("redundancy.vehicle_x", "expected true or false", "the text 'no'")),
        ("E-nan", ("duration_s", "expected a finite number", "nan")),
    ],
)
def test_wrong_values(marker: str, fragments: tuple[str, ...]) -> None:
    expect(DATA / "bad_values.yaml", marker, *fragments)


@pytest.mark.parametrize(
    ("marker", "fragments"),
    [
        ("E-limits", ("waist_ry_deg", "outside the joint limits", "≤ value ≤ 90 deg")),
        ("E-3dual", ("function 3", "expected type RIGHT or LEFT, not DUAL")),
        ("E-mode", ("function 4", "uses mode 1", "got mode 0")),
        ("E-hand4", ("function 4 keeps the control points", "use function 5")),
        ("E-elbowarm", ("left_elbow", "type RIGHT moves the redundant axes of right only")),
        ("E-mask4", ("ignores selectRedundancy",)),
        ("E-hold3", ("function 3 holds the other arm: expected true",)),
        ("E-otherhand", ("type LEFT does not control the right hand",)),
        ("E-waist0", ("runs in mode 0", "redundant-axis targets need function 4 or 5")),
        ("E-mask1", ("function 1 uses every redundant axis", "use function 2")),
        ("E-lowerupper", ("lower_deg 20 > upper_deg 5", "expected lower ≤ upper")),
        ("E-dupname", ("duplicate phase name 'mode 0 targets'",)),
        ("E-dupname", ("function 2", "expected a 'redundancy' mapping")),
        ("E-time", ("takes 3 s but its phase lasts 2 s", "expected time_s ≤ duration_s")),
        ("E-limits5", ("ignores setRedundantAxesLimit",)),
        ("E-notortho", ("not a rotation matrix", "max|RᵀR − I|", "expected an orthonormal")),
        ("E-reflection", ("reflection", "determinant +1")),
        ("E-both", ("rpy_deg or R, not both",)),
        ("E-offset2", ("a second offset for the right hand", "one offset per hand")),
        ("E-holddual", ("type DUAL controls both arms", "isHoldOtherArm")),
    ],
)
def test_rules_of_the_specification(marker: str, fragments: tuple[str, ...]) -> None:
    expect(DATA / "bad_rules.yaml", marker, *fragments)


def test_every_problem_has_file_line_and_column() -> None:
    for path in sorted(DATA.glob("bad_*.yaml")):
        problems = problems_of(path)
        assert problems
        for p in problems:
            file, line, column, _ = p.split(":", 3)
            assert file == str(path) and int(line) >= 1 and int(column) >= 1, p


def test_yaml_syntax_error_and_duplicate_key() -> None:
    (syntax,) = problems_of(DATA / "bad_yaml.yaml")
    assert syntax.startswith(f"{DATA / 'bad_yaml.yaml'}:7:") and "YAML syntax error" in syntax
    expect(DATA / "bad_duplicate.yaml", "E-dup", "duplicate key 'duration_s'", "line 5")


def test_unknown_bundled_name_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no bundled scenario 'nope': expected one of"):
        load_scenario("nope")
    with pytest.raises(ScenarioError, match="cannot read scenario"):
        load_scenario(tmp_path / "missing.yaml")
    with pytest.raises(ScenarioError, match="empty file"):
        parse_scenario("", "empty.yaml")


def test_nearly_orthonormal_rotation_is_accepted_and_made_exact() -> None:
    R = rpy_to_matrix([3.0, -4.0, 20.0]) + 0.2 * ROTATION_INPUT_TOLERANCE
    values = ", ".join(f"{v:.12f}" for v in R.ravel())
    sc = scenario(
        f"""\
        - name: a
          function: 1
          type: RIGHT
          duration_s: 2
          right: {{R: [{values}], time_s: 1}}
        """
    )
    given = sc.phases[0].hands["right"].rotation
    assert given is not None
    rotation = np.reshape(given, (3, 3))
    assert np.abs(rotation.T @ rotation - np.eye(3)).max() < 1e-12


def test_rpy_convention() -> None:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), rotations about the fixed axes x, y, z."""
    roll, pitch, yaw = 10.0, -20.0, 30.0
    expected = pin.rpy.rpyToMatrix(*np.radians([roll, pitch, yaw]))
    np.testing.assert_allclose(rpy_to_matrix([roll, pitch, yaw]), expected, atol=1e-15)
    np.testing.assert_allclose(rpy_to_matrix([0, 0, 90]) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_yaml_anchors_and_merge_keys() -> None:
    sc = scenario(
        """\
        - name: a
          function: 2
          type: RIGHT
          duration_s: 2
          redundancy: &arm_only {vehicle_x: false, vehicle_y: false, vehicle_theta: false}
          right: &move {xyz_mm: [10, 0, 0], time_s: 1}
        - name: b
          function: 2
          type: RIGHT
          duration_s: 2
          redundancy: *arm_only
          right: {<<: *move, time_s: 1.5}
        """
    )
    a, b = sc.phases
    assert a.redundancy == b.redundancy and not b.redundancy.vehicle_x  # type: ignore[union-attr]
    assert b.hands["right"].xyz_mm == (10.0, 0.0, 0.0) and b.hands["right"].time_s == 1.5
    assert (a.start_s, b.start_s, sc.total_duration_s) == (0.0, 2.0, 4.0)
    assert sc.phase_at(2.5) is b and sc.phase_at(4.0) is None


# ------------------------------------------------------------------------ compiled plan
def initial_control_points(sc: Scenario) -> np.ndarray:
    kin = Kinematics(sc.robot)
    kin.update(sc.initial_q() * sc.robot.to_si)
    return kin.control_point.copy()


def hand_target(phase: PlannedPhase, port: str) -> tuple[np.ndarray, float]:
    values = phase.values(port)
    assert values is not None and len(values) == 13
    return final_target_to_pose(port_catalog().layout("Planner", port), values)


def test_relative_targets_accumulate_from_the_initial_pose() -> None:
    sc = scenario(
        """\
        - {name: a, function: 1, type: RIGHT, duration_s: 2,
           right: {xyz_mm: [50, 0, 0], rpy_deg: [0, 0, 10], time_s: 1}}
        - {name: b, function: 1, type: RIGHT, duration_s: 2,
           right: {xyz_mm: [0, 20, 0], time_s: 1.5}}
        - {name: c, function: 1, type: RIGHT, duration_s: 2,
           right: {xyz_mm: [0, 0, 30], time_s: 1, reference: initial}}
        - {name: d, function: 1, type: RIGHT, duration_s: 2,
           right: {xyz_mm: [400, -300, 800], time_s: 1, reference: absolute}}
        """
    )
    cp0 = initial_control_points(sc)[0]
    plan = compile_plan(sc)
    a, b, c, d = plan.phases
    Ta, ta = hand_target(a, "plan_rarm_out")
    np.testing.assert_allclose(Ta[:3, 3], cp0[:3, 3] + [0.05, 0, 0], atol=1e-12)
    np.testing.assert_allclose(Ta[:3, :3], rpy_to_matrix([0, 0, 10]) @ cp0[:3, :3], atol=1e-12)
    assert ta == 1.0
    Tb, tb = hand_target(b, "plan_rarm_out")
    np.testing.assert_allclose(Tb[:3, 3], cp0[:3, 3] + [0.05, 0.02, 0], atol=1e-12)
    np.testing.assert_allclose(Tb[:3, :3], Ta[:3, :3], atol=1e-12)
    assert tb == 1.5
    Tc, _ = hand_target(c, "plan_rarm_out")
    np.testing.assert_allclose(Tc[:3, 3], cp0[:3, 3] + [0, 0, 0.03], atol=1e-12)
    np.testing.assert_allclose(Tc[:3, :3], cp0[:3, :3], atol=1e-12)
    Td, _ = hand_target(d, "plan_rarm_out")
    np.testing.assert_allclose(Td[:3, 3], [0.4, -0.3, 0.8], atol=1e-12)
    np.testing.assert_allclose(Td[:3, :3], Tc[:3, :3], atol=1e-12)  # rotation kept
    for phase in plan.phases:  # mode 0, RIGHT: the right hand only
        assert [port for port, _ in phase.writes] == ["plan_rarm_out"]
        assert [c.operation for c in phase.calls] == [
            "select_mode",
            "select_redundancy",
            "set_redundant_axes_limit",
        ]


def test_mode_1_and_2_phases_command_every_redundant_axis_of_their_type() -> None:
    sc = scenario(
        """\
        - {name: a, function: 4, type: RIGHT, duration_s: 3,
           vehicle: {x_mm: 100, theta_deg: 5, time_s: 2}, right_elbow: {elbow_deg: 15, time_s: 1}}
        - {name: b, function: 5, type: DUAL, duration_s: 3,
           right: {xyz_mm: [10, 0, 0], time_s: 2.5}, waist: {ry_deg: -4, time_s: 2}}
        """
    )
    robot = sc.robot
    kin = Kinematics(robot)
    kin.update(sc.initial_q() * robot.to_si)
    elbow0 = np.degrees(kin.swivel)
    a, b = compile_plan(sc).phases
    assert [p for p, _ in a.writes] == ["plan_odv_out", "plan_relbow_out", "plan_waist_out"]
    assert a.values("plan_odv_out") == (100.0, 0.0, 5.0, 2.0)
    np.testing.assert_allclose(a.values("plan_relbow_out"), [elbow0[0] + 15, 1.0])  # type: ignore[arg-type]
    assert a.values("plan_waist_out") == (0.0, 10.0, 0.0, 2.0)  # implied: longest time, 2 s
    assert [c.operation for c in a.calls] == ["select_mode"]
    assert a.calls[0].args == (rd.Mode.REDUNDANT, RIGHT, False)
    ports = [p for p, _ in b.writes]
    assert ports == [
        "plan_rarm_out",
        "plan_larm_out",
        "plan_odv_out",
        "plan_relbow_out",
        "plan_lelbow_out",
        "plan_waist_out",
    ]
    assert b.values("plan_odv_out") == (100.0, 0.0, 5.0, 2.5)  # implied: the previous target
    np.testing.assert_allclose(b.values("plan_relbow_out"), [elbow0[0] + 15, 2.5])  # type: ignore[arg-type]
    np.testing.assert_allclose(b.values("plan_lelbow_out"), [elbow0[1], 2.5])  # type: ignore[arg-type]
    assert b.values("plan_waist_out") == (0.0, 6.0, 0.0, 2.0)
    left, t_left = hand_target(b, "plan_larm_out")
    np.testing.assert_allclose(left, initial_control_points(sc)[1], atol=1e-12)
    assert t_left == 2.5


def test_masks_limits_offsets_and_the_original_frame() -> None:
    sc = scenario(
        """\
        - {name: a, function: 4, type: RIGHT, duration_s: 3,
           vehicle: {x_mm: 100, y_mm: 50, theta_deg: 90, time_s: 2}}
        - name: b
          function: 2
          type: RIGHT
          duration_s: 3
          redundancy: {vehicle_x: false, left_elbow: false}
          limits: {waist_ry: {lower_deg: 5, upper_deg: 15}, vehicle_x: {lower_mm: -1, upper_mm: 2}}
          offset: {xyz_mm: [0, 0, 50]}
          reset_original_frame: true
          right: {xyz_mm: [10, 0, 0], time_s: 2}
        - {name: c, function: 1, type: DUAL, duration_s: 3}
        """
    )
    cp0 = initial_control_points(sc)
    defaults = rd.RedundancySolutionCore().default_limits()
    a, b, c = compile_plan(sc).phases
    assert not a.writes_delayed and b.writes_delayed
    ops = [call.operation for call in b.calls]
    assert ops == [
        "select_mode",
        "select_redundancy",
        "set_control_point_offset",
        "set_redundant_axes_limit",
        "reset_original_frame",
    ]
    mode, mask, offset, limits, _ = (call.args for call in b.calls)
    assert mode == (rd.Mode.CP, RIGHT, False)
    assert mask == (rd.RedundantAxesMask(vehicle_x=False, left_elbow=False),)
    assert offset[0] == RIGHT
    np.testing.assert_allclose(offset[1], [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 50]])
    (lim,) = limits
    assert lim.lumbar_ry == rd.LimitValue(upper=15.0, lower=5.0)
    assert lim.vehicle_x == rd.LimitValue(upper=2.0, lower=-1.0)
    assert lim.right_elbow == defaults.right_elbow and lim.vehicle_y == defaults.vehicle_y
    # the target: the tool point 50 mm along the hand's z, then re-expressed in the new O (the
    # vehicle frame at its previous target x = 100 mm, y = 50 mm, θ = 90°), then moved 10 mm
    tool = cp0[0].copy()
    tool[:3, 3] += tool[:3, 2] * 0.05
    c90 = np.array([[0, 1, 0, -0.05], [-1, 0, 0, 0.1], [0, 0, 1, 0], [0, 0, 0, 1]])  # O⁻¹
    expected = c90 @ tool
    expected[0, 3] += 0.01
    T, _ = hand_target(b, "plan_rarm_out")
    np.testing.assert_allclose(T, expected, atol=1e-12)
    # function 1: all axes again, default limits back; both hands (left: offset unchanged)
    assert c.calls[1].args == (rd.RedundantAxesMask(),)
    assert c.calls[2].args == (defaults,)
    T_left, _ = hand_target(c, "plan_larm_out")
    np.testing.assert_allclose(T_left, c90 @ cp0[1], atol=1e-12)


# ------------------------------------------------------------ feasibility in closed loop
class References:
    """Held references and quintic segments to each final target, as the trajectory module
    makes them (port units; hands as 4×4 in metres)."""

    def __init__(self, xyzr: np.ndarray, redun: np.ndarray) -> None:
        self.hands = [self._pose(xyzr[12 * a : 12 * a + 12]) for a in (0, 1)]
        self.axes = np.array(redun, dtype=float)
        self.hand_seg: dict[int, tuple[float, float, np.ndarray, np.ndarray]] = {}
        self.axis_seg: dict[int, tuple[float, float, float, float]] = {}

    @staticmethod
    def _pose(values: np.ndarray) -> np.ndarray:
        T = np.eye(4)
        T[:3, 3] = values[:3] * 1e-3
        T[:3, :3] = np.reshape(values[3:12], (3, 3))
        return T

    @staticmethod
    def _s(t: float, t0: float, duration: float) -> float:
        return quintic_blend((t - t0) / duration)

    def retarget(self, phase: PlannedPhase, t: float) -> None:
        self.sample(t)
        layout = port_catalog().ports("Planner")
        for port, values in phase.writes:
            if port in ("plan_rarm_out", "plan_larm_out"):
                T, duration = final_target_to_pose(layout[port], values)
                a = 0 if port == "plan_rarm_out" else 1
                self.hand_seg[a] = (t, duration, self.hands[a].copy(), T)
            else:
                fields = layout[port].fields
                for name, value in zip(fields[:-1], values[:-1], strict=True):
                    i = rd.load_robot().redundant_index(name)
                    self.axis_seg[i] = (t, values[-1], float(self.axes[i]), value)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        for a, (t0, duration, start, goal) in self.hand_seg.items():
            s = self._s(t, t0, duration)
            T = np.eye(4)
            T[:3, 3] = start[:3, 3] + s * (goal[:3, 3] - start[:3, 3])
            T[:3, :3] = start[:3, :3] @ pin.exp3(s * pin.log3(start[:3, :3].T @ goal[:3, :3]))
            self.hands[a] = T
        for i, (t0, duration, v0, v1) in self.axis_seg.items():
            self.axes[i] = v0 + self._s(t, t0, duration) * (v1 - v0)
        xyzr = np.concatenate([np.r_[T[:3, 3] * 1e3, T[:3, :3].ravel()] for T in self.hands])
        return xyzr, self.axes.copy()


def closed_loop(name: str, dt: float = 0.01) -> None:
    """Play a bundled scenario with the redundancy core in closed loop (high gain) and check
    that every phase is feasible: no rejected call, tracking within a few mm while moving,
    converged at rest at the planned targets, held hands within 0.5 mm, joints inside limits
    with a margin at the wrist."""
    sc = load_scenario(name)
    plan = compile_plan(sc)
    core = rd.RedundancySolutionCore(period=dt)
    robot = core.robot
    q = sc.initial_q()
    placeholder = np.tile(np.r_[np.zeros(3), np.eye(3).ravel()], 2)
    first = core.execute(q, placeholder)
    assert first.xyzR_out is not None and first.redun_cur_out is not None
    refs = References(first.xyzR_out, first.redun_cur_out)
    j6 = [robot.index("right_j6"), robot.index("left_j6")]
    lower, upper, _ = robot.active_limits
    active = list(robot.active)
    for phase in plan.phases:
        for call in phase.calls:
            reply = getattr(core, call.operation)(*call.args)
            assert reply.ok, (phase.name, str(call), reply.comment)
        refs.retarget(phase, phase.start_s)
        arms = [0, 1] if phase.type == DUAL else [int(phase.type)]
        held = (
            [1 - arms[0]]
            if phase.hold_other_arm
            else (arms if phase.mode == rd.Mode.REDUNDANT else [])
        )
        assert first.xyzR_out is not None
        held_start = {a: np.array(first.xyzR_out[12 * a : 12 * a + 3]) for a in held}
        n = round(phase.duration_s / dt)
        out = first
        for k in range(1, n + 1):
            t = phase.start_s + k * dt
            xyzr, redun = refs.sample(t)
            out = core.execute(q, xyzr, redun)
            assert out.error is None and out.q_ref_out is not None and out.xyzR_out is not None
            q = out.q_ref_out
            x = q[active] * robot.to_si[active]
            assert np.all(x >= lower - 1e-9) and np.all(x <= upper + 1e-9), phase.name
            assert np.all((q[j6] > -12.0) & (q[j6] < 40.0)), (phase.name, q[j6])
            for a in held:
                drift = np.linalg.norm(out.xyzR_out[12 * a : 12 * a + 3] - held_start[a])
                assert drift <= 0.5, (phase.name, a, drift)
            if phase.mode != rd.Mode.REDUNDANT:
                for a in arms:
                    lag = np.linalg.norm(
                        out.xyzR_out[12 * a : 12 * a + 3] - xyzr[12 * a : 12 * a + 3]
                    )
                    assert lag <= 3.0, (phase.name, a, t, lag)
        assert out.status_out[0] == 1.0, (phase.name, "not converged at the end")
        assert out.xyzR_out is not None
        if phase.mode != rd.Mode.REDUNDANT:
            for a in arms:
                T, _ = hand_target(phase, ("plan_rarm_out", "plan_larm_out")[a])
                assert np.linalg.norm(out.xyzR_out[12 * a : 12 * a + 3] - T[:3, 3] * 1e3) <= 0.1
        first = out


@pytest.mark.parametrize("name", ["short", "default"])
def test_bundled_scenarios_are_feasible_in_closed_loop(name: str) -> None:
    closed_loop(name)


# ------------------------------------------------------------------ other robots' names
TIAGO_HEADER = """\
initial: {torso_lift_mm: 150, arm_right_4_joint_deg: 80}
phases:
"""


def test_masks_and_limits_take_the_robots_axis_names() -> None:
    tiago = rd.load_robot("tiago_dual")
    text = TIAGO_HEADER + dedent(
        """\
        - name: arm only
          function: 2
          type: RIGHT
          duration_s: 1
          redundancy: {base_x: false, torso_lift: false}
          limits: {torso_lift: {lower_mm: 100, upper_mm: 200}}
          right: {xyz_mm: [10, 0, 0], time_s: 1}
        """
    )
    sc = parse_scenario(text, "tiago.yaml", tiago)
    (phase,) = sc.phases
    assert dict(phase.redundancy or {}) == {  # the named form, every axis: left out = used
        "base_x": False, "base_y": True, "base_theta": True, "torso_lift": False,
        "right_elbow": True, "left_elbow": True,
    }  # fmt: skip
    calls = {c.operation: c.args for c in compile_plan(sc).phases[0].calls}
    assert calls["select_redundancy"] == (dict(phase.redundancy or {}),)
    (limits,) = calls["set_redundant_axes_limit"]
    assert limits["torso_lift"] == (100.0, 200.0) and limits["base_x"] == (-10000.0, 10000.0)


def test_wrong_axis_names_and_units_on_another_robot() -> None:
    tiago = rd.load_robot("tiago_dual")
    text = TIAGO_HEADER + dedent(
        """\
        - name: wrong names
          function: 2
          type: RIGHT
          duration_s: 1
          redundancy: {vehicle_x: false}
          limits:
            torso_lift: {lower_deg: 0, upper_deg: 10}
            torso_lyft: {lower_mm: 0, upper_mm: 1}
        - name: waist in degrees
          function: 4
          type: RIGHT
          duration_s: 1
          waist: {ry_deg: 5, time_s: 1}
        """
    )
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(text, "tiago.yaml", tiago)
    problems = [str(p) for p in caught.value.problems]
    assert any("unknown key 'vehicle_x'" in p and "base_x" in p for p in problems), problems
    assert any("did you mean torso_lift" in p for p in problems), problems
    assert any("torso_lift is in mm: expected {lower_mm: …, upper_mm: …}" in p for p in problems)
    assert any("on TIAGo++ torso_lift is in mm" in p for p in problems), problems
