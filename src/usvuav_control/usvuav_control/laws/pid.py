"""A PID axis with anti-windup and the pole-placement rules that set its gains: the building block of
the classic baselines (``ship_los_pid``, ``aircraft_cascaded_pid``).

Anti-windup (Astrom and Hagglund, *Advanced PID Control*, 2006, ch. 3.5): conditional integration,
the integrator holds while the output is clipped at an actuator limit and the error would drive it
further; and the integral term is clamped to a fraction of the actuator's range, so that a long
outage or a large transient never leaves a wound-up integrator behind.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PidGains:
    kp: float  # on the error
    ki: float  # on its integral [per s]
    kd: float = 0.0  # on the error's rate (measured, never differentiated here)
    i_max: float = float("inf")  # |integral term| <= i_max, in the output's unit


class PidAxis:
    """u = ff + kp e + I + kd e_rate, clipped to [lo, hi]; I = ki integral(e) with anti-windup.

    ``at_bound`` counts the samples at which the anti-windup held or clamped the integrator;
    ``integral`` is the integral term I (the output's unit).
    """

    def __init__(self, g: PidGains):
        self.g = g
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self.at_bound = 0
        self.samples = 0

    def output(self, e: float, e_rate: float, ff: float) -> float:
        """u before any limit, for error ``e`` and its rate ``e_rate``."""
        g = self.g
        return ff + g.kp * e + self.integral + g.kd * e_rate

    def advance(self, e: float, dt: float, held: bool = False) -> None:
        """The integrator over one sample of ``dt`` [s] (explicit Euler: ki dt << 1 here), held when
        ``held`` (conditional integration: the output is at a limit and ``e`` drives it further)."""
        self.samples += 1
        if held:
            self.at_bound += 1
            return
        g = self.g
        i = self.integral + g.ki * e * dt
        if abs(i) > g.i_max:
            self.at_bound += 1
            i = g.i_max if i > 0.0 else -g.i_max
        self.integral = i

    def __call__(
        self, e: float, e_rate: float, dt: float, ff: float, lo: float, hi: float, hold: bool = False
    ) -> tuple[float, bool]:
        """(u clipped to [lo, hi], whether it was clipped) for error ``e`` and its rate ``e_rate``, one
        sample of ``dt`` [s] with the integrator then advanced (not while ``hold``: the vehicle is not
        applying this axis's command)."""
        u = self.output(e, e_rate, ff)
        if hold:  # (not at a bound: the vehicle is on its safe command, the integral stays as it is)
            self.samples += 1
        else:
            self.advance(e, dt, held=(u > hi and e > 0.0) or (u < lo and e < 0.0))
        return (min(max(u, lo), hi), u > hi or u < lo)


def pi_first_order(mass: float, damping: float, omega: float, zeta: float) -> tuple[float, float]:
    """(kp, ki) of a PI on the speed of ``mass x' + damping x = u`` placing the closed loop's poles at
    s^2 + 2 zeta omega s + omega^2: kp = 2 zeta omega mass - damping, ki = omega^2 mass."""
    return 2.0 * zeta * omega * mass - damping, omega * omega * mass


def pid_second_order(mass: float, damping: float, omega: float, zeta: float, omega_i: float) -> tuple:
    """(kp, ki, kd) of a PID on the position of ``mass x'' + damping x' = u`` placing the closed loop's
    poles at (s^2 + 2 zeta omega s + omega^2)(s + omega_i) (Fossen, *Handbook of Marine Craft
    Hydrodynamics and Motion Control*, 2011, ch. 12.2: pole placement, the integral pole ``omega_i``
    about a tenth of omega)."""
    kd = mass * (2.0 * zeta * omega + omega_i) - damping
    kp = mass * (omega * omega + 2.0 * zeta * omega * omega_i)
    ki = mass * omega * omega * omega_i
    return kp, ki, kd


def pid_diagnostics(axes: dict) -> dict:
    """Diagnostics key-values of PID axes (``usvuav_control.interfaces``): ``<channel>.integral`` (the
    integral term), ``<channel>.integral.at_bound`` and ``samples``: metrics.json's adaptation block."""
    out = {}
    for ch, ax in axes.items():
        out[f"{ch}.integral"] = ax.integral
        out[f"{ch}.integral.at_bound"] = ax.at_bound
    out["samples"] = next(iter(axes.values())).samples if axes else 0
    return out
