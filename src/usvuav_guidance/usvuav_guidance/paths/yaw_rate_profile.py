"""``yaw_rate_profile`` (entry-point group usvuav.path): the reference of the Section 5.2 comparison,
an LVS whose yaw rate follows eq (59) in time (``lvs.ProfileVirtualShip``)."""

from __future__ import annotations

import math

from usvuav_msgs_py.spec import A

from ..lvs import ProfileVirtualShip, YawRateProfile


class YawRateProfileKind:
    """The eq (59) profile (a ``usvuav_guidance.interfaces.PathKind``)."""

    PARAMS = {
        "profile_t_end": A("end times of the yaw-rate profile segments, eq (59) [s]", 1, 0.0),
        "profile_r0": A("yaw rate r0 of each segment [rad/s]", 1),
        "profile_tau": A("growth time constant of each segment, 0 = constant [s]", 1, 0.0),
        "profile_start": A("LVS start [x m, y m, psi deg] for the profile (usv.start = fixed)", 3),
    }
    HAS_LEGS = False  # it makes its own path: no leg for the drone's separation

    @staticmethod
    def check_params(p: dict) -> None:
        n = len(p["profile_t_end"])
        if len(p["profile_r0"]) != n or len(p["profile_tau"]) != n:
            raise ValueError("profile_t_end, usv.profile_r0 and usv.profile_tau must have the same length")
        if any(b <= a for a, b in zip(p["profile_t_end"], p["profile_t_end"][1:])):
            raise ValueError("profile_t_end must be increasing")

    @staticmethod
    def build(p: dict, start, ship) -> ProfileVirtualShip:
        prof = YawRateProfile(tuple(p["usv.profile_t_end"]), tuple(p["usv.profile_r0"]), tuple(p["usv.profile_tau"]))
        x0, y0, psi0 = p["usv.profile_start"][:3]
        return ProfileVirtualShip(prof, p["usv.u_d"], x0, y0, math.radians(psi0), p["usv.substeps"], start, ship)

    @staticmethod
    def duration(p: dict, ship_xy=None) -> float:
        return p["usv.profile_t_end"][-1]

    @staticmethod
    def end_point(p: dict):
        """None: the profile has no end point of its own (the run completes at the LVS's last point)."""
        return None
