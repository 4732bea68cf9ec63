"""``hysteresis`` (entry-point group usvuav.link): the hysteresis quantizer of eq (8), the link of the
paper's proposed scheme."""

from __future__ import annotations

import math

from usvuav_msgs_py.spec import POS, Spec

# eq (8)'s density and dead zone: the hysteresis quantizer's, and the static logarithmic one's (links/logarithmic.py)
DENSITY_PARAMS = {
    "rho": Spec("float", "quantization density rho, eq (8)", 0.0, 1.0, True, True),
    "u_min": POS("dead zone u_min, eq (8) [the channel's unit: N or N m]"),
}


def check_density(rho: float, u_min: float) -> None:
    """ValueError unless 0 < rho < 1 and u_min > 0, both finite."""
    if not (0.0 < rho < 1.0) or not math.isfinite(rho):
        raise ValueError(f"rho must be in (0, 1), got {rho}")
    if not (u_min > 0.0) or not math.isfinite(u_min):
        raise ValueError(f"u_min must be > 0, got {u_min}")


class HysteresisQuantizer:
    """Hysteresis quantizer of eq (8) (Zhou, Wen, Yang, IEEE TAC 2014) in relay form.

    Levels u_j = rho^(1-j) u_min (j = 1, 2, ...), delta = (1-rho)/(1+rho).
    Magnitude levels l_0 = 0, l_1 = u_1, l_2 = u_1 (1+delta), l_3 = u_2, ...
    From level k the output steps up when |u| exceeds ``up(k)`` and down when
    |u| falls to ``down(k)`` or below; otherwise it holds (the "Q(t^-)" case of eq 8).
    This is the memory form of eq (8): it equals the du-sign rule wherever u is
    monotone and does not chatter on a noisy signal (reference sheet section 3).
    """

    PARAMS = DENSITY_PARAMS

    @classmethod
    def from_params(cls, p: dict) -> HysteresisQuantizer:
        return cls(p["rho"], p["u_min"])

    def __init__(self, rho: float, u_min: float):
        check_density(rho, u_min)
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
