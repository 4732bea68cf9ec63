"""Faults of the communication link between the controllers and the actuators (pure numpy).

Per channel and control step the link may drop the packet (probability
``loss_probability``), delay it by ``delay_steps`` plus a random
``0..delay_jitter_steps`` steps, and lets nothing through during outage windows
[t1, t2). The actuator holds the last value it received (zero-order hold), so a
dropped or not-yet-arrived packet means the held value stays. A packet that
arrives after a newer one is stale and discarded (counted as late and dropped).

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
    def from_config(c: dict) -> "LinkFaultParams":
        return LinkFaultParams(float(c["loss_probability"]), int(c["delay_steps"]), int(c["delay_jitter_steps"]),
                               tuple(float(v) for v in c["outage_start_s"]), tuple(float(v) for v in c["outage_end_s"]))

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
        self.newest_sent = -1  # step of the newest packet the actuator has applied
        self.delivered = 0
        self.dropped = 0  # lost on the way, in an outage, or stale on arrival
        self.late = 0  # arrived one step or more after it was sent
        self.outage_steps = 0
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
        arrived = [pkt for pkt in self.in_flight if pkt[0] <= k] if self.in_flight else None
        if arrived:
            self.in_flight = [pkt for pkt in self.in_flight if pkt[0] > k]
            for arrival, sent, v in sorted(arrived, key=lambda a: a[1]):
                if arrival > sent:
                    self.late += 1
                if sent > self.newest_sent:
                    self.newest_sent, self.held = sent, v
                    self.delivered += 1
                else:
                    self.dropped += 1  # overtaken by a newer packet: stale
        return self.held

    def stats(self) -> dict:
        return {"delivered": self.delivered, "dropped": self.dropped, "late": self.late,
                "outage_steps": self.outage_steps}
