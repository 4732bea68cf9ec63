"""The only place that packs and unpacks geometry_msgs (REP-103: x forward, y left, z up;
map x east, y north; yaw counter-clockwise from the map x axis, as the paper's eq (1))."""
from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rosgraph_msgs.msg import Clock

NS_PER_S = 1_000_000_000


def stamp_from_ns(t_ns: int) -> Time:
    return Time(sec=int(t_ns // NS_PER_S), nanosec=int(t_ns % NS_PER_S))


def stamp_to_ns(stamp) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def clock_msg(t_ns: int) -> Clock:
    return Clock(clock=stamp_from_ns(t_ns))


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by yaw about z."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)


def quaternion_to_yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def planar_pose(t_ns: int, x: float, y: float, yaw: float, frame: str) -> PoseStamped:
    m = PoseStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = yaw_to_quaternion(yaw)
    return m


def planar_twist(t_ns: int, u: float, v: float, r: float, frame: str) -> TwistStamped:
    m = TwistStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.twist.linear.x, m.twist.linear.y = float(u), float(v)
    m.twist.angular.z = float(r)
    return m


def unpack_planar_pose(m: PoseStamped) -> tuple[float, float, float]:
    """(x, y, yaw) of a planar pose."""
    p = m.pose.position
    return p.x, p.y, quaternion_to_yaw(m.pose.orientation)


def unpack_planar_twist(m: TwistStamped) -> tuple[float, float, float]:
    """(u, v, r) of a planar body twist."""
    return m.twist.linear.x, m.twist.linear.y, m.twist.angular.z


def ship_wrench(t_ns: int, tau_u: float, tau_r: float, frame: str) -> WrenchStamped:
    """Ship actuator command: surge force tau_u [N] on force.x, yaw moment tau_r [N m] on torque.z."""
    m = WrenchStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.wrench.force.x = float(tau_u)
    m.wrench.torque.z = float(tau_r)
    return m


def unpack_ship_wrench(m: WrenchStamped) -> tuple[float, float]:
    return m.wrench.force.x, m.wrench.torque.z


def is_finite_msg(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def diagnostic_array(t_ns: int, name: str, values: dict, level: int = 0, message: str = "") -> DiagnosticArray:
    """One DiagnosticStatus with key-value pairs (values formatted with repr for floats)."""
    arr = DiagnosticArray()
    arr.header.stamp = stamp_from_ns(t_ns)
    st = DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id="usvuav")
    st.values = [KeyValue(key=str(k), value=(repr(v) if isinstance(v, float) else str(v))) for k, v in values.items()]
    arr.status = [st]
    return arr


def diagnostic_values(arr: DiagnosticArray) -> dict:
    """Key-values of the first status as a dict of strings."""
    if not arr.status:
        return {}
    return {kv.key: kv.value for kv in arr.status[0].values}
