"""The extension points of usvuav_control: what a ship law, an aircraft law and a link are.

An implementation is a class with these members, registered by name in its package's entry-point
group (``usvuav_msgs_py.registry``); the nodes and ``usvuav_sim.run.closed_loop.ClosedLoop`` build
it through ``usvuav_control.factories``. Each owns its parameters: ``PARAMS`` maps a key (relative
to where the selector puts it: the controller node's own parameters for a law, the channel's
``<channel>.`` for a link) to a ``usvuav_msgs_py.spec.Spec`` (type, range, description and, for an
outside package, a default); ``check_params(params)``, when present, raises ValueError naming a key
for a rule between them. Everything is SI, angles in radians.

Diagnostics: a mapping of names to numbers published on /diagnostics every
``diagnostics_period_s``; keys ``<channel>.<state>`` with ``<channel>.<state>.at_bound`` (samples at a
bound) and ``samples`` become metrics.json's ``adaptation`` block (the fuzzy laws' hat-lambda,
hat-Gamma and W^T phi; a PID's integrators).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable


@runtime_checkable
class ShipController(Protocol):
    """A ship law: the ship's state and its virtual leader's (the LVS's) to tau_u [N], tau_r [N m]."""

    PARAMS: Mapping

    @classmethod
    def from_params(cls, params: Mapping) -> ShipController:
        """The law from its node's validated parameters (its own and the node's: delta, the limits)."""

    def compute(self, ship: Sequence[float], ref, dt: float) -> tuple[float, float]:
        """(tau_u, tau_r) for the state [x, y, psi, u, v, r] and ``ref`` (x, y, psi, u, r of the LVS:
        ``usvuav_guidance.lvs.LvsState``), one sample of period ``dt`` [s]."""

    def reset(self) -> None:
        """Back to the state of a new run."""

    @property
    def errors(self):
        """The law's own errors of the last compute (a small dataclass), None before the first."""

    def diagnostics(self) -> dict:
        """Its internal states now, as diagnostics key-values (module docstring)."""

    # Optional (not part of the protocol's check): ``hold_adaptation(held: dict) -> None``, called before
    # ``compute`` when the link has faults, ``held[ch]`` True where the ship applied an old command over
    # the step before (its safe command): a law with estimates or integrators holds them on those
    # channels, as at an actuator limit (usv_controller_node; docs/equations.md, "Commands that grow old").


@runtime_checkable
class AircraftController(Protocol):
    """A drone law: the quadrotor's state and its virtual leader's (the LVA's) to F_f [N] and the
    three moments (tau_phi, tau_theta [N, the model's moment over the arm], tau_psi [N m])."""

    PARAMS: Mapping

    @classmethod
    def from_params(cls, params: Mapping) -> AircraftController:
        """The law from its node's validated parameters (its own and the node's: m, g, the limits)."""

    def compute(self, uav: Sequence[float], ref, psi_ref: float, dt: float) -> tuple[float, float, float, float]:
        """(F_f, tau_phi, tau_theta, tau_psi) for the 12-state ``uav`` [x, y, z, phi, theta, psi, xdot,
        ydot, zdot, phi_dot, theta_dot, psi_dot], ``ref`` (x, y, z, vx, vy, vz, psi, r of the LVA, earth
        frame) and the heading reference ``psi_ref`` (eq 15, ``usvuav_control.heading``)."""

    def reset(self) -> None:
        """Back to the state of a new run."""

    @property
    def errors(self):
        """The law's own errors of the last compute, None before the first."""

    def diagnostics(self) -> dict:
        """Its internal states now, as diagnostics key-values (module docstring)."""


@runtime_checkable
class Link(Protocol):
    """One channel of the communication link: the controller's command in, what the actuator gets out."""

    PARAMS: Mapping
    transmissions: int  # changes of the delivered value so far (a first non-zero value counts)

    @classmethod
    def from_params(cls, params: Mapping) -> Link:
        """The link from its channel's validated parameters (keys without the ``<channel>.`` prefix)."""

    def __call__(self, u: float) -> float:
        """The value delivered this sample for command ``u``."""

    def reset(self) -> None:
        """Back to the state of a new run (nothing sent yet, the actuator at 0)."""
