"""Serialized CDR of the loop's fixed-layout messages, packed and unpacked with `struct`.

The loop's messages are a std_msgs/Header followed by a fixed number of float64
(geometry_msgs PoseStamped: 7, TwistStamped and WrenchStamped: 6, Vector3Stamped: 3) or a bare
builtin_interfaces/Time (rosgraph_msgs/Clock). rclpy builds a Python message object
and converts it through C for every publish and every take (about 30 us per
message here, see `scripts/bench.sh`); a publisher also accepts the serialized
bytes (`publish_raw`) and a subscription created with ``raw=True`` hands them over
as they are, so the nodes pack and unpack the bytes themselves (about 1 us).

Layout (XCDR1 little endian, the encapsulation rmw_fastrtps writes): 4 bytes
encapsulation ``00 01 00 00``; then, aligned relative to the byte after it:
int32 sec, uint32 nanosec, uint32 length of frame_id including its NUL, the
characters and the NUL, padding to 8, the float64 values. The test
`tests/test_cdr.py` holds these bytes equal to rclpy's `serialize_message`.
"""

from __future__ import annotations

import struct
from typing import NamedTuple

NS_PER_S = 1_000_000_000
ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_HEADER = struct.Struct("<iII")  # sec, nanosec, frame_id length (at offset 4)
_CLOCK = struct.Struct("<4siI")
_DOUBLES = {n: struct.Struct(f"<{n}d") for n in (3, 6, 7)}


class Stamped(NamedTuple):
    """A decoded stamped message: stamp (ns), header.frame_id, the float64 fields in message order."""

    t_ns: int
    frame: str
    v: tuple


_encoders: dict = {}


def _encoder(frame: str, n: int) -> struct.Struct:
    """The packer of a header with this frame_id followed by n float64 (cached per frame)."""
    key = (frame, n)
    enc = _encoders.get(key)
    if enc is None:
        name = frame.encode() + b"\x00"
        pad = -(12 + len(name)) % 8  # the doubles align to 8 from the byte after the encapsulation
        enc = _encoders[key] = struct.Struct(f"<4siII{len(name)}s{pad}x{n}d")
    return enc


_frame_bytes: dict = {}


def encode(t_ns: int, frame: str, values) -> bytes:
    """Serialized CDR of a header (stamp ``t_ns``, ``frame``) followed by ``values`` as float64."""
    name = _frame_bytes.get(frame)
    if name is None:
        name = _frame_bytes[frame] = frame.encode() + b"\x00"
    sec, nsec = divmod(t_ns, NS_PER_S)
    return _encoder(frame, len(values)).pack(ENCAPSULATION, sec, nsec, len(name), name, *values)


def decode(data: bytes, n: int) -> Stamped:
    """The stamp, frame and ``n`` float64 of a serialized stamped message."""
    sec, nsec, length = _HEADER.unpack_from(data, 4)
    end = 16 + length
    frame = data[16 : end - 1].decode()
    offset = end + (-(end - 4) % 8)
    return Stamped(sec * NS_PER_S + nsec, frame, _DOUBLES[n].unpack_from(data, offset))


def decode_pose(data: bytes) -> Stamped:
    """geometry_msgs/PoseStamped: v = (px, py, pz, qx, qy, qz, qw)."""
    return decode(data, 7)


def decode_vector6(data: bytes) -> Stamped:
    """TwistStamped (linear xyz, angular xyz) or WrenchStamped (force xyz, torque xyz)."""
    return decode(data, 6)


def encode_clock(t_ns: int) -> bytes:
    """Serialized rosgraph_msgs/Clock."""
    sec, nsec = divmod(t_ns, NS_PER_S)
    return _CLOCK.pack(ENCAPSULATION, sec, nsec)


def stamp_ns(data: bytes) -> int:
    """The time (ns) a serialized message starts with: a Clock's, or its header's stamp."""
    _, sec, nsec = _CLOCK.unpack_from(data)
    return sec * NS_PER_S + nsec


decode_clock = stamp_ns  # rosgraph_msgs/Clock is that Time alone

# types whose first field is a sequence of stamped messages: their time is the first element's
_SEQUENCE_OF_STAMPED = frozenset({"visualization_msgs/msg/MarkerArray"})
_TIME = struct.Struct("<iI")


def log_time_ns(type_name: str, data: bytes) -> int | None:
    """The time a serialized little-endian message carries: its header's stamp, a Clock's value,
    or (a MarkerArray) its first marker's stamp; None when it has none (an empty array, or not
    little-endian CDR)."""
    if len(data) < 12 or data[1] != 0x01:
        return None
    if type_name in _SEQUENCE_OF_STAMPED:
        if len(data) < 16 or struct.unpack_from("<I", data, 4)[0] == 0:
            return None
        sec, nsec = _TIME.unpack_from(data, 8)
    else:
        sec, nsec = _TIME.unpack_from(data, 4)
    return sec * NS_PER_S + nsec


# ---------------------------------------------------------------- diagnostic_msgs/DiagnosticArray
# header; uint32 count of DiagnosticStatus; each: octet level, string name, string message,
# string hardware_id, uint32 count of KeyValue, each: string key, string value. Strings and
# counts align to 4 (from the byte after the encapsulation); the level is a single byte.
_U32 = struct.Struct("<I")


def _put_string(out: bytearray, text: str) -> None:
    out += bytes(-(len(out) - 4) % 4)
    raw = text.encode()
    out += _U32.pack(len(raw) + 1)
    out += raw
    out += b"\x00"


def encode_diagnostics(
    t_ns: int, name: str, values: dict, level: int = 0, message: str = "", hardware_id: str = "usvuav", frame: str = ""
) -> bytes:
    """Serialized DiagnosticArray with one DiagnosticStatus whose key-values are ``values``
    (already strings)."""
    sec, nsec = divmod(t_ns, NS_PER_S)
    out = bytearray(ENCAPSULATION)
    out += _HEADER.pack(sec, nsec, 0)[:8]
    _put_string(out, frame)
    out += bytes(-(len(out) - 4) % 4)
    out += _U32.pack(1)
    out.append(level)
    _put_string(out, name)
    _put_string(out, message)
    _put_string(out, hardware_id)
    out += bytes(-(len(out) - 4) % 4)
    out += _U32.pack(len(values))
    for k, v in values.items():
        _put_string(out, k)
        _put_string(out, v)
    out += bytes(-len(out) % 4)  # as DDS delivers it: the payload padded to a multiple of 4
    return bytes(out)


def _get_string(data: bytes, pos: int) -> tuple[str, int]:
    pos += -(pos - 4) % 4
    (n,) = _U32.unpack_from(data, pos)
    return data[pos + 4 : pos + 3 + n].decode(), pos + 4 + n


def decode_statuses(data: bytes) -> tuple[int, list]:
    """(stamp ns, [(name, key-values), ...]) of every DiagnosticStatus of a serialized
    DiagnosticArray."""
    sec, nsec = _HEADER.unpack_from(data, 4)[:2]
    _, pos = _get_string(data, 12)  # header.frame_id
    pos += -(pos - 4) % 4
    (count,) = _U32.unpack_from(data, pos)
    pos += 4
    statuses = []
    for _ in range(count):
        pos += 1  # level
        name, pos = _get_string(data, pos)
        _, pos = _get_string(data, pos)  # message
        _, pos = _get_string(data, pos)  # hardware_id
        pos += -(pos - 4) % 4
        (n,) = _U32.unpack_from(data, pos)
        pos += 4
        values = {}
        for _ in range(n):
            k, pos = _get_string(data, pos)
            values[k], pos = _get_string(data, pos)
        statuses.append((name, values))
    return sec * NS_PER_S + nsec, statuses


def decode_diagnostics(data: bytes) -> tuple[int, str, dict]:
    """(stamp ns, name, key-values) of the first DiagnosticStatus of a serialized
    DiagnosticArray (name "" and no values when it has none): what the nodes publish."""
    t_ns, statuses = decode_statuses(data)
    name, values = statuses[0] if statuses else ("", {})
    return t_ns, name, values
