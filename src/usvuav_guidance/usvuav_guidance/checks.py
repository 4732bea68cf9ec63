"""The guidance's rules over its own parameters that need its geometry (run at load by the
launchers through ``params.load_config(checks=...)``, and by the guidance node at its start)."""
from __future__ import annotations

from .lva import LvaParams
from .lvs import WaypointPath


def check_guidance(p: dict) -> None:
    """Raise ValueError ("uav: ...", naming the parameter) when the UAV's separation window does not
    fit the ship's path (LvaParams.validate with the path)."""
    if not p["uav_enabled"] or p["usv.mode"] != "waypoints":
        return
    try:
        LvaParams.from_config({k[4:]: v for k, v in p.items() if k.startswith("uav.")}).validate(
            WaypointPath(p["usv.waypoints_x"], p["usv.waypoints_y"]))
    except ValueError as e:
        raise ValueError(f"uav: {e}") from None


CHECKS = {"guidance": check_guidance}
