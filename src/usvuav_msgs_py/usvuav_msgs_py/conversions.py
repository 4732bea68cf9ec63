"""The only place that packs and unpacks the loop's messages (REP-103: x forward, y left,
z up; map x east, y north; yaw counter-clockwise from the map x axis, as the paper's eq (1)).

The geometry_msgs builders return serialized CDR (`cdr.py`), which a publisher of the
message type sends as it is; the unpackers take a `cdr.Stamped` (a raw subscription's
bytes through `cdr.decode_pose` / `cdr.decode_vector6`, or any message through
`stamped`)."""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import serialize_message

from . import cdr
from .cdr import NS_PER_S, Stamped
from .frames import (
    body_rates_to_euler_rates,
    body_to_map,
    euler_rates_to_body_rates,
    euler_to_quaternion,
    map_to_body,
    quaternion_to_euler,
)


def stamped(msg) -> Stamped:
    """A PoseStamped, TwistStamped or WrenchStamped message object as the nodes see it."""
    return cdr.decode(serialize_message(msg), 7 if isinstance(msg, PoseStamped) else 6)


def clock_msg(t_ns: int) -> bytes:
    """rosgraph_msgs/Clock at t_ns (serialized)."""
    return cdr.encode_clock(t_ns)


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by yaw about z."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def planar_pose(t_ns: int, x: float, y: float, yaw: float, frame: str) -> bytes:
    """PoseStamped of a planar pose (z = 0)."""
    return cdr.encode(t_ns, frame, (x, y, 0.0, *yaw_to_quaternion(yaw)))


def planar_twist(t_ns: int, u: float, v: float, r: float, frame: str, w: float = 0.0) -> bytes:
    """TwistStamped of a planar body twist (u, v, r); ``w`` on linear.z (the LVA's climb rate)."""
    return cdr.encode(t_ns, frame, (u, v, w, 0.0, 0.0, r))


def unpack_planar_pose(m: Stamped) -> tuple[float, float, float]:
    """(x, y, yaw) of a planar pose."""
    v = m.v
    return v[0], v[1], quaternion_to_yaw(v[3], v[4], v[5], v[6])


def unpack_planar_twist(m: Stamped) -> tuple[float, float, float]:
    """(u, v, r) of a planar body twist."""
    v = m.v
    return v[0], v[1], v[5]


def ship_wrench(t_ns: int, tau_u: float, tau_r: float, frame: str) -> bytes:
    """Ship actuator command: surge force tau_u [N] on force.x, yaw moment tau_r [N m] on torque.z."""
    return cdr.encode(t_ns, frame, (tau_u, 0.0, 0.0, 0.0, 0.0, tau_r))


def unpack_ship_wrench(m: Stamped) -> tuple[float, float]:
    return m.v[0], m.v[5]


def _diag_text(v) -> str:
    return repr(v) if isinstance(v, float) else str(v)


def diagnostic_array(t_ns: int, name: str, values: dict, level: int = 0, message: str = "") -> bytes:
    """DiagnosticArray with one DiagnosticStatus of key-value pairs (floats formatted with repr), serialized."""
    return cdr.encode_diagnostics(t_ns, name, {str(k): _diag_text(v) for k, v in values.items()}, level, message)


def diagnostic_values(arr: DiagnosticArray) -> dict:
    """Key-values of the first status as a dict of strings."""
    if not arr.status:
        return {}
    return {kv.key: kv.value for kv in arr.status[0].values}


# ------------------------------------------------------------------ UAV (6 DOF)


def uav_pose(t_ns: int, x: float, y: float, z: float, phi: float, theta: float, psi: float, frame: str) -> bytes:
    return cdr.encode(t_ns, frame, (x, y, z, *euler_to_quaternion(phi, theta, psi)))


def unpack_uav_pose(m: Stamped) -> tuple[float, float, float, float, float, float]:
    """(x, y, z, phi, theta, psi)."""
    v = m.v
    return (v[0], v[1], v[2], *quaternion_to_euler(v[3], v[4], v[5], v[6]))


def uav_twist(t_ns: int, state, frame: str) -> bytes:
    """Body-frame twist of a quadrotor state [x,y,z,phi,theta,psi, xd,yd,zd, phid,thetad,psid]."""
    phi, theta, psi = state[3], state[4], state[5]
    v_body = map_to_body(phi, theta, psi, (state[6], state[7], state[8]))
    return cdr.encode(t_ns, frame, (*v_body, *euler_rates_to_body_rates(phi, theta, state[9], state[10], state[11])))


def unpack_uav_state(pose: Stamped, twist: Stamped) -> list[float]:
    """Quadrotor state vector (map-frame velocity, Euler rates) from a pose and a body twist."""
    x, y, z, phi, theta, psi = unpack_uav_pose(pose)
    w = twist.v
    v = body_to_map(phi, theta, psi, w[:3])
    return [x, y, z, phi, theta, psi, *v, *body_rates_to_euler_rates(phi, theta, w[3], w[4], w[5])]


def uav_wrench(t_ns: int, f_f: float, tau_phi: float, tau_theta: float, tau_psi: float, frame: str) -> bytes:
    """UAV command: total thrust F_f [N] on force.z (body), torques [N m] on torque.x/y/z."""
    return cdr.encode(t_ns, frame, (0.0, 0.0, f_f, tau_phi, tau_theta, tau_psi))


def unpack_uav_wrench(m: Stamped) -> tuple[float, float, float, float]:
    v = m.v
    return v[2], v[3], v[4], v[5]


def ship_disturbance(t_ns: int, d, frame: str) -> bytes:
    """Ship loads [d_wu N, d_wv N, d_wr N m] as force.x, force.y, torque.z."""
    return cdr.encode(t_ns, frame, (float(d[0]), float(d[1]), 0.0, 0.0, 0.0, float(d[2])))


def uav_disturbance(t_ns: int, d, frame: str) -> bytes:
    """UAV loads: force [N] on force.x/y/z, torques [N m] on torque.x/y/z."""
    return cdr.encode(t_ns, frame, tuple(float(v) for v in d[:6]))


# ------------------------------------------------------------------ what the guidance plans (drawn)


def _time(t_ns: int):
    from builtin_interfaces.msg import Time

    return Time(sec=int(t_ns // NS_PER_S), nanosec=int(t_ns % NS_PER_S))


def _canonical(msg, type_name: str) -> bytes:
    """``msg`` serialized with zeroed alignment padding: rclpy's serializer leaves the padding
    bytes of nested messages uninitialised (two runs would record different bytes for the same
    message), so the bytes go once through rosbags' CDR codec, which writes zeros there; then
    zeros to a multiple of 4 bytes, as Fast DDS pads a payload on the wire (so a subscriber and an
    in-process tap record the same bytes)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    data = bytes(store.serialize_cdr(store.deserialize_cdr(serialize_message(msg), type_name), type_name))
    return data + b"\0" * (-len(data) % 4)


def nav_path(t_ns: int, points, frame: str) -> bytes:
    """nav_msgs/Path through ``points`` [(x, y)] (z = 0), each pose facing the next point, serialized."""
    from geometry_msgs.msg import Pose, Quaternion
    from nav_msgs.msg import Path

    msg = Path()
    msg.header.stamp, msg.header.frame_id = _time(t_ns), frame
    pts = [(float(x), float(y)) for x, y in points]
    for i, (x, y) in enumerate(pts):
        (x0, y0), (x1, y1) = (pts[i], pts[i + 1]) if i + 1 < len(pts) else (pts[i - 1], pts[i])
        qx, qy, qz, qw = yaw_to_quaternion(math.atan2(y1 - y0, x1 - x0))
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose = Pose()
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation = Quaternion(x=qx, y=qy, z=qz, w=qw)
        msg.poses.append(pose)
    return _canonical(msg, "nav_msgs/msg/Path")


def _marker(t_ns: int, frame: str, ns: str, kind: int, width: float, rgba):
    from visualization_msgs.msg import Marker

    m = Marker()
    m.header.stamp, m.header.frame_id = _time(t_ns), frame
    m.ns, m.id, m.type, m.action = ns, 0, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = m.scale.y = m.scale.z = float(width)
    m.color.r, m.color.g, m.color.b, m.color.a = (float(c) for c in rgba)
    m.frame_locked = False
    return m


def scene_markers(t_ns: int, waypoints, lines, frame: str, waypoint_size_m: float = 20.0) -> bytes:
    """visualization_msgs/MarkerArray of a planned scene, serialized: the waypoints (ns
    ``waypoints``, a sphere list) with labels W_1..W_n (ns ``waypoint_labels``), and each line
    (anything with ``name``, ``points`` [(x, y, z)], ``width_m``, ``rgba``) as a line strip."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray

    out = MarkerArray()
    if waypoints:
        m = _marker(t_ns, frame, "waypoints", Marker.SPHERE_LIST, waypoint_size_m, (0.9, 0.1, 0.1, 1.0))
        m.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in waypoints]
        out.markers.append(m)
        for i, (x, y) in enumerate(waypoints):
            label = _marker(
                t_ns, frame, "waypoint_labels", Marker.TEXT_VIEW_FACING, waypoint_size_m, (1.0, 1.0, 1.0, 1.0)
            )
            label.id, label.text = i, f"W{i + 1}"
            label.pose.position.x, label.pose.position.y, label.pose.position.z = (
                float(x),
                float(y),
                2 * waypoint_size_m,
            )
            out.markers.append(label)
    for line in lines:
        m = _marker(t_ns, frame, line.name, Marker.LINE_STRIP, line.width_m, line.rgba)
        m.points = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in line.points]
        out.markers.append(m)
    return _canonical(out, "visualization_msgs/msg/MarkerArray")
