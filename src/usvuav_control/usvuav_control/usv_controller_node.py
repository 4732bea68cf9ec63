"""USV controller node: ship state + LVS reference (stamped t_k) -> /usv/cmd_raw (tau_u, tau_r)."""
from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py.runtime import main_for

from .controller_node import LockStepControllerNode
from .usv_controller import UsvController, UsvControllerParams


class UsvControllerNode(LockStepControllerNode):
    def __init__(self, **kwargs):
        super().__init__("usv_controller", topics.USV_CMD_RAW, (
            ("pose", PoseStamped, topics.USV_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
            ("twist", TwistStamped, topics.USV_TWIST, topics.USV_FRAME, cv.unpack_planar_twist),
            ("ref_pose", PoseStamped, topics.USV_REF_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
            ("ref_twist", TwistStamped, topics.USV_REF_TWIST, topics.LVS_FRAME, cv.unpack_planar_twist)), **kwargs)
        self.controller = UsvController(UsvControllerParams.from_config(self.cfg))
        self.pub_errors = self.create_publisher(Vector3Stamped, topics.USV_ERRORS, qos.LOOP)

    def command(self, t: int, m: dict) -> None:
        x, y, psi = m["pose"]
        u, v, r = m["twist"]
        xl, yl, psil = m["ref_pose"]
        ul, _, rl = m["ref_twist"]
        tau_u, tau_r = self.controller.compute((x, y, psi, u, v, r), LvsState(xl, yl, psil, ul, rl), self.dt)
        self.pub_cmd.publish(cv.ship_wrench(t, tau_u, tau_r, topics.USV_FRAME))
        e = self.controller.errors
        psi_e = math.remainder(psi - psil, math.tau)  # eq (17): psi_s - psi_sl
        self.pub_errors.publish(cdr.encode(t, topics.USV_FRAME, (e.z_se, e.psi_se, psi_e)))


main = main_for(UsvControllerNode)

if __name__ == "__main__":
    main()
