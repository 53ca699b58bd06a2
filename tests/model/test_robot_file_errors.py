"""Bad robot files: each key of the format wrong once, reported as a RobotFileError that names
the file, the line and the key (the shipped SmartPal5 file, edited one line at a time)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from redundancy.model import RobotFileError, load_robot
from redundancy.model.loader import DATA_DIR

ORIGINAL = (DATA_DIR / "smartpal5.yaml").read_text()

# (id, text to replace, replacement, key named, words of the problem, text on the line named;
# None: the replacement's last line)
CASES: list[tuple[str, str, str, str, str, str | None]] = [
    ("format", "format: 1", "format: 2", "format", "1 was expected", None),
    ("name", "name: SmartPal5", "name: ''", "name", "non-empty", None),
    ("urdf-file", "urdf: smartpal5.urdf", "urdf: missing.urdf", "urdf", "no URDF file", None),
    (
        "urdf-package",
        "urdf: smartpal5.urdf",
        "urdf: package://no-such-package/robot.urdf",
        "urdf",
        "not installed",
        None,
    ),
    (
        "urdf-package-path",
        "urdf: smartpal5.urdf",
        "urdf: package://example-robot-data/robots/none.urdf",
        "urdf",
        "is not in package",
        None,
    ),
    ("unknown-key", "name: SmartPal5", "name: SmartPal5\ncolour: red", "colour", "unknown", None),
    ("base-kind", "kind: holonomic", "kind: tracked", "base.kind", "is not one of", None),
    ("base-speed", "max_speed: 1.0 ", "max_speed: -1.0 ", "base.max_speed", "less than", None),
    (
        "base-yaw",
        "  max_yaw_rate: 100         # deg/s\n",
        "",
        "base.max_yaw_rate",
        "missing",
        "base:",
    ),
    (
        "base-joint",
        "x: vehicle_x_joint",
        "x: no_joint",
        "base.joints.x",
        "no moving joint",
        "joints: {x",
    ),
    (
        "base-names",
        "names: [vehicle_x, vehicle_y, vehicle_theta]",
        "names: [a, a, b]",
        "base.names",
        "non-unique",
        None,
    ),
    (
        "wheel",
        "wheels: [odv_j1_joint, odv_j2_joint",
        "wheels: [odv_j1_joint, no_wheel",
        "base.drive.wheels[1]",
        "no moving joint",
        None,
    ),
    ("torso-name", "{name: waist_ry, joints:", "{joints:", "torso[1].name", "missing", None),
    (
        "torso-joint",
        "lumbar_lower_joint: -1/3",
        "lumbar_lowest_joint: -1/3",
        "torso[1].joints.lumbar_lowest_joint",
        "no moving joint",
        None,
    ),
    (
        "torso-coefficient",
        "lumbar_lower_joint: -1/3",
        "lumbar_lower_joint: one third",
        "torso[1].joints.lumbar_lower_joint",
        "is not valid",
        None,
    ),
    (
        "arm-side",
        "  left:\n    joints: [l_arm",
        "  middle:\n    joints: [l_arm",
        "arms.middle",
        "unknown",
        "  middle:",
    ),
    (
        "arm-joints-count",
        "r_arm_j6_joint, r_arm_j7_joint]",
        "]",
        "arms.right.joints",
        "too short",
        "joints: [r_arm_j1_joint",
    ),
    (
        "arm-joint",
        "r_arm_j3_joint, r_arm_j4_joint, r_arm_j5",
        "r_arm_jx_joint, r_arm_j4_joint, r_arm_j5",
        "arms.right.joints[2]",
        "no moving joint",
        "joints: [r_arm_j1_joint",
    ),
    (
        "arm-joint-chain",
        "r_arm_j3_joint, r_arm_j4_joint, r_arm_j5",
        "l_arm_j3_joint, r_arm_j4_joint, r_arm_j5",
        "arms.right.joints[2]",
        "does not carry",
        "joints: [r_arm_j1_joint",
    ),
    (
        "arm-order",
        "[r_arm_j1_joint, r_arm_j2_joint,",
        "[r_arm_j2_joint, r_arm_j1_joint,",
        "arms.right.joints",
        "root to tip",
        None,
    ),
    ("hand", "hand: r_hand_link", "hand: r_paw_link", "arms.right.hand", "no link or frame", None),
    (
        "swivel",
        "elbow: r_arm_j4_joint",
        "elbow: l_arm_j4_joint",
        "arms.right.swivel.elbow",
        "not a joint of this arm",
        None,
    ),
    (
        "trunk",
        "trunk: {frame: lumbar_upper_link, down: [0, 1, 0]}\n",
        "",
        "trunk",
        "missing",
        "format: 1",
    ),
    (
        "trunk-frame",
        "frame: lumbar_upper_link",
        "frame: lumbar_link",
        "trunk.frame",
        "no link or frame",
        None,
    ),
    ("trunk-down", "down: [0, 1, 0]", "down: [0, 1]", "trunk.down", "too short", None),
    (
        "passthrough",
        "passthrough: [neck_j1_joint,",
        "passthrough: [neck_j9_joint,",
        "passthrough[0]",
        "no moving joint",
        None,
    ),
    (
        "passthrough-used",
        "passthrough: [neck_j1_joint,",
        "passthrough: [r_arm_j7_joint,",
        "passthrough[0]",
        "already used",
        None,
    ),
    (
        "home-joint",
        "  r_arm_j2_joint: -0.17",
        "  r_arm_j9_joint: -0.17",
        "home.r_arm_j9_joint",
        "no moving joint",
        None,
    ),
    (
        "home-range",
        "  r_arm_j1_joint: 0.349",
        "  r_arm_j1_joint: 7.349",
        "home.r_arm_j1_joint",
        "outside the joint's range",
        None,
    ),
    (
        "q-ports",
        "          neck_j1, neck_j2, neck_j3]",
        "          neck_j2, neck_j3]",
        "q_ports",
        "'neck_j1' is missing",
        "q_ports: [",
    ),
    (
        "slot-names",
        "  neck_j2_joint: neck_j2",
        "  neck_j5_joint: neck_j2",
        "slot_names.neck_j5_joint",
        "no moving joint",
        None,
    ),
    (
        "real-joints",
        "{name: odv_j1, joints: [odv_j1_joint]}",
        "{name: odv_j1, joints: [odv]}",
        "real_joints[16].joints[0]",
        "no moving joint",
        None,
    ),
    (
        "duplicate-key",
        "name: SmartPal5",
        "name: SmartPal5\nname: SmartPal6",
        "name",
        "duplicate key",
        "name: SmartPal6",
    ),
    ("yaml", "name: SmartPal5", "name: [SmartPal5", "(document)", "not valid YAML", None),
]


def _line_of(text: str, fragment: str) -> int:
    index = text.index(fragment)
    return text.count("\n", 0, index) + 1


@pytest.mark.parametrize(
    ("old", "new", "key", "words", "marker"),
    [pytest.param(*case[1:], id=case[0]) for case in CASES],
)
def test_a_bad_key_is_named_with_its_file_and_line(
    tmp_path: Path, old: str, new: str, key: str, words: str, marker: str | None
) -> None:
    assert ORIGINAL.count(old) >= 1
    text = ORIGINAL.replace(old, new, 1)
    shutil.copy(DATA_DIR / "smartpal5.urdf", tmp_path / "smartpal5.urdf")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(RobotFileError) as caught:
        load_robot(path)
    error = caught.value
    assert error.file == path
    assert error.key == key, str(error)
    assert words in error.problem, str(error)
    if key != "(document)":
        fragment = marker if marker is not None else new.split("\n")[-1]
        assert error.line == _line_of(text, fragment), str(error)
    assert str(error).startswith(f"{path}:{error.line}: {key}: ")


def test_the_unchanged_file_loads(tmp_path: Path) -> None:
    shutil.copy(DATA_DIR / "smartpal5.urdf", tmp_path / "smartpal5.urdf")
    path = tmp_path / "good.yaml"
    path.write_text(ORIGINAL)
    assert load_robot(path).n_slots == 23


def test_an_unknown_name_lists_the_shipped_robots() -> None:
    with pytest.raises(RobotFileError, match="shipped robots: pr2, smartpal5"):
        load_robot("baxter")
