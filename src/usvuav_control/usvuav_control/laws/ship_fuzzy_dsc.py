"""The paper's ship law, ``adaptive_fuzzy_dsc`` (entry-point group usvuav.ship_controller): the
adaptive fuzzy DSC controller, position loop eq (16)-(28), heading loop eq (30)-(42).

Inputs per sample: the ship state [x, y, psi, u, v, r] and the LVS reference
(x_sl, y_sl, psi_sl, u_sl, r_sl). Outputs tau_u [N] and tau_r [N m].
Each loop's bandwidth and every reading of the paper: docs/equations.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from usvuav_guidance.lvs import LvsState
from usvuav_msgs_py.spec import NONNEG, POS, A, Spec

from .fuzzy_dsc import (
    AdaptiveFuzzyLoop,
    DscFilter,
    GaussianFLS,
    LoopGains,
    adaptation_values,
    adaptive_law_params,
    check_loop_params,
    clip_counted,
    loop_gain_params,
)
from .line_of_sight import SwayFilter, line_of_sight

CHANNELS = ("tau_u", "tau_r")  # the inputs, in output order

# the law's own parameters (usv_controller.<key>); delta and the actuator limits are the node's
PARAMS = {
    "k_ue": POS("position-loop gain k_ue of eq (18)"),
    "k_re": POS("heading-loop gain k_re of eq (32)"),
    "eps_u": POS("DSC filter time constant eps_u, eq (19) [s]"),
    "eps_r": POS("DSC filter time constant eps_r, eq (33) [s]"),
    "cos_min": Spec("float", "lower bound on cos(psi_se) in eq (18)", 0.0, 1.0, True, False),
    "sway_filter_s": NONNEG(
        "time constant of the low-pass on the sway v in omega (eq 17) and the line-of-sight rate (eq 32) [s], 0 = none"
    ),
    **adaptive_law_params("28"),
    **loop_gain_params("u"),
    **loop_gain_params("r"),
    "fls_u_centres": A("FLS centres mu_l for the surge input u [m/s]", 2),
    "fls_u_width": POS("FLS width sigma for u [m/s]"),
    "fls_r_centres": A("FLS centres mu_l for the yaw-rate input r [rad/s]", 2),
    "fls_r_width": POS("FLS width sigma for r [rad/s]"),
}


@dataclass(frozen=True)
class FuzzyDscShipParams:
    k_ue: float  # eq (18)
    k_re: float  # eq (32)
    delta: float  # eq (18): distance kept between the ship and the LVS ahead [m]
    eps_u: float  # eq (19)
    eps_r: float  # eq (33)
    cos_min: float  # lower bound on cos(psi_se) in eq (18)
    sway_filter_s: float  # time constant of the low-pass on v in omega and psi_sd_dot [s] (0: none)
    surge: LoopGains
    yaw: LoopGains
    fls_u_centres: tuple
    fls_u_width: float
    fls_r_centres: tuple
    fls_r_width: float
    tau_u_max: float
    tau_r_max: float

    @staticmethod
    def from_config(c: dict) -> FuzzyDscShipParams:
        return FuzzyDscShipParams(
            k_ue=float(c["k_ue"]),
            k_re=float(c["k_re"]),
            delta=float(c["delta"]),
            eps_u=float(c["eps_u"]),
            eps_r=float(c["eps_r"]),
            cos_min=float(c["cos_min"]),
            sway_filter_s=float(c["sway_filter_s"]),
            surge=LoopGains.from_config(c, "u"),
            yaw=LoopGains.from_config(c, "r"),
            fls_u_centres=tuple(float(v) for v in c["fls_u_centres"]),
            fls_u_width=float(c["fls_u_width"]),
            fls_r_centres=tuple(float(v) for v in c["fls_r_centres"]),
            fls_r_width=float(c["fls_r_width"]),
            tau_u_max=float(c["tau_u_max"]),
            tau_r_max=float(c["tau_r_max"]),
        )


@dataclass(frozen=True)
class UsvErrors:
    """Tracking errors at one sample: z_se [m] (eq 16), psi_se [rad] (eq 30), u_ue, r_re (step 2)."""

    z_se: float
    psi_se: float
    psi_sd: float
    u_ue: float
    r_re: float


class FuzzyDscShipController:
    """Discrete-time implementation of the ship controller at sample period dt
    (a ``usvuav_control.interfaces.ShipController``).

    ``saturated[ch]`` counts the samples at which channel ch's input was clipped to its
    actuator limit; ``loops`` maps each channel to its :class:`AdaptiveFuzzyLoop`.
    """

    PARAMS = PARAMS

    @classmethod
    def from_params(cls, params: dict) -> FuzzyDscShipController:
        return cls(FuzzyDscShipParams.from_config(params))

    @staticmethod
    def check_params(params: dict) -> None:
        check_loop_params(params, ("u", "r"))

    def __init__(self, p: FuzzyDscShipParams):
        self.p = p
        self.fls_u = GaussianFLS(p.fls_u_centres, p.fls_u_width)
        self.fls_r = GaussianFLS(p.fls_r_centres, p.fls_r_width)
        self.filter_u = DscFilter(p.eps_u)
        self.filter_r = DscFilter(p.eps_r)
        self.sway_filter = SwayFilter(p.sway_filter_s)
        self.surge = AdaptiveFuzzyLoop(p.surge)
        self.yaw = AdaptiveFuzzyLoop(p.yaw)
        self.loops = {"tau_u": self.surge, "tau_r": self.yaw}
        self.reset()

    @property
    def errors(self) -> UsvErrors | None:
        """The errors of the last :meth:`compute` (None before the first), built when asked for."""
        e = self._errors
        if e is not None and not isinstance(e, UsvErrors):
            e = self._errors = UsvErrors(*e)
        return e

    def reset(self) -> None:
        """Re-initialise filters, adaptive estimates and counters from the configuration."""
        for part in (self.filter_u, self.filter_r, self.surge, self.yaw):
            part.reset()
        self._errors = None
        self.sway_filter.reset()
        self.saturated = dict.fromkeys(CHANNELS, 0)
        self.held = dict.fromkeys(CHANNELS, False)

    def hold_adaptation(self, held: dict) -> None:
        """Hold channel ch's estimates (eq 28, 42) at the next sample while ``held[ch]``: what the ship
        applies on it is not this law's command (the link is down, the ship is on its safe command),
        so the error says nothing about the estimates (as at an actuator limit)."""
        self.held = {ch: bool(held.get(ch, False)) for ch in CHANNELS}

    def diagnostics(self) -> dict:
        """The estimates and their bound counts, as diagnostics key-values (``fuzzy_dsc.adaptation_values``)."""
        return adaptation_values(self.loops)

    def compute(self, ship, ref: LvsState, dt: float) -> tuple[float, float]:
        """tau_u, tau_r for ship state [x, y, psi, u, v, r] and LVS reference ``ref``."""
        p = self.p
        x, y, psi, u, v, r = map(float, ship)
        # the line of sight to the LVS (eq 16, 17, 30), the sway's wave-frequency part kept out of it
        _, _, z_se, psi_sd, psi_se, omega, psi_sd_dot = line_of_sight(x, y, psi, u, self.sway_filter(v, dt), ref)
        cos_e = max(math.cos(psi_se), p.cos_min)
        alpha_u = (p.k_ue * (z_se - p.delta) + omega) / cos_e  # eq (18)
        alpha_r = -p.k_re * psi_se + psi_sd_dot  # eq (32)

        beta_u_dot = self.filter_u.derivative(alpha_u)  # eq (19)-(20)
        beta_r_dot = self.filter_r.derivative(alpha_r)  # eq (33)-(34)
        u_ue = u - self.filter_u.beta  # step 2 error of Section 4.1
        r_re = r - self.filter_r.beta  # step 2 error of Section 4.2
        phi_u, norm_u = self.fls_u.basis_and_norm(u)
        phi_r, norm_r = self.fls_r.basis_and_norm(r)
        gamma_u = 0.5 * (v * v + r * r) + norm_u + 1.0  # eq (23)
        gamma_r = 0.5 * (v * v + u * u) + norm_r + 1.0  # eq (37)
        tau_u = self.surge.compute(u_ue, beta_u_dot, gamma_u, phi=phi_u)  # eq (26)-(27)
        tau_r = self.yaw.compute(r_re, beta_r_dot, gamma_r, phi=phi_r)  # eq (40)-(41)
        tau_u, sat_u = clip_counted(tau_u, -p.tau_u_max, p.tau_u_max, self.saturated, "tau_u")
        tau_r, sat_r = clip_counted(tau_r, -p.tau_r_max, p.tau_r_max, self.saturated, "tau_r")

        self.surge.adapt(dt, sat_u or self.held["tau_u"])  # eq (28)
        self.yaw.adapt(dt, sat_r or self.held["tau_r"])  # eq (42)
        self.filter_u.advance(alpha_u, dt)
        self.filter_r.advance(alpha_r, dt)
        self._errors = (z_se, psi_se, psi_sd, u_ue, r_re)  # UsvErrors when read
        return tau_u, tau_r
