"""UAV controller node: UAV state + LVA reference (stamped t_k) -> /uav/cmd_raw (F_f and three torques)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.node import Node

from usvuav_guidance.lvs import desired_heading
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import qos, topics
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.sync import StampSync

from .uav_controller import UavController, UavControllerParams


@dataclass(frozen=True)
class LvaReference:
    """Reference of the UAV position loop: LVA position and earth-frame velocity, heading, yaw rate."""

    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float
    psi: float
    r: float


def heading_reference(ref: LvaReference, x_a: float, y_a: float, los_distance: float) -> float:
    """psi_ad of eq (15), the line of sight to the LVA, while the UAV is farther than
    ``los_distance`` from it; closer, the line of sight is ill-defined and the LVA's
    own heading psi_al is used."""
    if math.hypot(ref.x - x_a, ref.y - y_a) > los_distance:
        return desired_heading(ref.x, ref.y, x_a, y_a)
    return ref.psi


def unpack_lva(pose: PoseStamped, twist: TwistStamped) -> LvaReference:
    x, y, z, _, _, psi = cv.unpack_uav_pose(pose)
    lin = twist.twist.linear
    c, s = math.cos(psi), math.sin(psi)
    return LvaReference(x, y, z, c * lin.x - s * lin.y, s * lin.x + c * lin.y, lin.z, psi, twist.twist.angular.z)


class UavControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("uav_controller", **kwargs)
        p = self.cfg = declare_validated(self, "uav_controller")
        self.dt = p["control_period_s"]
        self.controller = UavController(UavControllerParams.from_config(p))
        self.sync = StampSync(("pose", "twist", "ref_pose", "ref_twist"))
        self.get_logger().info("adaptive state initialised from the configuration (Gamma_hat(0), lambda_hat(0), "
                               "DSC filters at their first alpha)")
        self.pub_cmd = self.create_publisher(WrenchStamped, topics.UAV_CMD_RAW, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.hygiene = Hygiene(self.get_logger(), self._publish_hygiene)
        for slot, mtype, topic, frame in (
                ("pose", PoseStamped, topics.UAV_POSE, topics.MAP_FRAME),
                ("twist", TwistStamped, topics.UAV_TWIST, topics.UAV_FRAME),
                ("ref_pose", PoseStamped, topics.UAV_REF_POSE, topics.MAP_FRAME),
                ("ref_twist", TwistStamped, topics.UAV_REF_TWIST, topics.LVA_FRAME)):
            self.create_subscription(mtype, topic, self._make_cb(slot, frame), qos.LOOP)

    def _publish_hygiene(self) -> None:
        self.pub_diag.publish(cv.diagnostic_array(max(self.sync.last_done, 0), "uav_controller", self.hygiene.values()))

    def _now(self):
        """The step this node is at; unknown before its first command (e.g. when respawned mid-run)."""
        return self.sync.last_done + 1 if self.sync.last_done >= 0 else None

    def _make_cb(self, slot, frame):
        def cb(msg):
            t = cv.stamp_to_ns(msg.header.stamp)
            if "pose" in slot:
                p, o = msg.pose.position, msg.pose.orientation
                values = (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
            else:
                lin, ang = msg.twist.linear, msg.twist.angular
                values = (lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
            if not self.hygiene.ok(slot, values, msg.header.frame_id, frame, t, self._now()):
                return
            done = self.sync.put(slot, t, msg)
            if done is not None:
                self._compute(*done)
        return cb

    def _compute(self, t: int, m: dict) -> None:
        if self.sync.newest("pose") > t:
            return  # history replayed to a (re)started node: only the current step needs a command
        state = cv.unpack_uav_state(m["pose"], m["twist"])
        ref = unpack_lva(m["ref_pose"], m["ref_twist"])
        if not self.hygiene.ok("state/reference", (*state, ref.x, ref.y, ref.z, ref.vx, ref.vy, ref.vz, ref.psi)):
            return
        psi_ref = heading_reference(ref, state[0], state[1], self.cfg["psi_los_distance_m"])
        f_f, t_phi, t_theta, t_psi = self.controller.compute(state, ref, psi_ref, self.dt)
        self.pub_cmd.publish(cv.uav_wrench(t, f_f, t_phi, t_theta, t_psi, topics.UAV_FRAME))


main = main_for(UavControllerNode)

if __name__ == "__main__":
    main()
