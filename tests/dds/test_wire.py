"""Topic names, wire types and codecs, without a DDS participant."""

from __future__ import annotations

import math
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from redundancy.components.config_codec import RedundancyConfigCodec
from redundancy.core.types import LimitValue, RedundantAxesMask, RedundantLimit, ReturnID, RightLeft
from redundancy.rtc import TimedDoubleSeq, UnknownOperationError
from redundancy.rtc.dds import (
    FLOAT64_MULTI_ARRAY,
    SHIPPED_CONFIG,
    TIMED_FLOAT64_MULTI_ARRAY,
    Float64MultiArray,
    MarshalError,
    MultiArrayLayout,
    Time,
    TimedFloat64MultiArray,
    apply_default_config,
    data_topic,
    make_config,
    reply_topic,
    request_topic,
    ros_name,
    service_codec,
)
from redundancy.rtc.dds.messages import from_time, to_time, value_codec
from redundancy.rtc.dds.naming import normalize_namespace
from redundancy.rtc.dds.services import CallStatus, JsonCodec


# ------------------------------------------------------------------------------ names
def test_topic_names_follow_ros2() -> None:
    assert data_topic("", "Planner", "plan_rarm_out") == "rt/Planner/plan_rarm_out"
    assert data_topic("/lab/robot1/", "Core", "q_ref_out") == "rt/lab/robot1/Core/q_ref_out"
    assert request_topic("sim", "Core", "toRedundancy") == "rq/sim/Core/toRedundancyRequest"
    assert reply_topic("sim", "Core", "toRedundancy") == "rr/sim/Core/toRedundancyReply"
    assert ros_name("rt/sim/A/x") == "/sim/A/x"
    assert ros_name("rq/sim/Core/toRedundancyRequest") == "/sim/Core/toRedundancy"
    assert ros_name("rr/Core/toRedundancyReply") == "/Core/toRedundancy"


@pytest.mark.parametrize("bad", ["a//b", "1abc", "a b", "a-b", "é"])
def test_bad_namespaces_are_refused(bad: str) -> None:
    with pytest.raises(ValueError, match="namespace"):
        normalize_namespace(bad)


# ------------------------------------------------------------------------------ config
def test_shipped_config_is_loopback_without_multicast() -> None:
    root = ET.parse(SHIPPED_CONFIG).getroot()
    ns = {"c": "https://cdds.io/config"}
    interfaces = root.findall(".//c:Interfaces/c:NetworkInterface", ns)
    assert [i.get("address") for i in interfaces] == ["127.0.0.1"]
    assert root.findtext(".//c:General/c:AllowMulticast", namespaces=ns) == "false"
    assert [p.get("Address") for p in root.findall(".//c:Peers/c:Peer", ns)] == ["127.0.0.1"]
    assert root.findtext(".//c:ParticipantIndex", namespaces=ns) == "auto"


def test_default_config_respects_the_user() -> None:
    env: dict[str, str] = {}
    assert apply_default_config(env) == SHIPPED_CONFIG.as_uri() == env["CYCLONEDDS_URI"]
    mine = {"CYCLONEDDS_URI": "file:///etc/mine.xml"}
    assert apply_default_config(mine) == "file:///etc/mine.xml"
    chosen = {"REDUNDANCY_DDS_INTERFACE": "eth0", "REDUNDANCY_DDS_PEERS": "10.0.0.2, robot"}
    text = apply_default_config(chosen)
    assert '<NetworkInterface name="eth0"/>' in text
    assert "<AllowMulticast>false</AllowMulticast>" in text
    assert '<Peer Address="10.0.0.2"/><Peer Address="robot"/>' in text
    lan = apply_default_config({"REDUNDANCY_DDS_INTERFACE": "192.168.1.20"})
    assert '<NetworkInterface address="192.168.1.20"/>' in lan
    assert "<AllowMulticast>true</AllowMulticast>" in lan and "<Peers>" not in lan
    ET.fromstring(make_config())  # well-formed


# ------------------------------------------------------------------------------ data
def test_wire_type_names() -> None:
    assert Float64MultiArray.__idl_typename__ == FLOAT64_MULTI_ARRAY
    assert FLOAT64_MULTI_ARRAY == "std_msgs::msg::dds_::Float64MultiArray_"
    assert TimedFloat64MultiArray.__idl_typename__ == TIMED_FLOAT64_MULTI_ARRAY
    assert Time.__idl_typename__ == "builtin_interfaces::msg::dds_::Time_"


def test_float64_multi_array_is_ros2_cdr() -> None:
    """The bytes ROS 2 (rmw_cyclonedds, plain CDR little-endian) writes for
    ``Float64MultiArray(layout=MultiArrayLayout(dim=[], data_offset=0), data=[1.5, -2.0])``."""
    wire = Float64MultiArray(MultiArrayLayout([], 0), [1.5, -2.0]).serialize()
    expected = (
        b"\x00\x01\x00\x00"  # encapsulation: CDR_LE
        + struct.pack("<II", 0, 0)  # dim: length 0; data_offset
        + struct.pack("<I", 2)  # data: length 2
        + b"\x00" * 4  # padding to 8 for double (relative to the CDR body)
        + struct.pack("<dd", 1.5, -2.0)
    )
    assert wire == expected


def test_stamps_to_the_nanosecond() -> None:
    assert to_time(-1.7) == Time(-2, 300_000_000)
    assert to_time(1.7) == Time(1, 700_000_000)
    assert to_time(2.9999999999) == Time(3, 0)
    for t in (0.0, 12.5, 0.01, 1e-9, 123456.789012345, -0.25):
        assert abs(from_time(to_time(t)) - t) <= 1e-9
    with pytest.raises(ValueError):
        to_time(math.nan)
    with pytest.raises(ValueError):
        to_time(3e9)


@pytest.mark.parametrize("timed", [False, True])
def test_value_codecs_round_trip(timed: bool) -> None:
    seq = value_codec(TimedDoubleSeq)
    assert seq is not None
    msg = seq.to_message(TimedDoubleSeq(4.25, [math.pi, -0.0, 1e308]), 4.25, timed)
    value, stamp = seq.from_message(msg, received=9.0)
    assert value.data == (math.pi, -0.0, 1e308)
    assert (value.tm, stamp) == ((4.25, 4.25) if timed else (9.0, 9.0))
    matrix = value_codec(np.ndarray)
    assert matrix is not None
    array = np.arange(24.0).reshape(2, 3, 4)
    msg = matrix.to_message(array, 0.0, timed)
    assert [(d.size, d.stride) for d in msg.layout.dim] == [(2, 24), (3, 12), (4, 4)]
    back, _ = matrix.from_message(msg, 0.0)
    np.testing.assert_array_equal(back, array)
    assert value_codec(dict) is None


# ------------------------------------------------------------------------------ services
MASK = RedundantAxesMask(right_elbow=False, lumbar_rx=False, vehicle_theta=False)
LIMIT = RedundantLimit(
    *(LimitValue(upper=math.pi * k, lower=-math.e * k - 1e-12) for k in range(1, 9))
)
OFFSET = [[1.0, 0.0, 0.0, 0.1], [0.0, 1.0, 0.0, -12.345678901234567], [0.0, 0.0, 1.0, 1e-7]]

CALLS = [
    ("resetOriginalFrame", (), ()),
    ("select_mode", (2, RightLeft.DUAL, True), (2, RightLeft.DUAL, True)),
    ("selectMode", (0, RightLeft.RIGHT, False), (0, RightLeft.RIGHT, False)),
    ("selectRedundancy", (MASK,), (MASK,)),
    ("set_control_point_offset", (RightLeft.LEFT, np.array(OFFSET)), (RightLeft.LEFT, OFFSET)),
    ("setRedundantAxesLimit", (LIMIT,), (LIMIT,)),
]


@pytest.mark.parametrize(("operation", "args", "expected"), CALLS)
def test_redundancy_config_requests_round_trip(
    operation: str, args: tuple[object, ...], expected: tuple[object, ...]
) -> None:
    codec = service_codec("RedundancyConfig")
    assert isinstance(codec, RedundancyConfigCodec)
    message = codec.encode_request(7, 42, operation, args, {})
    wire = type(message).deserialize(message.serialize())
    call = codec.decode_request(wire)
    assert (wire.guid, wire.seq) == (7, 42)
    assert call.operation == codec.wire_operation(operation)
    assert call.args == expected
    assert [type(a) for a in call.args] == [type(e) for e in expected]


def test_a_received_request_names_an_operation_of_the_interface_and_a_right_left() -> None:
    from redundancy.components.config_codec import RedundancyConfigRequest

    codec = RedundancyConfigCodec()
    for name in ["execute", "service_state", "", "select_mode_x"]:  # no other method
        with pytest.raises(UnknownOperationError, match="no operation"):
            codec.decode_request(RedundancyConfigRequest(operation=name))
    seven = RedundancyConfigRequest(operation="selectMode")
    seven.type = 7  # type: ignore[assignment]  # what a foreign writer could send
    with pytest.raises(ValueError, match="no RightLeft"):
        codec.decode_request(seven)


def test_keyword_arguments_and_replies() -> None:
    codec = RedundancyConfigCodec()
    message = codec.encode_request(
        1, 1, "select_mode", (1,), {"type": 1, "is_hold_other_arm": True}
    )
    assert codec.decode_request(message).args == (1, RightLeft.LEFT, True)
    reply = codec.encode_reply(1, 1, CallStatus.OK, "", ReturnID(5, "lower 3 > upper 2 ✓"))
    wire = type(reply).deserialize(reply.serialize())
    assert codec.decode_reply(wire) == (0, "", ReturnID(5, "lower 3 > upper 2 ✓"))
    with pytest.raises(MarshalError, match="ReturnID"):
        codec.encode_reply(1, 1, CallStatus.OK, "", None)


@pytest.mark.parametrize(
    ("operation", "args", "match"),
    [
        ("selectMode", (0, 7, False), "RightLeft"),
        ("selectMode", (70000, 0, False), "short"),
        ("selectMode", (0.5, 0, False), "integer"),
        ("selectMode", (0, 0, 1), "boolean"),
        ("selectMode", (0, 0), "misses"),
        ("selectRedundancy", (["rightElbow"],), "RedundantAxesMask"),
        ("selectRedundancy", ({"rightElbow": "yes"},), "boolean"),
        ("setRedundantAxesLimit", ({"torso_lift": 5.0},), "lower, upper"),
        ("setControlPointOffset", (0, np.eye(4)), "3×4"),
        ("setRedundantAxesLimit", ("wide",), "RedundantLimit"),
        ("resetOriginalFrame", (1,), "takes 0"),
    ],
)
def test_arguments_that_do_not_fit_are_refused(
    operation: str, args: tuple[object, ...], match: str
) -> None:
    with pytest.raises(MarshalError, match=match):
        RedundancyConfigCodec().encode_request(1, 1, operation, args, {})


def test_unknown_operations_and_json_codec() -> None:
    with pytest.raises(UnknownOperationError, match="selectMode"):
        RedundancyConfigCodec().wire_operation("select_mod")
    codec = service_codec("Calculator")
    assert isinstance(codec, JsonCodec)
    msg = codec.encode_request(3, 4, "scale", ([1.5, math.inf],), {"factor": np.float64(2.0)})
    call = codec.decode_request(type(msg).deserialize(msg.serialize()))
    assert call.args == ([1.5, math.inf],) and call.kwargs == {"factor": 2.0}
    with pytest.raises(MarshalError, match="JSON"):
        codec.encode_request(3, 5, "scale", (object(),), {})


def test_the_request_is_positionally_a_ros2_service_request() -> None:
    """The CDR of ``RedundancyConfig_Request_`` is that of the ROS 2 request defined in
    docs/dds.md (rmw_cyclonedds' header ``uint64 guid, int64 seq`` first, an IDL enum as a
    ``uint32``, the ``HgMatrix`` as ``float64[12]``, snake_case names), so a ROS 2 client built
    from that ``.srv`` file would interoperate."""
    from .ros2_types import Limit, Limits, Mask, NamedAxis, RosRequest

    codec = RedundancyConfigCodec()
    ours = codec.encode_request(2**63 + 5, 9, "setControlPointOffset", (1, OFFSET), {})
    ros = RosRequest(
        2**63 + 5,
        9,
        "setControlPointOffset",
        0,
        1,
        False,
        Mask(),
        [x for row in OFFSET for x in row],
        Limits(),
    )
    assert ours.serialize() == ros.serialize()
    limits = codec.encode_request(1, 2, "setRedundantAxesLimit", (LIMIT,), {})
    values = [Limit(v.upper, v.lower) for v in vars(LIMIT).values()]
    ros = RosRequest(
        1, 2, "setRedundantAxesLimit", 0, 0, False, Mask(), [0.0] * 12, Limits(*values)
    )
    assert limits.serialize() == ros.serialize()
    named = codec.encode_request(
        3, 4, "setRedundantAxesLimit", ({"torso_lift": (0.0, 350.0), "base_x": (-1e3, 1e3)},), {}
    )
    ros = RosRequest(
        3,
        4,
        "setRedundantAxesLimit",
        0,
        0,
        False,
        Mask(),
        [0.0] * 12,
        Limits(),
        True,
        [
            NamedAxis("torso_lift", False, Limit(350.0, 0.0)),
            NamedAxis("base_x", False, Limit(1e3, -1e3)),
        ],
    )
    assert named.serialize() == ros.serialize()
    mask = codec.encode_request(5, 6, "selectRedundancy", ({"torso_lift": True},), {})
    ros = RosRequest(
        5,
        6,
        "selectRedundancy",
        0,
        0,
        False,
        Mask(),
        [0.0] * 12,
        Limits(),
        True,
        [NamedAxis("torso_lift", True)],
    )
    assert mask.serialize() == ros.serialize()
