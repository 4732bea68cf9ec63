"""The guidance's reference generators built from its parameters: the one place that reads the
`guidance` section (the node and the ROS-free closed loop both call these)."""

from __future__ import annotations

from usvuav_msgs_py.params import path_of, prefixed

from .lva import LogicVirtualAircraft, LvaParams
from .lvs import LogicVirtualShip, LvsStart


def needs_ship_state(p: dict) -> bool:
    """True when the LVS starts from the ship's initial state (``usv.start: from_ship``)."""
    return p["usv.start"] == "from_ship"


def make_ship_reference(p: dict, ship=None):
    """The ship's reference generator: the path kind ``usv.mode`` names builds it (an LVS on the
    waypoints, the eq (59) profile, or a registered path of another package: ``interfaces.PathKind``).

    ``ship``: the ship's state [x, y, psi, u, v, r] at t = 0 (SI, radians), needed when
    ``usv.start`` is ``from_ship`` (a clean start: :class:`usvuav_guidance.lvs.LvsStart`).
    """
    start = None
    if needs_ship_state(p):
        if ship is None:
            raise ValueError("usv.start = from_ship needs the ship's initial state")
        start = LvsStart(
            p["usv.start_ahead_m"], p["usv.accel_mps2"], p["usv.yaw_accel_max_rad_s2"], p["usv.decel_mps2"]
        )
    return path_of(p).build(p, start, ship)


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
