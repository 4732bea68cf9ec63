"""The guidance's rules over its own parameters that need its geometry (run at load by the
launchers through ``params.load_config(checks=...)``, and by the guidance node at its start)."""

from __future__ import annotations

import math

from usvuav_msgs_py.params import path_of, prefixed

from .lva import LvaParams


def check_guidance(p: dict) -> None:
    """Raise ValueError ("uav: ...", naming the parameter) when the UAV's separation window does not
    fit the ship's path (LvaParams.validate with the path) or ends where the LVS is stopping."""
    kind = path_of(p)
    if not p["uav_enabled"] or not getattr(kind, "HAS_LEGS", False):
        return
    path = kind.path(p)
    try:
        LvaParams.from_config(prefixed(p, "uav.")).validate(path)
    except ValueError as e:
        raise ValueError(f"uav: {e}") from None
    if p["usv.start"] == "from_ship":  # the LVS slows down to stop at W_n over u_d^2 / (2 decel)
        stop = path.total_length - p["usv.u_d"] ** 2 / (2.0 * p["usv.decel_mps2"])
        if p["uav.w_end_s_m"] > stop:
            l_w = p["uav.w_end_s_m"] - p["uav.w_start_s_m"]
            # the largest speed whose stop begins at w_end, rounded down (a speed printed must pass)
            u_fits = math.floor(100.0 * (2.0 * p["usv.decel_mps2"] * (path.total_length - p["uav.w_end_s_m"])) ** 0.5)
            u_fits /= 100.0
            fix = (
                f"must be <= {stop:g} m"
                if stop > p["uav.w_start_s_m"]
                else (
                    f"this window, from w_start_s_m = {p['uav.w_start_s_m']:g} m, cannot end before it: lower "
                    f"usv.u_d (at most {u_fits:g} m/s for this window) or raise usv.decel_mps2"
                    + (
                        f", or move the window to end by {stop:g} m (w_start_s_m at most {stop - l_w:g} m)"
                        if stop - l_w > 0.0
                        else ""
                    )
                )
            )
            raise ValueError(
                f"uav.w_end_s_m = {p['uav.w_end_s_m']:g} m lies in the LVS's stop at the path's end "
                f"(the last u_d^2 / (2 decel_mps2) = {path.total_length - stop:g} m, where the detour "
                f"would outrun it): {fix}"
            )


CHECKS = {"guidance": check_guidance}
