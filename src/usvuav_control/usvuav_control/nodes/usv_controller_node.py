"""USV controller node: ship state + LVS reference (stamped t_k) -> /usv/cmd_raw (tau_u, tau_r), by the
ship law ``usv_controller.law`` names; /usv/errors the errors every law is judged by.

With ``applied_ages`` (a link with faults) it also joins, into step k, the ages of the commands the
ship applied over step k-1 (/usv/cmd_age) and tells a law that can hold its adaptation
(``hold_adaptation(held)``, an optional method of the ShipController interface) which channels'
applied commands are older than ``applied_max_age_s``: while the ship is on its safe command the
law's estimates and integrators do not wind up against errors its commands no longer move
(docs/equations.md, "Commands that grow old")."""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped, WrenchStamped

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.schema import USV_CHANNELS

from ..factories import ship_controller
from ..tracking import ship_errors
from .controller_node import LockStepControllerNode


class UsvControllerNode(LockStepControllerNode):
    def __init__(self, **kwargs):
        inputs = (
            ("pose", PoseStamped, topics.USV_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
            ("twist", TwistStamped, topics.USV_TWIST, topics.USV_FRAME, cv.unpack_planar_twist),
            ("ref_pose", PoseStamped, topics.USV_REF_POSE, topics.MAP_FRAME, cv.unpack_planar_pose),
            ("ref_twist", TwistStamped, topics.USV_REF_TWIST, topics.LVS_FRAME, cv.unpack_planar_twist),
        )
        ages = ("applied_age", WrenchStamped, topics.USV_CMD_AGE, topics.USV_FRAME, cv.unpack_ship_wrench, (0.0, 0.0))
        super().__init__(
            "usv_controller",
            topics.USV_CMD_RAW,
            inputs,
            lagged=lambda cfg: (ages,) if cfg["applied_ages"] else (),
            **kwargs,
        )
        self.controller = ship_controller(self.cfg)
        self.pub_errors = self.create_publisher(Vector3Stamped, topics.USV_ERRORS, qos.LOOP)

    safe_action = "tau_u = tau_r = 0 (the ship coasts)"

    def safe_command(self, t: int) -> None:
        """The free run's failsafe: no thrust, no yaw moment (the ship coasts on its own damping)."""
        self.pub_cmd.publish(cv.ship_wrench(t, 0.0, 0.0, topics.USV_FRAME))

    def command(self, t: int, m: dict) -> None:
        if self.cfg["applied_ages"]:
            self.hold_on_old_commands(USV_CHANNELS, m["applied_age"])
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
