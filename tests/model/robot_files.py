"""Robot files the model tests write: a synthetic fixed-base robot (a pair of 6-joint arms on a
3-axis torso, its URDF generated here) and helpers to write variants of shipped files."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from redundancy.model.loader import DATA_DIR

__all__ = ["SYNTHETIC_URDF", "shipped_document", "synthetic_robot", "write_robot"]


def _link(name: str) -> str:
    return (
        f'  <link name="{name}"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>\n'
    )


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, axis: str) -> str:
    limit = '<limit lower="-2.5" upper="2.5" effort="10" velocity="1.5"/>'
    if kind == "prismatic":
        limit = '<limit lower="0" upper="0.4" effort="100" velocity="0.1"/>'
    return (
        f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}</joint>\n'
    )


def _synthetic_urdf() -> str:
    text = '<?xml version="1.0"?>\n<robot name="synthetic">\n' + _link("pedestal")
    chain = [
        ("torso_lift_joint", "prismatic", "0 0 0.5", "0 0 1"),
        ("torso_yaw_joint", "revolute", "0 0 0.1", "0 0 1"),
        ("torso_pitch_joint", "revolute", "0 0 0.1", "0 1 0"),
    ]
    parent = "pedestal"
    for name, kind, xyz, axis in chain:
        child = name.replace("_joint", "_link")
        text += _link(child) + _joint(name, kind, parent, child, xyz, axis)
        parent = child
    text += _link("chest") + _joint("chest_joint", "fixed", parent, "chest", "0 0 0.3", "1 0 0")
    arm = [("0 {y} 0", "0 0 1"), ("0 0 0", "0 1 0"), ("0.3 0 0", "0 1 0")]
    arm += [("0.1 0 0", "1 0 0"), ("0.2 0 0", "0 1 0"), ("0.05 0 0", "1 0 0")]
    for side, y in (("right", -0.2), ("left", 0.2)):
        parent = "chest"
        for i, (xyz, axis) in enumerate(arm, start=1):
            name = f"{side}_j{i}"
            text += _link(f"{name}_link")
            text += _joint(name, "revolute", parent, f"{name}_link", xyz.format(y=y), axis)
            parent = f"{name}_link"
        text += _link(f"{side}_hand")
        text += _joint(f"{side}_hand_joint", "fixed", parent, f"{side}_hand", "0.1 0 0", "1 0 0")
    return text + "</robot>\n"


SYNTHETIC_URDF = _synthetic_urdf()


def synthetic_robot() -> dict[str, Any]:
    """The synthetic robot's file: fixed base, 3 torso axes (lift, yaw, pitch), 6-joint arms
    with the swivel at J1, J3 and J5."""
    arms = {
        side: {
            "joints": [f"{side}_j{i}" for i in range(1, 7)],
            "hand": f"{side}_hand",
            "swivel": {"shoulder": f"{side}_j1", "elbow": f"{side}_j3", "wrist": f"{side}_j5"},
        }
        for side in ("right", "left")
    }
    bent = ((2, 0.3), (3, -1.2), (5, 0.8))
    home = {f"{side}_j{i}": v for side in ("right", "left") for i, v in bent}
    return {
        "format": 1,
        "name": "Synthetic",
        "urdf": "synthetic.urdf",
        "torso": [
            {"name": "lift", "joints": {"torso_lift_joint": 1}},
            {"name": "yaw", "joints": {"torso_yaw_joint": 1}},
            {"name": "pitch", "joints": {"torso_pitch_joint": 1}},
        ],
        "arms": arms,
        "trunk": {"frame": "chest", "down": [0, 0, -1]},
        "home": {"torso_lift_joint": 0.2, **home},
    }


def write_robot(directory: Path, doc: dict[str, Any], name: str = "robot.yaml") -> Path:
    """Write ``doc`` (and the synthetic URDF beside it) into ``directory``; the file's path."""
    (directory / "synthetic.urdf").write_text(SYNTHETIC_URDF)
    path = directory / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def shipped_document(name: str) -> dict[str, Any]:
    """A shipped robot file's document, its relative URDF path made absolute."""
    doc: dict[str, Any] = yaml.safe_load((DATA_DIR / f"{name}.yaml").read_text())
    if not str(doc["urdf"]).startswith("package://"):
        doc["urdf"] = str((DATA_DIR / doc["urdf"]).resolve())
    return doc
