"""The free-running plant's schedule on the wall clock (pure): step j of sim-time length h is due at
wall time t0 + j h / R. A step taken later than one step's wall time after it was due is a deadline
missed; a plant more than ``max_lag_s`` behind (paused, or on a machine too slow for R) drops the
lost wall time instead of racing through the backlog, and says how much it dropped. Sim time then runs
slower than R x wall time, and nothing crashes."""

from __future__ import annotations


class WallPacer:
    def __init__(self, step_wall_s: float, max_lag_s: float):
        self.step_wall_s = step_wall_s
        self.max_lag_s = max_lag_s
        self.t0 = None
        self.j = 0  # steps taken
        self.misses = 0
        self.dropped_s = 0.0  # wall time given up to stay near the schedule
        self.drops = 0

    def start(self, now: float) -> None:
        self.t0 = now

    def due(self, now: float) -> bool:
        """Whether step j + 1 is due at wall time ``now``."""
        return self.t0 is not None and now >= self.t0 + (self.j + 1) * self.step_wall_s

    def stepped(self, now: float) -> None:
        """Step j + 1 taken at wall time ``now``: count it late when it is, re-anchor when far behind."""
        self.j += 1
        late = now - (self.t0 + self.j * self.step_wall_s)
        if late > self.step_wall_s:
            self.misses += 1
        if late > self.max_lag_s:
            self.dropped_s += late
            self.drops += 1
            self.t0 += late  # the schedule from now on: the next step one step's wall time away

    def values(self) -> dict:
        return {
            "timing.pace_misses": self.misses,
            "timing.dropped_wall_s": round(self.dropped_s, 3),
            "timing.drops": self.drops,
        }
