"""``logarithmic`` (entry-point group usvuav.link): the static logarithmic quantizer of Fu and Xie
("The sector bound approach to quantized feedback control", IEEE TAC 50(11), 2005), eq (8)'s levels
without its hysteresis: what the hysteresis buys is what this link costs in chattering.

Levels u_j = rho^(1-j) u_min (j = 1, 2, ...), delta = (1 - rho)/(1 + rho) as in eq (8); q(u) = u_j
when u_j / (1 + delta) < |u| <= u_j / (1 - delta) (the intervals tile the axis), 0 in the dead zone
|u| <= u_min / (1 + delta), odd in u. It takes the channel's ``rho`` and ``u_min``, the hysteresis
quantizer's (the same density rule).
"""

from __future__ import annotations

import math

from .hysteresis import DENSITY_PARAMS, check_density


class LogarithmicQuantizer:
    """The memoryless logarithmic quantizer (module docstring); ``q(u)`` depends on u alone."""

    PARAMS = DENSITY_PARAMS  # the channel's rho and u_min, the hysteresis quantizer's

    @classmethod
    def from_params(cls, p: dict) -> LogarithmicQuantizer:
        return cls(p["rho"], p["u_min"])

    def __init__(self, rho: float, u_min: float):
        check_density(rho, u_min)
        self.rho, self.u_min = float(rho), float(u_min)
        self.delta = (1.0 - rho) / (1.0 + rho)
        self._log_rho = math.log(rho)
        self.reset()

    def reset(self) -> None:
        self.output = 0.0
        self.transmissions = 0

    def u_j(self, j: int) -> float:
        """Level u_j = rho^(1-j) u_min, j >= 1."""
        return self.u_min * self.rho ** (1 - j)

    def level_index(self, a: float) -> int:
        """j of the level that holds |u| = a (0: the dead zone)."""
        if a <= self.u_min / (1.0 + self.delta):
            return 0
        # the smallest j with a <= u_j / (1 - delta), from the logarithm, then made exact at the boundaries
        j = max(1, math.ceil(1.0 - math.log(a * (1.0 - self.delta) / self.u_min) / self._log_rho))
        while j > 1 and a <= self.u_j(j - 1) / (1.0 - self.delta):
            j -= 1
        while a > self.u_j(j) / (1.0 - self.delta):
            j += 1
        return j

    def __call__(self, u: float) -> float:
        if not math.isfinite(u):  # not sent: the actuator keeps the last value
            return self.output
        j = self.level_index(abs(u))
        q = math.copysign(self.u_j(j), u) if j else 0.0
        if q != self.output:
            self.transmissions += 1
        self.output = q
        return q
