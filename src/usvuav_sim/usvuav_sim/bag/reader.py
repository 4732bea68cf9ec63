"""Reading a run's bag back into arrays (rosbags, no ROS needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_bag(path: Path, topics: list[str] | None = None, decoded: bool = False) -> dict:
    """{topic: [(log_time_ns, msg), ...]} in log-time order.

    By default each msg is a rosbags message object. With ``decoded=True`` the loop's
    types come through `usvuav_msgs_py.cdr` instead (about ten times faster): a
    `cdr.Stamped` for PoseStamped, TwistStamped and WrenchStamped, the time (ns) for a
    Clock, ``(stamp ns, [(name, {key: value}), ...])`` for a DiagnosticArray; other
    types stay rosbags objects. The functions below take the decoded form."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    from usvuav_msgs_py import cdr

    decoders = (
        {
            "geometry_msgs/msg/PoseStamped": cdr.decode_pose,
            "geometry_msgs/msg/TwistStamped": cdr.decode_vector6,
            "geometry_msgs/msg/WrenchStamped": cdr.decode_vector6,
            "rosgraph_msgs/msg/Clock": cdr.decode_clock,
            "diagnostic_msgs/msg/DiagnosticArray": cdr.decode_statuses,
        }
        if decoded
        else {}
    )
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict = {}
    with Reader(Path(path)) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            dec = decoders.get(conn.msgtype)
            if dec is None:
                msg = store.deserialize_cdr(raw, conn.msgtype)
            else:
                if raw[1] != 0x01:  # big-endian CDR (a bag from elsewhere): re-serialise little-endian
                    raw = store.serialize_cdr(store.deserialize_cdr(raw, conn.msgtype), conn.msgtype)
                msg = dec(raw)
            out.setdefault(conn.topic, []).append((t, msg))
    return out


def stamp_ns(msg) -> int:
    """Stamp of a rosbags message object with a header."""
    st = msg.header.stamp
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def _stamps(msgs) -> np.ndarray:
    if msgs and not isinstance(msgs[0][1], tuple):
        raise TypeError("bagio: these functions take the messages of read_bag(..., decoded=True)")
    return np.array([m.t_ns for _, m in msgs], dtype=np.int64)


def poses(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [x, y, yaw] of decoded PoseStamped messages."""
    from usvuav_msgs_py.conversions import unpack_planar_pose

    return _stamps(msgs), np.array([unpack_planar_pose(m) for _, m in msgs]).reshape(-1, 3)


def twists(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [u, v, r] (linear.x, linear.y, angular.z) of decoded TwistStamped messages."""
    return _stamps(msgs), np.array([(m.v[0], m.v[1], m.v[5]) for _, m in msgs]).reshape(-1, 3)


def wrenches(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [force.x, torque.z] of decoded WrenchStamped messages."""
    return _stamps(msgs), np.array([(m.v[0], m.v[5]) for _, m in msgs]).reshape(-1, 2)


def diagnostics(msgs, name: str) -> list[tuple[int, dict]]:
    """[(stamp, {key: value}), ...] of the statuses called ``name`` in decoded DiagnosticArrays."""
    return [(t, values) for _, (t, statuses) in msgs for n, values in statuses if n == name]


def poses3d(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [x, y, z, phi, theta, psi] of decoded PoseStamped messages."""
    from usvuav_msgs_py.conversions import unpack_uav_pose

    return _stamps(msgs), np.array([unpack_uav_pose(m) for _, m in msgs]).reshape(-1, 6)


def uav_wrenches(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [F_f, tau_phi, tau_theta, tau_psi] of decoded WrenchStamped messages."""
    return _stamps(msgs), np.array([(m.v[2], m.v[3], m.v[4], m.v[5]) for _, m in msgs]).reshape(-1, 4)
