"""``static_trigger`` (entry-point group usvuav.link): the static event trigger of the comparison
scheme [41] of Table 1."""

from __future__ import annotations

from usvuav_msgs_py.spec import POS, Spec


class StaticEventTrigger:
    """Static event trigger of the comparison scheme [41].

    A new value is sent when |tau(t) - tau(t_k)| >= d |tau(t)| + m; otherwise the
    last sent value tau(t_k) is held. The first sample is always sent.
    """

    PARAMS = {
        "trigger_d": Spec("float", "static trigger relative threshold d", 0.0, 1.0, True, True),
        "trigger_m": POS("static trigger absolute threshold m [the channel's unit: N or N m]"),
    }

    @classmethod
    def from_params(cls, p: dict) -> StaticEventTrigger:
        return cls(p["trigger_d"], p["trigger_m"])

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
