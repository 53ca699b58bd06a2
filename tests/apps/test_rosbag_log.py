"""The run log is a rosbag2 file: read with the ``rosbags`` library (``AnyReader``), every
channel listed with its ROS 2 name and type, every message deserialised, the values those the
run wrote on its ports (recorded independently, in memory, while it ran)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from redundancy.apps.report.mcap_log import McapLog
from redundancy.apps.session import RunOptions, run_scenario
from redundancy.rtc import ExecutionContext, System

ROS_NAME = re.compile(r"^(/[A-Za-z_][A-Za-z0-9_]*)+$")
FLOAT64_MULTIARRAY = "std_msgs/msg/Float64MultiArray"
STRING = "std_msgs/msg/String"


class PortRecorder:
    """Every value written on every out-port, per step (as the log should have it)."""

    def __init__(self, system: System) -> None:
        self.ports = [p for c in system.components for p in c.out_ports.values()]
        self.seen = {p.full_name: p.write_count for p in self.ports}
        self.values: dict[str, list[tuple[int, tuple[float, ...]]]] = {}

    def __call__(self, now: float) -> None:
        for port in self.ports:
            if port.write_count == self.seen[port.full_name] or port.last is None:
                continue
            self.seen[port.full_name] = port.write_count
            stamp = max(0, round(port.last.stamp * 1e9))
            topic = "/" + port.full_name.replace(".", "/")
            self.values.setdefault(topic, []).append((stamp, tuple(port.last.value.data)))


@pytest.fixture(scope="module")
def recorded_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, PortRecorder, Any]:
    out = tmp_path_factory.mktemp("rosbag")
    recorders: list[PortRecorder] = []

    def setup(system: System, context: ExecutionContext) -> None:
        recorders.append(PortRecorder(system))
        context.add_step_listener(recorders[0])

    result = run_scenario(
        RunOptions("short", out, video=False, plots=False, progress=False, setup=setup),
        echo=lambda line: None,
    )
    assert result.status == 0, result.summary
    return out / "log.mcap", recorders[0], result


def test_rosbags_lists_every_channel_with_its_ros2_name_and_type(
    recorded_run: tuple[Path, PortRecorder, Any],
) -> None:
    path, recorder, _ = recorded_run
    with AnyReader([path]) as reader:  # raises "Profile is not ros2" on a plain MCAP file
        topics = {c.topic: c.msgtype for c in reader.connections}
        for connection in reader.connections:
            assert connection.ext.serialization_format == "cdr"
            assert connection.ext.offered_qos_profiles, connection.topic  # rosbag2's QoS key
    assert all(ROS_NAME.match(t) for t in topics), sorted(topics)
    expected = {"/" + p.full_name.replace(".", "/"): FLOAT64_MULTIARRAY for p in recorder.ports}
    expected["/Planner/phase"] = STRING
    assert topics == expected
    assert "/RedundancySolutionCore/q_ref_out" in topics


def test_rosbags_deserialises_every_message_to_the_values_the_run_wrote(
    recorded_run: tuple[Path, PortRecorder, Any],
) -> None:
    path, recorder, result = recorded_run
    read: dict[str, list[tuple[int, tuple[float, ...]]]] = {}
    phases: list[dict[str, Any]] = []
    with AnyReader([path]) as reader:
        for connection, stamp, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            if connection.msgtype == STRING:
                phases.append(json.loads(message.data))
                continue
            assert message.layout.dim == [] and message.layout.data_offset == 0
            assert isinstance(message.data, np.ndarray) and message.data.dtype == np.float64
            read.setdefault(connection.topic, []).append((stamp, tuple(message.data.tolist())))
    assert read.keys() == recorder.values.keys()
    for topic, values in recorder.values.items():  # every stamp and value, bit for bit
        assert [t for t, _ in read[topic]] == [t for t, _ in values], topic
        got, wrote = np.array([v for _, v in read[topic]]), np.array([v for _, v in values])
        assert np.array_equal(got, wrote, equal_nan=True), topic  # state_out: NaN = none
    assert len(read["/RedundancySolutionCore/q_ref_out"]) == result.summary["steps"]
    assert [p["name"] for p in phases] == [p["name"] for p in result.summary["phases"]]


def test_topics_carry_the_namespace(tmp_path: Path) -> None:
    from redundancy.apps.report.mcap_log import ros_topic

    assert ros_topic("lab/robot1", "Planner", "phase") == "/lab/robot1/Planner/phase"
    assert ros_topic("", "Simulator", "q_cur_out") == "/Simulator/q_cur_out"
    with pytest.raises(ValueError, match="namespace"):
        McapLog(tmp_path / "log.mcap", None, namespace="1bad")
    assert not (tmp_path / "log.mcap").exists()
    with McapLog(tmp_path / "log.mcap", None, namespace="lab") as log:
        log.event("Planner", "phase", {"index": 0, "name": "ü"}, 0.5)
    with AnyReader([tmp_path / "log.mcap"]) as reader:
        ((connection, stamp, raw),) = list(reader.messages())
        assert connection.topic == "/lab/Planner/phase" and stamp == 500_000_000
        assert json.loads(reader.deserialize(raw, STRING).data) == {"index": 0, "name": "ü"}
