"""``waypoints`` (entry-point group usvuav.path): the LVS of Section 3.1 on a polyline W_1..W_n, the
lateral-acceleration law of eq (11) toward a reference point l ahead (``lvs.LogicVirtualShip``)."""

from __future__ import annotations

import math

from usvuav_msgs_py.spec import POS, A

from ..lvs import LogicVirtualShip, WaypointPath


class Waypoints:
    """A waypoint path (a ``usvuav_guidance.interfaces.PathKind``)."""

    PARAMS = {
        "waypoints_x": A("waypoint x coordinates W_i [m]", 2),
        "waypoints_y": A("waypoint y coordinates W_i [m]", 2),
        "lookahead_m": POS("look-ahead l_i of the lateral-acceleration law, eq (11) [m]"),
        "join_max_m": POS(
            "a clean start away from W_1 joins the path at W_1 on a join leg (docs/equations.md, "
            "\"Joining the path\"); farther than this from W_1 it is refused [m]"
        ),
    }
    HAS_LEGS = True  # the drone's separation window lies on its legs (Section 3.2)

    @staticmethod
    def check_params(p: dict) -> None:
        """x and y of one length, no two equal consecutive waypoints (ValueError naming the key)."""
        nx, ny = len(p["waypoints_x"]), len(p["waypoints_y"])
        if nx != ny:
            raise ValueError(
                f"waypoints_y has {ny} values and usv.waypoints_x {nx}: they must have the same "
                "length (one x and one y per waypoint)"
            )
        pts = list(zip(p["waypoints_x"], p["waypoints_y"]))
        for i, (a, b) in enumerate(zip(pts, pts[1:])):
            if a == b:
                raise ValueError(
                    f"waypoints_x/y: W_{i + 1} and W_{i + 2} are both ({a[0]:g}, {a[1]:g}): consecutive "
                    "waypoints must differ"
                )

    @staticmethod
    def path(p: dict) -> WaypointPath:
        return WaypointPath(p["usv.waypoints_x"], p["usv.waypoints_y"])

    @staticmethod
    def build(p: dict, start, ship) -> LogicVirtualShip:
        """The LVS on the path (the guidance node's parameters ``p``; ``start``: the clean start or None)."""
        return LogicVirtualShip(
            Waypoints.path(p),
            p["usv.u_d"],
            p["usv.lookahead_m"],
            p["usv.substeps"],
            start,
            ship,
            join_max_m=p["usv.join_max_m"],
        )

    @staticmethod
    def duration(p: dict, ship_xy=None) -> float:
        """The path's length over u_d, plus the clean start's speed ramps and, from the ship's
        position ``ship_xy``, its way to W_1 (an upper bound on the join leg) [s]."""
        xs, ys = p["usv.waypoints_x"], p["usv.waypoints_y"]
        length = sum(math.hypot(x1 - x0, y1 - y0) for x0, y0, x1, y1 in zip(xs, ys, xs[1:], ys[1:]))
        clean = p["usv.start"] == "from_ship"
        ramps = p["usv.u_d"] / p["usv.accel_mps2"] + p["usv.u_d"] / p["usv.decel_mps2"]
        join = math.hypot(ship_xy[0] - xs[0], ship_xy[1] - ys[0]) if clean and ship_xy is not None else 0.0
        return (length + join) / p["usv.u_d"] + (ramps if clean else 0.0)

    @staticmethod
    def end_point(p: dict):
        """W_n: the run completes its path when the ship ends near it."""
        return p["usv.waypoints_x"][-1], p["usv.waypoints_y"][-1]
