"""``pass_through`` (entry-point group usvuav.link): every sample sent unchanged, the continuous link
of the scheme [42] of Table 1."""

from __future__ import annotations


class PassThrough:
    """Every sample is sent unchanged (the adaptive fuzzy scheme [42])."""

    PARAMS: dict = {}

    @classmethod
    def from_params(cls, p: dict) -> PassThrough:
        return cls()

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
