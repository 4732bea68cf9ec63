"""Matching messages of several topics by stamp (the lock-step join)."""

from __future__ import annotations


class StampSync:
    """Holds the latest few messages of each slot by stamp; a stamp is complete when
    every slot has it. Messages of one topic can run ahead of another's (the
    guidance publishes one step ahead), so each slot keeps a short history."""

    def __init__(self, slots, keep: int = 16):
        self.slots = tuple(slots)
        self.keep = keep
        self.data = {s: {} for s in self.slots}
        self.last_done = -1

    def put(self, slot: str, t_ns: int, value):
        """Store a value; returns (t, {slot: value}) if stamp t is now complete and new, else None."""
        if t_ns <= self.last_done:
            return None
        d = self.data[slot]
        d[t_ns] = value
        if len(d) > self.keep:
            del d[min(d)]
        if all(t_ns in self.data[s] for s in self.slots):
            out = {s: self.data[s][t_ns] for s in self.slots}
            self.last_done = t_ns
            for s in self.slots:  # forget what is now in the past
                for t in [t for t in self.data[s] if t <= t_ns]:
                    del self.data[s][t]
            return t_ns, out
        return None

    def newest(self, slot: str) -> int:
        """Newest stamp held for a slot (-1 if none)."""
        d = self.data[slot]
        return max(d) if d else -1

    def get(self, slot: str, t_ns: int):
        return self.data[slot].get(t_ns)
