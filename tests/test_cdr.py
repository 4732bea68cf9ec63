"""The struct-packed CDR of the loop's messages equals rclpy's serialization, both ways
(but for alignment padding, which Fast CDR leaves uninitialised)."""

import math

import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from usvuav_msgs_py import cdr

# frame lengths 0..9 cover every padding before the doubles
FRAMES = ["", "a", "ab", "map", "odom", "usv_b", "lvs_ref", "base_lnk", "uav_base_", "usv/base_link"]
STAMPS = [0, 1, 999_999_999, 1_000_000_000, 816_900_000_000, 2**31 * cdr.NS_PER_S - 1]


def same_bytes(ours: bytes, ref: bytes, frame: str) -> bool:
    """Equal outside the padding between frame_id's NUL and the first float64 (which must be zeros in ours)."""
    start = 16 + len(frame) + 1
    end = start + (-(start - 4) % 8)
    return (
        len(ours) == len(ref)
        and ours[:start] == ref[:start]
        and ours[end:] == ref[end:]
        and ours[start:end] == bytes(end - start)
    )


def _pose(t_ns, frame, v):
    m = PoseStamped()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, cdr.NS_PER_S)
    m.header.frame_id = frame
    p, o = m.pose.position, m.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = v
    return m


def _vector6(cls, t_ns, frame, v):
    m = cls()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, cdr.NS_PER_S)
    m.header.frame_id = frame
    a, b = (m.twist.linear, m.twist.angular) if cls is TwistStamped else (m.wrench.force, m.wrench.torque)
    a.x, a.y, a.z, b.x, b.y, b.z = v
    return m


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("t_ns", STAMPS)
def test_pose_bytes_equal_rclpy(frame, t_ns):
    v = (1.5, -2.25e3, 30.0, 0.0, 0.1, -0.2, math.sqrt(0.95))
    ref = serialize_message(_pose(t_ns, frame, v))
    assert same_bytes(cdr.encode(t_ns, frame, v), ref, frame)
    assert cdr.decode_pose(ref) == (t_ns, frame, v)


@pytest.mark.parametrize("cls", [TwistStamped, WrenchStamped])
@pytest.mark.parametrize("frame", FRAMES)
def test_vector6_bytes_equal_rclpy(cls, frame):
    v = (4.0, -0.5, 1e-9, -3e6, math.pi, 0.0)
    t_ns = 123_400_000_000
    ref = serialize_message(_vector6(cls, t_ns, frame, v))
    assert same_bytes(cdr.encode(t_ns, frame, v), ref, frame)
    assert cdr.decode_vector6(ref) == (t_ns, frame, v)
    back = deserialize_message(cdr.encode(t_ns, frame, v), cls)
    assert back.header.frame_id == frame and back.header.stamp.nanosec == t_ns % cdr.NS_PER_S


def test_non_finite_values_travel_unchanged():
    """The codec does not judge: NaN and inf reach the node's hygiene check as they were sent."""
    got = cdr.decode_vector6(cdr.encode(0, "usv_base_link", (math.nan, math.inf, -math.inf, 0, 0, 0))).v
    assert math.isnan(got[0]) and got[1] == math.inf and got[2] == -math.inf


@pytest.mark.parametrize("t_ns", STAMPS)
def test_clock_bytes_equal_rclpy(t_ns):
    m = Clock()
    m.clock.sec, m.clock.nanosec = divmod(t_ns, cdr.NS_PER_S)
    ref = serialize_message(m)
    assert cdr.encode_clock(t_ns) == ref
    assert cdr.decode_clock(ref) == t_ns


def _typed_diagnostics(t_ns, statuses, frame=""):
    """A DiagnosticArray message object: statuses = [(level, name, message, {key: value}), ...]."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    m = DiagnosticArray()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, cdr.NS_PER_S)
    m.header.frame_id = frame
    m.status = [
        DiagnosticStatus(
            level=bytes([lv]),
            name=n,
            message=msg,
            hardware_id="usvuav",
            values=[KeyValue(key=k, value=v) for k, v in kv.items()],
        )
        for lv, n, msg, kv in statuses
    ]
    return m


@pytest.mark.parametrize(
    "values",
    [
        {},
        {"finished": "False"},
        {"progress": "0.123456", "finished": "True", "lvs_distance_m": "12.5", "phase": "survey"},
        {"a" * k: "b" * (7 - k) for k in range(8)},
    ],
)
@pytest.mark.parametrize("name", ["", "guidance", "quantizer_channel"])
@pytest.mark.parametrize("level, message", [(0, ""), (2, "stale"), (3, "abc")])
def test_diagnostics_equal_rclpy(values, name, level, message):
    """Ours deserialises with rclpy to the message, rclpy's decodes with ours to the values
    (the bytes differ only in padding, which Fast CDR leaves uninitialised)."""
    from diagnostic_msgs.msg import DiagnosticArray

    t_ns = 816_800_000_001
    msg = _typed_diagnostics(t_ns, [(level, name, message, values)])
    ours = cdr.encode_diagnostics(t_ns, name, values, level=level, message=message)
    assert deserialize_message(ours, DiagnosticArray) == msg
    theirs = serialize_message(msg)
    assert len(ours) == len(theirs) + (-len(theirs) % 4)  # padded to 4, as DDS delivers it
    assert cdr.decode_diagnostics(serialize_message(msg)) == (t_ns, name, values)


@pytest.mark.parametrize("frame", ["", "a", "diag_frame"])
def test_diagnostics_from_elsewhere_every_status(frame):
    """A DiagnosticArray from another publisher: a header frame, several statuses."""
    statuses = [(0, "first", "", {"k": "v"}), (1, "plant", "warn", {"progress": "0.5", "x": ""}), (2, "", "", {})]
    data = serialize_message(_typed_diagnostics(7 * cdr.NS_PER_S + 5, statuses, frame))
    assert cdr.decode_statuses(data) == (7 * cdr.NS_PER_S + 5, [(n, kv) for _, n, _, kv in statuses])
    assert cdr.decode_diagnostics(data) == (7 * cdr.NS_PER_S + 5, "first", {"k": "v"})


def test_diagnostics_without_status():
    from diagnostic_msgs.msg import DiagnosticArray

    m = DiagnosticArray()
    m.header.stamp.sec = 3
    assert cdr.decode_diagnostics(serialize_message(m)) == (3 * cdr.NS_PER_S, "", {})
    assert cdr.decode_statuses(serialize_message(m)) == (3 * cdr.NS_PER_S, [])
