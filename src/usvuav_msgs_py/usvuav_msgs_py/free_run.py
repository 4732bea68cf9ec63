"""What a node needs off the lock-step (pure, no rclpy): ticks of its period in the clock's time, the
freshest message of each input, the stale-state failsafe and the timing statistics it reports.

In the free run (``free_run: true``) the plant, or an external vehicle, integrates at its own pace and
publishes ``/clock``; guidance, controllers and the link act on ticks of ``control_period_s`` in that
clock's time from the freshest message they hold, as nodes beside Gazebo or on a vehicle do
(docs/free-run.md).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np


class ClockTicks:
    """Ticks every ``dt_ns`` of the clock's time, on its multiples of ``dt_ns``.

    :meth:`due` takes each clock reading and returns the ticks it has passed since the last call,
    oldest first. More than one means the node fell behind the clock: every tick but the newest is a
    deadline missed (``missed``). The first reading starts the ticks at the last multiple of dt_ns at or
    before it (a node started, or restarted, while the clock runs has missed nothing)."""

    def __init__(self, dt_ns: int):
        self.dt_ns = int(dt_ns)
        self.next_ns = None
        self.ticks = 0
        self.missed = 0

    def due(self, t_ns: int) -> list[int]:
        if self.next_ns is None:
            self.next_ns = t_ns - t_ns % self.dt_ns
        if t_ns < self.next_ns:
            return []
        n = (t_ns - self.next_ns) // self.dt_ns + 1
        out = [self.next_ns + i * self.dt_ns for i in range(n)]
        self.next_ns = out[-1] + self.dt_ns
        self.ticks += n
        self.missed += n - 1
        return out


class ClockRate:
    """The clock's rate over the wall clock (sim s per wall s), whoever owns the clock: over the last
    ``window_s`` of wall time in which the clock moved (readings that repeat a time, as the clock of
    t = 0 while the plant waits for its first commands, or none at all, a paused plant, leave it as it
    was, and the wall time it stood still is not counted), None until the window spans a second. What
    the free run's wall-time bounds scale by."""

    def __init__(self, window_s: float = 5.0):
        self.window_s = window_s
        self.samples: deque = deque()  # (sim s, wall s) of readings that moved the clock
        self.rate = None

    GAP_S = 1.0  # readings this far apart on the wall clock: the clock stopped (a pause), start again

    def update(self, sim_s: float, wall_s: float) -> float | None:
        if self.samples and sim_s <= self.samples[-1][0]:
            # the clock did not move (t = 0 repeated while the plant waits): the window starts later
            self.samples[-1] = (self.samples[-1][0], wall_s)
            return self.rate
        if self.samples and wall_s - self.samples[-1][1] > self.GAP_S:
            self.samples.clear()  # after a pause: a new window, the old rate until it spans a second
        self.samples.append((sim_s, wall_s))
        while len(self.samples) > 2 and wall_s - self.samples[1][1] > self.window_s:
            self.samples.popleft()
        (s0, w0), (s1, w1) = self.samples[0], self.samples[-1]
        if w1 - w0 >= 1.0:
            self.rate = (s1 - s0) / (w1 - w0)
        return self.rate


class Freshest:
    """The newest few messages of each slot by stamp; :meth:`at` gives the newest stamped at or before
    a time (a message stamped later belongs to a later tick)."""

    def __init__(self, slots, keep: int = 8):
        self.keep = keep
        self.data = {s: {} for s in slots}

    def put(self, slot: str, t_ns: int, value) -> None:
        d = self.data[slot]
        d[t_ns] = value
        if len(d) > self.keep:
            del d[min(d)]

    def at(self, slot: str, t_ns: int):
        """(stamp, value) of the newest message of ``slot`` stamped <= ``t_ns``, None when there is none."""
        d = self.data[slot]
        stamps = [s for s in d if s <= t_ns]
        if not stamps:
            return None
        s = max(stamps)
        return s, d[s]


class StateWatch:
    """A controller's stale-state failsafe (as an autopilot's): engaged while the state it holds is older
    than ``max_age_s`` in the clock's time, or while no state has come for ``max_age_s / rate`` of wall
    time (a plant that stopped stops its clock too, so its sim time alone would never say so), that
    wall bound never under ``MIN_WALL_S`` (a fast clock must not make a busy machine's scheduling jitter
    a failsafe: 0.2 s gaps were measured on 2 busy cores; PX4's offboard-loss timeout is 1 s);
    released on the first fresh state. Counts engagements, their wall durations and reasons."""

    MIN_WALL_S = 0.5

    def __init__(self, max_age_s: float, rate: float):
        self.max_age_s = float(max_age_s)
        self.max_wall_s = math.inf
        self.set_rate(rate)
        self.engaged = False
        self.engagements = 0
        self.durations_s: list[float] = []  # wall time of each finished engagement
        self.reasons: dict = {}
        self._since = None  # wall time the current engagement began

    def set_rate(self, rate: float) -> None:
        """The clock's rate (sim s per wall s): the wall bound is max_age_s / rate, at least MIN_WALL_S."""
        self.max_wall_s = max(self.MIN_WALL_S, self.max_age_s / rate) if rate > 0 else math.inf

    def update(self, state_age_s: float | None, wall_since_state_s: float | None, wall_now: float) -> str | None:
        """The failsafe after this check: 'engaged' or 'released' when it changed, else None.
        ``state_age_s``: clock time since the stamp of the newest state (None: no tick to judge);
        ``wall_since_state_s``: wall time since a state last arrived (None: none has yet)."""
        if wall_since_state_s is None:
            return None  # no state yet: the run has not started (nothing to fail safe from)
        reason = None
        if state_age_s is not None and state_age_s > self.max_age_s:
            reason = "state_too_old"
        elif wall_since_state_s > self.max_wall_s:
            reason = "no_state"
        if reason and not self.engaged:
            self.engaged, self._since = True, wall_now
            self.engagements += 1
            self.reasons[reason] = self.reasons.get(reason, 0) + 1
            return "engaged"
        if reason is None and self.engaged and state_age_s is not None:
            self.engaged = False
            self.durations_s.append(wall_now - self._since)
            return "released"
        return None

    def stats(self, wall_now: float) -> dict:
        d = self.durations_s + ([wall_now - self._since] if self.engaged else [])
        out = {
            "engaged": self.engagements,
            "active": self.engaged,
            "total_s": round(float(sum(d)), 3),
            "longest_s": round(float(max(d, default=0.0)), 3),
            "max_age_s": self.max_age_s,
        }
        out.update({f"reason.{k}": v for k, v in sorted(self.reasons.items())})
        return out


def _summary(name: str, samples: list[float], scale: float, percentiles=(50, 99)) -> dict:
    if not samples:
        return {}
    a = np.asarray(samples) * scale
    out = {f"{name}.mean": round(float(a.mean()), 3), f"{name}.max": round(float(a.max()), 3)}
    out.update({f"{name}.p{q}": round(float(np.percentile(a, q)), 3) for q in percentiles})
    return out


class TimingStats:
    """A node's timing in the free run: its compute time per period against its budget (the period in
    wall time, ``dt / rate``), deadline misses (a compute over budget, or a tick passed while the node
    was late), and per command the age of the state and of the reference it was computed from (the
    clock's time from their stamps to the tick's). The first period is the node's warm-up (its first
    call imports and allocates: 30 ms measured where a period takes 1 ms), before the plant's clock
    runs: it is reported apart (``first_compute_ms``), not as a miss."""

    def __init__(self, budget_s: float):
        self.budget_s = budget_s
        self.compute_s: list[float] = []
        self.state_age_s: list[float] = []
        self.reference_age_s: list[float] = []
        self.ticks = 0
        self.missed_ticks = 0  # ticks passed while late (ClockTicks.missed)
        self.over_budget = 0
        self.first_compute_s = None

    def add(self, compute_s: float, state_age_s: float | None = None, reference_age_s: float | None = None) -> None:
        self.ticks += 1
        if self.ticks == 1:
            self.first_compute_s = compute_s
            return
        self.compute_s.append(compute_s)
        if compute_s > self.budget_s:
            self.over_budget += 1
        if state_age_s is not None:
            self.state_age_s.append(state_age_s)
        if reference_age_s is not None:
            self.reference_age_s.append(reference_age_s)

    @property
    def deadline_misses(self) -> int:
        return self.over_budget + self.missed_ticks

    def values(self) -> dict:
        """The flat ``timing.*`` keys of /diagnostics: times in ms."""
        out = {
            "timing.ticks": self.ticks + self.missed_ticks,
            "timing.deadline_misses": self.deadline_misses,
            "timing.budget_ms": round(self.budget_s * 1e3, 3),
        }
        if self.first_compute_s is not None:
            out["timing.first_compute_ms"] = round(self.first_compute_s * 1e3, 3)
        out.update({f"timing.{k}": v for k, v in _summary("compute_ms", self.compute_s, 1e3).items()})
        for name, samples in (("state_age_ms", self.state_age_s), ("reference_age_ms", self.reference_age_s)):
            out.update({f"timing.{k}": v for k, v in _summary(name, samples, 1e3, (50, 95)).items()})
        if self.reference_age_s:
            out["timing.reference_late"] = sum(a > 0 for a in self.reference_age_s)
        return out


def latency_values(prefix: str, ages_s: list[float]) -> dict:
    """``timing.<prefix>.*`` keys of the command latency at the vehicle (ms): p50, p95, p99, max, mean."""
    return {f"timing.{k}": v for k, v in _summary(f"{prefix}_latency_ms", ages_s, 1e3, (50, 95, 99)).items()} | (
        {f"timing.{prefix}_latency_n": len(ages_s)} if ages_s else {}
    )


def timing_block(values: dict) -> dict:
    """metrics.json's per-node ``timing`` entry from the ``timing.*`` keys of its last /diagnostics,
    nested by the dots (``timing.compute_ms.p99`` -> {"compute_ms": {"p99": ...}})."""
    out: dict = {}
    for key, v in values.items():
        if not key.startswith("timing."):
            continue
        parts = key.split(".")[1:]
        d = out
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = _number(v)
    return out


def _number(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return int(f) if f.is_integer() and "." not in str(v) else f
