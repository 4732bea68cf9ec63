"""``uniform`` (entry-point group usvuav.link): a uniform (mid-tread) quantizer without memory,
q(u) = step round(u / step), halves rounded away from zero: the baseline a reviewer puts beside a logarithmic one (levels evenly
spaced, so the relative resolution is fine at large commands and coarse at small ones; the dead zone
is |u| < step / 2)."""

from __future__ import annotations

import math

from usvuav_msgs_py.spec import POS


class UniformQuantizer:
    """q(u) = sign(u) step n, n the nearest whole number to |u| / step (halves up): each level holds the
    commands within half a step of it, |u| < step / 2 gives 0. A non-finite command is not sent (the
    actuator keeps the last value)."""

    PARAMS = {
        "step": POS(
            "level spacing of the uniform quantizer [the channel's unit: N or N m]; by the density rule "
            "(docs/equations.md, \"Baselines\"): the hysteresis quantizer's level spacing at the channel's "
            "steady command"
        ),
    }

    @classmethod
    def from_params(cls, p: dict) -> UniformQuantizer:
        return cls(p["step"])

    def __init__(self, step: float):
        if not (step > 0.0) or not math.isfinite(step):
            raise ValueError(f"step must be > 0, got {step}")
        self.step = float(step)
        self.reset()

    def reset(self) -> None:
        self.output = 0.0
        self.transmissions = 0

    def __call__(self, u: float) -> float:
        if not math.isfinite(u):
            return self.output
        a, step = abs(u), self.step
        n = math.floor(a / step)
        if a - n * step >= 0.5 * step:  # the remainder decides, exactly at the half (no 1/2 added to a/step)
            n += 1
        q = math.copysign(n * step, u) if n else 0.0
        if q != self.output:
            self.transmissions += 1
        self.output = q
        return q
