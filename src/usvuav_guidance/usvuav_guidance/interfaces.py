"""The extension point of usvuav_guidance: a kind of path for the ship's reference (registered by
name in the entry-point group usvuav.path, selected by ``guidance.usv.mode``, its parameters under
``usv.``: ``usvuav_msgs_py.registry`` finds it, as it finds the laws and links of usvuav_control)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol, runtime_checkable


@runtime_checkable
class ShipReference(Protocol):
    """The LVS a path builds: stepped one sample ahead by the guidance, read by every ship law."""

    finished: bool

    def state(self):
        """``lvs.LvsState``: x, y [m], psi [rad], u [m/s], r [rad/s] now."""

    def step(self, dt: float):
        """Advance by dt [s]; returns the new state."""

    @property
    def progress(self) -> float:
        """Fraction of the reference done, 0..1 (the run's progress line)."""

    @property
    def s(self) -> float:
        """Progress along the path [m] (the stall watchdog's)."""

    @property
    def off_path(self) -> float:
        """Distance of the LVS from its path [m]."""

    @property
    def eta(self) -> float:
        """The reference point's lead [m] (0 where there is none)."""


@runtime_checkable
class PathKind(Protocol):
    """A kind of path: its parameters and how it builds the reference."""

    PARAMS: Mapping
    HAS_LEGS: bool  # the drone's separation window can lie on it (Section 3.2): then it has path()

    @staticmethod
    def build(p: Mapping, start, ship) -> ShipReference:
        """The reference from the guidance node's parameters ``p`` (``usv.<key>``), the clean start
        (``lvs.LvsStart`` or None) and the ship's initial state."""

    @staticmethod
    def path(p: Mapping):
        """A path with legs (HAS_LEGS): its polyline, an ``lvs.WaypointPath`` (the drone's window is
        checked and flown on it)."""

    @staticmethod
    def duration(p: Mapping, ship_xy=None) -> float:
        """How long the reference takes [s], the ship starting at ``ship_xy`` (plant.max_steps = 0
        derives the run's cap from it)."""

    @staticmethod
    def end_point(p: Mapping):
        """(x, y) the ship must end near for the path to count as completed, or None (the LVS's last point)."""
