"""USV controller node: ship state + LVS reference (stamped t_k) -> /usv/cmd_raw (tau_u, tau_r)."""
from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.node import Node

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import qos, topics
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.sync import StampSync

from .usv_controller import UsvController, UsvControllerParams


class UsvControllerNode(Node):
    def __init__(self, **kwargs):
        super().__init__("usv_controller", **kwargs)
        p = self.cfg = declare_validated(self, "usv_controller")
        self.dt = p["control_period_s"]
        self.controller = UsvController(UsvControllerParams.from_config(p))
        self.sync = StampSync(("pose", "twist", "ref_pose", "ref_twist"))
        self.get_logger().info("adaptive state initialised from the configuration (Gamma_hat(0), lambda_hat(0), "
                               "DSC filters at their first alpha)")
        self.rejected_messages = 0
        self.pub_cmd = self.create_publisher(WrenchStamped, topics.USV_CMD_RAW, qos.LOOP)
        for slot, mtype, topic, unpack in (
                ("pose", PoseStamped, topics.USV_POSE, cv.unpack_planar_pose),
                ("twist", TwistStamped, topics.USV_TWIST, cv.unpack_planar_twist),
                ("ref_pose", PoseStamped, topics.USV_REF_POSE, cv.unpack_planar_pose),
                ("ref_twist", TwistStamped, topics.USV_REF_TWIST, cv.unpack_planar_twist)):
            self.create_subscription(mtype, topic, self._make_cb(slot, unpack), qos.LOOP)

    def _make_cb(self, slot, unpack):
        def cb(msg):
            values = unpack(msg)
            if not cv.is_finite_msg(*values):
                self.rejected_messages += 1
                self.get_logger().warn(f"non-finite {slot} message rejected", throttle_duration_sec=1.0)
                return
            done = self.sync.put(slot, cv.stamp_to_ns(msg.header.stamp), values)
            if done is not None:
                self._compute(*done)
        return cb

    def _compute(self, t: int, m: dict) -> None:
        if self.sync.newest("pose") > t:
            return  # history replayed to a (re)started node: only the current step needs a command
        x, y, psi = m["pose"]
        u, v, r = m["twist"]
        xl, yl, psil = m["ref_pose"]
        ul, _, rl = m["ref_twist"]
        tau_u, tau_r = self.controller.compute((x, y, psi, u, v, r), LvsState(xl, yl, psil, ul, rl), self.dt)
        self.pub_cmd.publish(cv.ship_wrench(t, tau_u, tau_r, topics.USV_FRAME))


main = main_for(UsvControllerNode)

if __name__ == "__main__":
    main()
