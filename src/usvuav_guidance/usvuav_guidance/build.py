"""The guidance's reference generators built from its parameters: the one place that reads the
`guidance` section (the node and the ROS-free closed loop both call these)."""
from __future__ import annotations

import math

from usvuav_msgs_py.params import prefixed

from .lva import LogicVirtualAircraft, LvaParams
from .lvs import LogicVirtualShip, LvsStart, ProfileVirtualShip, WaypointPath, YawRateProfile


def needs_ship_state(p: dict) -> bool:
    """True when the LVS starts from the ship's initial state (``usv.start: from_ship``)."""
    return p["usv.start"] == "from_ship"


def make_ship_reference(p: dict, ship=None):
    """The ship's reference generator (LVS on the waypoints, or the eq (59) profile).

    ``ship``: the ship's state [x, y, psi, u, v, r] at t = 0 (SI, radians), needed when
    ``usv.start`` is ``from_ship`` (a clean start: :class:`usvuav_guidance.lvs.LvsStart`).
    """
    start = None
    if needs_ship_state(p):
        if ship is None:
            raise ValueError("usv.start = from_ship needs the ship's initial state")
        start = LvsStart(p["usv.start_ahead_m"], p["usv.accel_mps2"], p["usv.yaw_accel_max_rad_s2"],
                         p["usv.decel_mps2"])
    if p["usv.mode"] == "waypoints":
        path = WaypointPath(p["usv.waypoints_x"], p["usv.waypoints_y"])
        return LogicVirtualShip(path, p["usv.u_d"], p["usv.lookahead_m"], p["usv.substeps"], start, ship)
    prof = YawRateProfile(tuple(p["usv.profile_t_end"]), tuple(p["usv.profile_r0"]), tuple(p["usv.profile_tau"]))
    x0, y0, psi0 = p["usv.profile_start"][:3]
    return ProfileVirtualShip(prof, p["usv.u_d"], x0, y0, math.radians(psi0), p["usv.substeps"], start, ship)


def make_aircraft_reference(p: dict, lvs: LogicVirtualShip, z0: float = 0.0, uav=None) -> LogicVirtualAircraft:
    """The UAV's LVA (Section 3.2) on the ship's LVS; ``z0``: the altitude its reference climbs from.

    ``uav``: the UAV's horizontal position, heading and velocity [x, y, psi, vx, vy] at t = 0 (map
    frame, radians), needed
    with ``usv.start: from_ship`` (the clean start: the reference begins there and joins the
    accompany point as the LVA's hand-over does, `LogicVirtualAircraft._start_blend`)."""
    start = None
    if needs_ship_state(p):
        if uav is None:
            raise ValueError("usv.start = from_ship needs the UAV's initial state too")
        start = tuple(float(v) for v in uav)
    return LogicVirtualAircraft(lvs, LvaParams.from_config(prefixed(p, "uav.")), z0=z0, start=start)
