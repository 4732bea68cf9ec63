"""USV controller node: ship state + LVS reference (stamped t_k) -> /usv/cmd_raw (tau_u, tau_r), by the
ship law ``usv_controller.law`` names; /usv/errors the errors every law is judged by."""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.runtime import main_for

from ..factories import ship_controller
from ..tracking import ship_errors
from .controller_node import LockStepControllerNode


class UsvControllerNode(LockStepControllerNode):
    def __init__(self, **kwargs):
        super().__init__(
            "usv_controller",
            topics.USV_CMD_RAW,
            (
                ("pose", PoseStamped, topics.USV_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
                ("twist", TwistStamped, topics.USV_TWIST, topics.USV_FRAME, cv.unpack_planar_twist),
                ("ref_pose", PoseStamped, topics.USV_REF_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
                ("ref_twist", TwistStamped, topics.USV_REF_TWIST, topics.LVS_FRAME, cv.unpack_planar_twist),
            ),
            **kwargs,
        )
        self.controller = ship_controller(self.cfg)
        self.pub_errors = self.create_publisher(Vector3Stamped, topics.USV_ERRORS, qos.LOOP)

    def command(self, t: int, m: dict) -> None:
        x, y, psi = m["pose"]
        u, v, r = m["twist"]
        xl, yl, psil = m["ref_pose"]
        ul, _, rl = m["ref_twist"]
        tau_u, tau_r = self.controller.compute((x, y, psi, u, v, r), LvsState(xl, yl, psil, ul, rl), self.dt)
        self.pub_cmd.publish(cv.ship_wrench(t, tau_u, tau_r, topics.USV_FRAME))
        self.pub_errors.publish(cdr.encode(t, topics.USV_FRAME, ship_errors(x, y, psi, xl, yl, psil)))


main = main_for(UsvControllerNode)

if __name__ == "__main__":
    main()
