"""Message hygiene: a message with NaN or infinite values, a stamp from the past or too
far in the future, or a wrong frame is dropped, counted and logged (throttled), never used."""

from __future__ import annotations

import math

FAR_FUTURE_NS = 60 * 1_000_000_000  # a stamp more than 60 s of sim time ahead is not plausible


class Hygiene:
    """Per-node counters of rejected messages and the check that fills them."""

    KINDS = ("non_finite", "stale_stamp", "future_stamp", "wrong_frame")

    def __init__(self, logger, on_change=None):
        self.logger = logger
        self.counts = dict.fromkeys(self.KINDS, 0)
        self.on_change = on_change  # called after every rejection (to publish the counts)

    @property
    def rejected(self) -> int:
        return sum(self.counts.values())

    def reject(self, kind: str, what: str) -> bool:
        self.counts[kind] += 1
        self.logger.warn(
            f"{what}: {kind.replace('_', ' ')} message dropped (total {self.counts[kind]})", throttle_duration_sec=1.0
        )
        if self.on_change is not None:
            self.on_change()
        return False

    def ok(
        self,
        what: str,
        values,
        frame: str | None = None,
        expected_frame: str | None = None,
        t_ns: int | None = None,
        now_ns: int | None = None,
        front_ns: int | None = None,
    ) -> bool:
        """True if the message may be used; else counts the reason and returns False.

        ``now_ns`` is the step the node is at: stamps before it are stale, stamps more than
        FAR_FUTURE_NS after it, or after ``front_ns`` when later (the newest stamp the node
        has accepted: a restarted node catching up on replayed history is behind the
        messages it is given), are from the far future."""
        if not all(math.isfinite(v) for v in values):
            return self.reject("non_finite", what)
        if expected_frame is not None and frame != expected_frame:
            return self.reject("wrong_frame", what)
        if t_ns is not None and now_ns is not None:
            if t_ns < now_ns:
                return self.reject("stale_stamp", what)
            if t_ns > max(now_ns, front_ns if front_ns is not None else now_ns) + FAR_FUTURE_NS:
                return self.reject("future_stamp", what)
        return True

    def values(self, prefix: str = "") -> dict:
        return {f"{prefix}{k}": v for k, v in self.counts.items()}
