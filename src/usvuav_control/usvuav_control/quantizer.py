"""Link modes between a controller and its actuator: eq (8) hysteresis quantizer,
the static event trigger of the comparison scheme [41], and pass-through [42].

All three share one interface: ``q = link(u)`` per control sample, with
``transmissions`` counting how often the delivered value changed.
"""
from __future__ import annotations

import math


class HysteresisQuantizer:
    """Hysteresis quantizer of eq (8) (Zhou, Wen, Yang, IEEE TAC 2014) in relay form.

    Levels u_j = rho^(1-j) u_min (j = 1, 2, ...), delta = (1-rho)/(1+rho).
    Magnitude levels l_0 = 0, l_1 = u_1, l_2 = u_1 (1+delta), l_3 = u_2, ...
    From level k the output steps up when |u| exceeds ``up(k)`` and down when
    |u| falls to ``down(k)`` or below; otherwise it holds (the "Q(t^-)" case of eq 8).
    This is the memory form of eq (8): it equals the du-sign rule wherever u is
    monotone and does not chatter on a noisy signal (reference sheet section 3).
    """

    def __init__(self, rho: float, u_min: float):
        if not (0.0 < rho < 1.0) or not math.isfinite(rho):
            raise ValueError(f"rho must be in (0, 1), got {rho}")
        if not (u_min > 0.0) or not math.isfinite(u_min):
            raise ValueError(f"u_min must be > 0, got {u_min}")
        self.rho = float(rho)
        self.u_min = float(u_min)
        self.delta = (1.0 - rho) / (1.0 + rho)  # hbar of eq (8)
        self.reset()

    def reset(self) -> None:
        self.k = 0  # current magnitude level index
        self.sign = 0.0
        self.output = 0.0
        self.transmissions = 0
        # level(k), up(k), down(k) by index, filled as the levels are reached (down(0) unused)
        self._levels, self._ups, self._downs = [0.0], [self.up(0)], [0.0]

    def _extend(self, k: int) -> None:
        """Tabulate the levels and thresholds up to index k."""
        for i in range(len(self._ups), k + 1):
            self._levels.append(self.level(i))
            self._ups.append(self.up(i))
            self._downs.append(self.down(i))

    def u_j(self, j: int) -> float:
        """Quantization level u_j = rho^(1-j) u_min, j >= 1."""
        return self.u_min * self.rho ** (1 - j)

    def level(self, k: int) -> float:
        """Magnitude of level index k: l_0 = 0, l_(2j-1) = u_j, l_(2j) = u_j (1+delta)."""
        if k == 0:
            return 0.0
        j = (k + 1) // 2
        return self.u_j(j) if k % 2 == 1 else self.u_j(j) * (1.0 + self.delta)

    def up(self, k: int) -> float:
        """Threshold on |u| above which level k steps up to k+1."""
        if k == 0:
            return self.u_min
        j = (k + 1) // 2
        return self.u_j(j) / (1.0 - self.delta) if k % 2 == 1 else self.u_j(j + 1)

    def down(self, k: int) -> float:
        """Threshold on |u| below which level k (k >= 1) steps down to k-1."""
        j = (k + 1) // 2
        return self.u_j(j) / (1.0 + self.delta) if k % 2 == 1 else self.u_j(j)

    def __call__(self, u: float) -> float:
        a = abs(u)
        s = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)
        k = self.k
        if k > 0 and s != self.sign:
            k = 0  # a change of sign goes through 0
        if k == 0:
            self.sign = s
        ups, downs = self._ups, self._downs
        while a > ups[k]:  # up(k)
            k += 1
            if k == len(ups):
                self._extend(k)
        while k > 0 and a <= downs[k]:  # down(k); eq (8): falling intervals are closed above
            k -= 1
        self.k = k
        q = self.sign * self._levels[k] if k > 0 else 0.0
        if q != self.output:
            self.transmissions += 1
        self.output = q
        return q


class StaticEventTrigger:
    """Static event trigger of the comparison scheme [41].

    A new value is sent when |tau(t) - tau(t_k)| >= d |tau(t)| + m; otherwise the
    last sent value tau(t_k) is held. The first sample is always sent.
    """

    def __init__(self, d: float, m: float):
        if not (0.0 < d < 1.0):
            raise ValueError(f"d must be in (0, 1), got {d}")
        if not (m > 0.0):
            raise ValueError(f"m must be > 0, got {m}")
        self.d = float(d)
        self.m = float(m)
        self.reset()

    def reset(self) -> None:
        self.output = 0.0
        self.transmissions = 0
        self._started = False

    def fires(self, u: float) -> bool:
        """The trigger rule alone: True when u would be sent now."""
        return (not self._started) or abs(u - self.output) >= self.d * abs(u) + self.m

    def __call__(self, u: float) -> float:
        if self.fires(u):
            self._started = True
            if u != self.output:
                self.transmissions += 1
            self.output = u
        return self.output


class PassThrough:
    """Every sample is sent unchanged (the adaptive fuzzy scheme [42])."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self.output = 0.0
        self.transmissions = 0

    def __call__(self, u: float) -> float:
        if u != self.output:
            self.transmissions += 1
        self.output = u
        return u


def make_link(mode: str, cfg: dict):
    """Build a link for one channel. ``mode`` is hysteresis | static_trigger | pass_through."""
    if mode == "hysteresis":
        return HysteresisQuantizer(cfg["rho"], cfg["u_min"])
    if mode == "static_trigger":
        return StaticEventTrigger(cfg["trigger_d"], cfg["trigger_m"])
    if mode == "pass_through":
        return PassThrough()
    raise ValueError(f"unknown link mode {mode!r}: use hysteresis, static_trigger or pass_through")
