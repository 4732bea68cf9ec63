"""Faults of the communication link between the controllers and the actuators (pure numpy).

Per channel and control step the link may drop the packet (probability
``loss_probability``), delay it by ``delay_steps`` plus a random
``0..delay_jitter_steps`` steps, and lets nothing through during outage windows
[t1, t2). On the vehicle, the receiver applies a packet only if it is newer than the
last one it applied (a sequence check), and the actuator holds the last value applied
(zero-order hold) until a newer one comes; the vehicle's actuator interface
(usvuav_sim.plant.command_policy) replaces a held value that grew too old.

Every packet's fate (docs/equations.md, "Every packet's fate"), counted in :meth:`stats`:
- delivered: applied, the newest of the packets arriving in its step and newer than the last one
  applied (``late`` too when it arrived one step or more after it was sent);
- dropped: lost on the way, or sent in an outage; never arrives;
- stale_discarded: arrived, but an older packet than one applied before or in the same step:
  never applied;
- still in flight at the end: neither.
And per step: ``held_steps``, the steps in which no packet was applied (the actuator held its
value; delivered + held_steps = the steps); :meth:`age_steps`, how many steps old the held
value's packet is.

Every draw comes from the generator given (one stream per link, from the run seed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinkFaultParams:
    loss_probability: float = 0.0
    delay_steps: int = 0
    delay_jitter_steps: int = 0
    outage_start_s: tuple = ()
    outage_end_s: tuple = ()

    @staticmethod
    def from_config(c: dict) -> LinkFaultParams:
        return LinkFaultParams(
            float(c["loss_probability"]),
            int(c["delay_steps"]),
            int(c["delay_jitter_steps"]),
            tuple(float(v) for v in c["outage_start_s"]),
            tuple(float(v) for v in c["outage_end_s"]),
        )

    @property
    def active(self) -> bool:
        return bool(self.loss_probability > 0 or self.delay_steps or self.delay_jitter_steps or self.outage_start_s)


class FaultyChannel:
    """One channel through a faulty link: ``send(t, k, value)`` per step returns what the actuator holds."""

    def __init__(self, p: LinkFaultParams, rng: np.random.Generator):
        self.p = p
        self.rng = rng
        self.in_flight: list[tuple[int, int, float]] = []  # (arrival step, sent step, value)
        self.held = 0.0
        self.newest_sent = -1  # step of the newest packet the receiver has applied (-1: none yet)
        self.delivered = 0
        self.dropped = 0  # lost on the way or in an outage
        self.stale_discarded = 0  # arrived after a newer one was applied
        self.late = 0  # applied one step or more after it was sent
        self.held_steps = 0  # steps that ended without a packet applied
        self.outage_steps = 0
        self.k = -1  # the last step sent
        self._outages = tuple(zip(p.outage_start_s, p.outage_end_s))

    def in_outage(self, t: float) -> bool:
        for a, b in self._outages:
            if a <= t < b:
                return True
        return False

    def send(self, t: float, k: int, value: float) -> float:
        p = self.p
        # the draws happen every step, whatever the outcome, so one fault does not shift the others
        lost = self.rng.random() < p.loss_probability
        jitter = int(self.rng.integers(0, p.delay_jitter_steps + 1)) if p.delay_jitter_steps else 0
        if self.in_outage(t):
            self.outage_steps += 1
            self.dropped += 1
        elif lost:
            self.dropped += 1
        else:
            self.in_flight.append((k + p.delay_steps + jitter, k, value))
        self.k = k
        arrived = [pkt for pkt in self.in_flight if pkt[0] <= k] if self.in_flight else None
        applied = False
        if arrived:
            self.in_flight = [pkt for pkt in self.in_flight if pkt[0] > k]
            arrival, sent, v = max(arrived, key=lambda a: a[1])  # of this step's arrivals, the newest
            if sent > self.newest_sent:
                self.newest_sent, self.held = sent, v
                self.delivered += 1
                self.late += arrival > sent
                applied = True
            # the others (and the newest, when older than the one applied) are stale: never applied
            self.stale_discarded += len(arrived) - applied
        self.held_steps += not applied
        return self.held

    def age_steps(self) -> int:
        """Steps since the held value's packet was sent, at the last step (k + 1 before any packet:
        the actuator has held its zero since before step 0)."""
        return self.k - self.newest_sent

    def stats(self) -> dict:
        return {
            "delivered": self.delivered,
            "dropped": self.dropped,
            "stale_discarded": self.stale_discarded,
            "late": self.late,
            "held_steps": self.held_steps,
            "outage_steps": self.outage_steps,
        }
