"""UAV controller node: UAV state + LVA reference (stamped t_k) -> /uav/cmd_raw (F_f and three torques), by
the drone law ``uav_controller.law`` names."""

from __future__ import annotations

import math
from dataclasses import dataclass

from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped

from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import topics
from usvuav_msgs_py.cdr import Stamped
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.schema import UAV_CHANNELS

from ..factories import aircraft_controller
from ..heading import heading_reference
from ..laws.predictor import AircraftDelayPredictor, AircraftModel
from .controller_node import LockStepControllerNode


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


def unpack_lva(pose: Stamped, twist: Stamped) -> LvaReference:
    x, y, z, _, _, psi = cv.unpack_uav_pose(pose)
    u, v, w, _, _, r = twist.v
    c, s = math.cos(psi), math.sin(psi)
    return LvaReference(x, y, z, c * u - s * v, s * u + c * v, w, psi, r)


def _values(msg: Stamped) -> tuple:
    return msg.v


class UavControllerNode(LockStepControllerNode):
    def __init__(self, **kwargs):
        super().__init__(
            "uav_controller",
            topics.UAV_CMD_RAW,
            (
                ("pose", PoseStamped, topics.UAV_POSE, topics.MAP_FRAME, _values),
                ("twist", TwistStamped, topics.UAV_TWIST, topics.UAV_FRAME, _values),
                ("ref_pose", PoseStamped, topics.UAV_REF_POSE, topics.MAP_FRAME, _values),
                ("ref_twist", TwistStamped, topics.UAV_REF_TWIST, topics.LVA_FRAME, _values),
            ),
            keep_msg=True,
            lagged=lambda cfg: (
                (("applied_age", WrenchStamped, topics.UAV_CMD_AGE, topics.UAV_FRAME, _values, (0.0,) * 4),)
                if cfg["applied_ages"]
                else ()
            ),
            **kwargs,
        )
        self.controller = aircraft_controller(self.cfg)
        c = self.cfg
        self.predictor = AircraftDelayPredictor(
            AircraftModel(c["m"], c["g"], c["predictor.I_rp_over_d"], c["predictor.I_zz"]),
            c["predictor.delay_steps"],
            self.dt,
        )

    # the free run's failsafe: no setpoints, as PX4's offboard mode expects of a companion computer that
    # lost its state; past command_policy.uav.max_age_s the drone's own hold takes over (the plant's)
    safe_action = "no setpoints (the drone's own hold takes over)"

    def command(self, t: int, m: dict) -> None:
        if self.cfg["applied_ages"]:  # (kept as a message, but the first step's: its values)
            a = m["applied_age"]
            self.hold_on_old_commands(UAV_CHANNELS, cv.unpack_uav_wrench(a) if isinstance(a, Stamped) else a)
        state = cv.unpack_uav_state(m["pose"], m["twist"])
        ref = unpack_lva(m["ref_pose"], m["ref_twist"])
        if not self.hygiene.ok("state/reference", (*state, ref.x, ref.y, ref.z, ref.vx, ref.vy, ref.vz, ref.psi)):
            return
        state, ref = self.predictor.predict(state, ref)  # (D = 0: both as they are)
        psi_ref = heading_reference(ref.x, ref.y, ref.psi, state[0], state[1], self.cfg["psi_los_distance_m"])
        f_f, t_phi, t_theta, t_psi = self.controller.compute(state, ref, psi_ref, self.dt)
        self.predictor.sent((f_f, t_phi, t_theta, t_psi))
        self.pub_cmd.publish(cv.uav_wrench(t, f_f, t_phi, t_theta, t_psi, topics.UAV_FRAME))


main = main_for(UavControllerNode)

if __name__ == "__main__":
    main()
