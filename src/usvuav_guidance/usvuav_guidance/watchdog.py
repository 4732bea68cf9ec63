"""Stall watchdog of a run (docs/equations.md, "Stall watchdog"): a run that cannot finish stops.

Two things must keep happening while the path is not finished:
- the LVS advances: within ``timeout_s`` its progress s along the path grows by ``min_progress_m``,
  or its distance from the path's point at s (``LogicVirtualShip.off_path``) comes down by as much
  below the least it had since its progress last grew, or the angle between its heading and the
  line to its reference point (``LogicVirtualShip.eta``) comes down by ``MIN_TURN_RAD`` below the
  least it had since then (so an LVS that closes in on the path, or swings wide round a sharp
  turn and comes back, is not stalled; one that circles is);
- a ship farther than ``distance_m`` from the LVS comes nearer to it (by ``min_progress_m``
  within ``timeout_s``).
All times are sim time. Pure: the plant node and the ROS-free closed loop both feed it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MIN_TURN_RAD = 0.05  # what counts as turning toward the reference point [rad]


@dataclass(frozen=True)
class StallLimits:
    """timeout_s [s], min_progress_m [m], distance_m [m]: see the module docstring."""

    timeout_s: float
    min_progress_m: float
    distance_m: float

    def __post_init__(self):
        for name in ("timeout_s", "min_progress_m", "distance_m"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"StallLimits.{name} must be > 0, got {getattr(self, name)!r}")

    @staticmethod
    def from_config(p: dict) -> StallLimits:
        """From the plant's ``stall_timeout_s``, ``stall_min_progress_m``, ``stall_distance_m``."""
        return StallLimits(p["stall_timeout_s"], p["stall_min_progress_m"], p["stall_distance_m"])


class StallWatchdog:
    """Feed :meth:`update` once per step; it returns the reason of a stall, else None."""

    def __init__(self, limits: StallLimits):
        self.limits = limits
        self._s_ref = self._t_s = None  # progress at the last advance, and its time
        self._off_best = self._eta_best = math.inf  # least distance from the path, and least angle to
        # the reference point, since the progress last grew
        self._d_ref = self._t_d = None  # nearest ship-LVS distance beyond the bound, and its time

    def update(
        self, t: float, s: float, off_path: float, eta: float, lvs_xy, ship_xy, total_m: float | None = None
    ) -> str | None:
        """t: sim time [s]; s: the LVS's progress [m] (of ``total_m`` on a path); off_path: its
        distance from the path's point at s [m]; eta: |angle| from its heading to its reference
        point [rad]; positions [m]."""
        lim = self.limits
        if self._s_ref is None or s >= self._s_ref + lim.min_progress_m:
            self._s_ref, self._t_s, self._off_best, self._eta_best = s, t, off_path, eta
        elif off_path <= self._off_best - lim.min_progress_m or eta <= self._eta_best - MIN_TURN_RAD:
            self._t_s = t
            self._off_best, self._eta_best = min(self._off_best, off_path), min(self._eta_best, eta)
        d = math.hypot(lvs_xy[0] - ship_xy[0], lvs_xy[1] - ship_xy[1])
        if d <= lim.distance_m or self._d_ref is None or d <= self._d_ref - lim.min_progress_m:
            self._d_ref, self._t_d = d, t
        where = (
            f"s = {s:.1f} m"
            + (f" of {total_m:.1f} m" if total_m is not None else "")
            + f", {off_path:.1f} m off the path"
        )
        lvs_at = f"LVS at ({lvs_xy[0]:.1f}, {lvs_xy[1]:.1f}) m"
        if t - self._t_s >= lim.timeout_s:
            return (
                f"the LVS's progress stalled: it advanced less than {lim.min_progress_m:g} m along the path, "
                f"came no nearer it and turned no more toward its reference point in {t - self._t_s:.0f} s "
                f"(t = {t:.1f} s, {where}, {lvs_at})"
            )
        if d > lim.distance_m and t - self._t_d >= lim.timeout_s:
            return (
                f"the ship fell behind: {d:.1f} m from the LVS (more than {lim.distance_m:g} m) and not nearer "
                f"for {t - self._t_d:.0f} s (t = {t:.1f} s, ship at ({ship_xy[0]:.1f}, {ship_xy[1]:.1f}) m, "
                f"{lvs_at}, {where})"
            )
        return None
