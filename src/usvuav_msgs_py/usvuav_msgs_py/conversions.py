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


# ------------------------------------------------------------------ UAV (6 DOF)

def uav_pose(t_ns: int, x: float, y: float, z: float, phi: float, theta: float, psi: float,
             frame: str) -> PoseStamped:
    from .frames import euler_to_quaternion

    m = PoseStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = float(x), float(y), float(z)
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = euler_to_quaternion(phi, theta, psi)
    return m


def unpack_uav_pose(m: PoseStamped) -> tuple[float, float, float, float, float, float]:
    """(x, y, z, phi, theta, psi)."""
    from .frames import quaternion_to_euler

    p, o = m.pose.position, m.pose.orientation
    return (p.x, p.y, p.z, *quaternion_to_euler(o.x, o.y, o.z, o.w))


def uav_twist(t_ns: int, state, frame: str) -> TwistStamped:
    """Body-frame twist of a quadrotor state [x,y,z,phi,theta,psi, xd,yd,zd, phid,thetad,psid]."""
    from .frames import euler_rates_to_body_rates, rotation

    phi, theta, psi = state[3], state[4], state[5]
    v_body = rotation(phi, theta, psi).T @ [state[6], state[7], state[8]]
    p, q, r = euler_rates_to_body_rates(phi, theta, state[9], state[10], state[11])
    m = TwistStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.twist.linear.x, m.twist.linear.y, m.twist.linear.z = (float(v) for v in v_body)
    m.twist.angular.x, m.twist.angular.y, m.twist.angular.z = float(p), float(q), float(r)
    return m


def unpack_uav_state(pose: PoseStamped, twist: TwistStamped) -> list[float]:
    """Quadrotor state vector (map-frame velocity, Euler rates) from a pose and a body twist."""
    from .frames import body_rates_to_euler_rates, rotation

    x, y, z, phi, theta, psi = unpack_uav_pose(pose)
    lin, ang = twist.twist.linear, twist.twist.angular
    v = rotation(phi, theta, psi) @ [lin.x, lin.y, lin.z]
    rates = body_rates_to_euler_rates(phi, theta, ang.x, ang.y, ang.z)
    return [x, y, z, phi, theta, psi, float(v[0]), float(v[1]), float(v[2]), *rates]


def uav_wrench(t_ns: int, f_f: float, tau_phi: float, tau_theta: float, tau_psi: float, frame: str) -> WrenchStamped:
    """UAV command: total thrust F_f [N] on force.z (body), torques [N m] on torque.x/y/z."""
    m = WrenchStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.wrench.force.z = float(f_f)
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = float(tau_phi), float(tau_theta), float(tau_psi)
    return m


def unpack_uav_wrench(m: WrenchStamped) -> tuple[float, float, float, float]:
    w = m.wrench
    return w.force.z, w.torque.x, w.torque.y, w.torque.z


def ship_disturbance(t_ns: int, d, frame: str) -> WrenchStamped:
    """Ship loads [d_wu N, d_wv N, d_wr N m] as force.x, force.y, torque.z."""
    m = WrenchStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y = float(d[0]), float(d[1])
    m.wrench.torque.z = float(d[2])
    return m


def uav_disturbance(t_ns: int, d, frame: str) -> WrenchStamped:
    """UAV loads: force [N] on force.x/y/z, torques [N m] on torque.x/y/z."""
    m = WrenchStamped()
    m.header.stamp = stamp_from_ns(t_ns)
    m.header.frame_id = frame
    w = m.wrench
    w.force.x, w.force.y, w.force.z = float(d[0]), float(d[1]), float(d[2])
    w.torque.x, w.torque.y, w.torque.z = float(d[3]), float(d[4]), float(d[5])
    return m
