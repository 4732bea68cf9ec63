"""Reading a run's bag back into arrays (rosbags, no ROS needed)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def read_bag(path: Path, topics: list[str] | None = None) -> dict:
    """{topic: [(log_time_ns, msg), ...]} in log-time order, deserialised with rosbags."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict = {}
    with Reader(Path(path)) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            out.setdefault(conn.topic, []).append((t, store.deserialize_cdr(raw, conn.msgtype)))
    return out


def yaw_of(q) -> float:
    return float(np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)))


def stamp_ns(msg) -> int:
    st = msg.header.stamp
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def poses(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [x, y, yaw] of PoseStamped messages."""
    t = np.array([stamp_ns(m) for _, m in msgs], dtype=np.int64)
    a = np.array([[m.pose.position.x, m.pose.position.y, yaw_of(m.pose.orientation)] for _, m in msgs])
    return t, a.reshape(-1, 3)


def wrenches(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [force.x, torque.z] of WrenchStamped messages."""
    t = np.array([stamp_ns(m) for _, m in msgs], dtype=np.int64)
    a = np.array([[m.wrench.force.x, m.wrench.torque.z] for _, m in msgs])
    return t, a.reshape(-1, 2)


def diagnostics(msgs, name: str) -> list[tuple[int, dict]]:
    """[(stamp, {key: value}), ...] of the DiagnosticStatus called ``name``."""
    out = []
    for _, m in msgs:
        for st in m.status:
            if st.name == name:
                out.append((stamp_ns(m), {kv.key: kv.value for kv in st.values}))
    return out


def poses3d(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [x, y, z, phi, theta, psi] of PoseStamped messages."""
    from usvuav_msgs_py.frames import quaternion_to_euler

    t = np.array([stamp_ns(m) for _, m in msgs], dtype=np.int64)
    rows = []
    for _, m in msgs:
        p, o = m.pose.position, m.pose.orientation
        rows.append([p.x, p.y, p.z, *quaternion_to_euler(o.x, o.y, o.z, o.w)])
    return t, np.array(rows).reshape(-1, 6)


def uav_wrenches(msgs) -> tuple[np.ndarray, np.ndarray]:
    """stamps [ns], array [F_f, tau_phi, tau_theta, tau_psi] of WrenchStamped messages."""
    t = np.array([stamp_ns(m) for _, m in msgs], dtype=np.int64)
    a = np.array([[m.wrench.force.z, m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for _, m in msgs])
    return t, a.reshape(-1, 4)
