"""USV controller node: ship state + LVS reference (stamped t_k) -> /usv/cmd_raw (tau_u, tau_r)."""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.node import Node

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import qos, topics
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.hygiene import Hygiene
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
        self.pub_cmd = self.create_publisher(WrenchStamped, topics.USV_CMD_RAW, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.hygiene = Hygiene(self.get_logger(), self._publish_hygiene)
        for slot, mtype, topic, unpack, frame in (
                ("pose", PoseStamped, topics.USV_POSE, cv.unpack_planar_pose, topics.MAP_FRAME),
                ("twist", TwistStamped, topics.USV_TWIST, cv.unpack_planar_twist, topics.USV_FRAME),
                ("ref_pose", PoseStamped, topics.USV_REF_POSE, cv.unpack_planar_pose, topics.MAP_FRAME),
                ("ref_twist", TwistStamped, topics.USV_REF_TWIST, cv.unpack_planar_twist, topics.LVS_FRAME)):
            self.create_subscription(mtype, topic, self._make_cb(slot, unpack, frame), qos.LOOP)

    def _publish_hygiene(self) -> None:
        self.pub_diag.publish(cv.diagnostic_array(max(self.sync.last_done, 0), "usv_controller", self.hygiene.values()))

    def _now(self):
        """The step this node is at; unknown before its first command (e.g. when respawned mid-run)."""
        return self.sync.last_done + 1 if self.sync.last_done >= 0 else None

    def _make_cb(self, slot, unpack, frame):
        def cb(msg):
            values = unpack(msg)
            t = cv.stamp_to_ns(msg.header.stamp)
            if not self.hygiene.ok(slot, values, msg.header.frame_id, frame, t, self._now()):
                return
            done = self.sync.put(slot, t, values)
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
