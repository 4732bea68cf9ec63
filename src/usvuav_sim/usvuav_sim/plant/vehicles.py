"""The plant's two vehicles at t = 0 from the plant's parameters: the one place that reads
``usv.initial_state`` and ``uav.initial_state`` (degrees at the edge, radians inside)."""

from __future__ import annotations

import math

from usvuav_msgs_py.params import prefixed
from usvuav_sim.plant.quadrotor_model import Quadrotor, QuadrotorParams
from usvuav_sim.plant.ship_model import Ship, ShipParams


def initial_vehicles(p: dict) -> tuple[Ship, Quadrotor | None]:
    """(ship, quadrotor or None without the drone) in their configured initial states."""
    s0 = p["usv.initial_state"]
    x0 = [s0[0], s0[1], math.radians(s0[2]), s0[3], s0[4], math.radians(s0[5])]
    ship = Ship(ShipParams.from_config(prefixed(p, "usv.")), x0, p["internal_step_s"])
    uav = None
    if p["uav_enabled"]:
        a0 = p["uav.initial_state"]
        q0 = [a0[0], a0[1], a0[2], *(math.radians(v) for v in a0[3:6]), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        uav = Quadrotor(QuadrotorParams.from_config(prefixed(p, "uav.")), q0, p["internal_step_s"])
    return ship, uav
