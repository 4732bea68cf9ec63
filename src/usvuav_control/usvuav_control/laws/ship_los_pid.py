"""``los_pid`` (entry-point group usvuav.ship_controller): the classic baseline of the ship, LOS
guidance with PID surge and heading control (Fossen, *Handbook of Marine Craft Hydrodynamics and
Motion Control*, 2011: ch. 10.3 line of sight for target tracking, ch. 12.2 PID with pole placement).

- Guidance: the line of sight to the LVS, the same geometry the paper's law follows
  (``line_of_sight``: psi_sd, its rate from the relative velocity, the sway low-passed), so that the
  comparison is one of control laws.
- Surge: a speed command from the along-track gap, u_d = omega + k_s (z_se - delta) (the LVS's speed
  along the line of sight plus a closing speed, the outer loop at rate k_s), held by a PI on u with
  the nominal linear damping fed forward: tau_u = d_u1 u_d + kp e_u + ki int(e_u).
- Heading: a PID on psi_sd - psi with the line of sight's rate, low-passed (the derivative filter,
  rate_filter_s), as the rate reference r_d and the nominal yaw damping fed forward:
  tau_r = d_r1 r_d + kp e_psi + ki int(e_psi) + kd (r_d - r).
- Gains by pole placement on the nominal ship (its priors: m_u, d_u1, m_r, d_r1), at the bandwidths
  the paper's law's loops run at (docs/equations.md, "Baselines"): the speed loop's poles at
  s^2 + 2 zeta_u omega_u s + omega_u^2, the heading's at (s^2 + 2 zeta_r omega_r s + omega_r^2)(s +
  integral_ratio omega_r). Anti-windup: ``pid.PidAxis``.
"""

from __future__ import annotations

from dataclasses import dataclass

from usvuav_msgs_py.params import prefixed
from usvuav_msgs_py.spec import NONNEG, POS, Spec

from .line_of_sight import SwayFilter, line_of_sight
from .pid import PidAxis, PidGains, pi_first_order, pid_diagnostics, pid_second_order

PREFIX = "los_pid."
PARAMS = {
    f"{PREFIX}{k}": v
    for k, v in {
        "k_s": POS("along-track gain k_s: the closing speed per metre of gap beyond delta [1/s]"),
        "surge_omega": POS("natural frequency of the speed loop's poles [rad/s]"),
        "surge_zeta": POS("damping ratio of the speed loop's poles"),
        "heading_omega": POS("natural frequency of the heading loop's complex poles [rad/s]"),
        "heading_zeta": POS("damping ratio of the heading loop's complex poles"),
        "integral_ratio": Spec("float", "the heading's integral pole over heading_omega", 0.0, 1.0, False, True),
        "prior_m_u": POS("surge mass m_u of the nominal ship the gains are placed on [kg]"),
        "prior_d_u1": NONNEG("linear surge damping d_u1 of the nominal ship [kg/s]"),
        "prior_m_r": POS("yaw inertia m_r of the nominal ship [kg m^2]"),
        "prior_d_r1": NONNEG("linear yaw damping d_r1 of the nominal ship [kg m^2/s]"),
        "sway_filter_s": NONNEG("time constant of the low-pass on the sway v in the line of sight [s], 0 = none"),
        "rate_filter_s": NONNEG(
            "time constant of the low-pass on the line of sight's rate, the heading's rate reference "
            "(the derivative filter of a PID) [s], 0 = none"
        ),
        "integral_limit_u": Spec(
            "float", "bound on the speed loop's integral term, as a fraction of tau_u_max", 0.0, 1.0, True, False
        ),
        "integral_limit_r": Spec(
            "float", "bound on the heading loop's integral term, as a fraction of tau_r_max", 0.0, 1.0, True, False
        ),
    }.items()
}
CHANNELS = ("tau_u", "tau_r")


@dataclass(frozen=True)
class LosPidErrors:
    """The law's errors at one sample: z_se [m], psi_se [rad] (eq 30), the speed error e_u [m/s]."""

    z_se: float
    psi_se: float
    e_u: float


class LosPidShipController:
    """The ship's LOS + PID baseline (a ``usvuav_control.interfaces.ShipController``)."""

    PARAMS = PARAMS

    @classmethod
    def from_params(cls, params: dict) -> LosPidShipController:
        return cls(params)

    @staticmethod
    def check_params(params: dict) -> None:
        """Gains that pole placement cannot give with positive proportional and derivative terms."""
        p = prefixed(params, PREFIX)
        d_u = p["prior_d_u1"] / p["prior_m_u"]
        if 2.0 * p["surge_zeta"] * p["surge_omega"] <= d_u:
            raise ValueError(
                f"{PREFIX}surge_omega = {p['surge_omega']:g} is not allowed (surge_zeta "
                f"{p['surge_zeta']:g}): 2 surge_zeta surge_omega must exceed prior_d_u1 / prior_m_u = "
                f"{d_u:.3g} 1/s, or the speed loop's proportional gain is negative"
            )
        d_r = p["prior_d_r1"] / p["prior_m_r"]
        if (2.0 * p["heading_zeta"] + p["integral_ratio"]) * p["heading_omega"] < d_r:
            raise ValueError(
                f"{PREFIX}heading_omega = {p['heading_omega']:g} is not allowed (heading_zeta "
                f"{p['heading_zeta']:g}, integral_ratio {p['integral_ratio']:g}): (2 heading_zeta + "
                f"integral_ratio) heading_omega must be at least prior_d_r1 / prior_m_r = {d_r:.3g} 1/s, "
                "or the heading's derivative gain is negative"
            )

    def __init__(self, params: dict):
        p = prefixed(params, PREFIX)
        self.p = p
        self.delta = float(params["delta"])
        self.limits = (float(params["tau_u_max"]), float(params["tau_r_max"]))
        kp_u, ki_u = pi_first_order(p["prior_m_u"], p["prior_d_u1"], p["surge_omega"], p["surge_zeta"])
        kp_r, ki_r, kd_r = pid_second_order(
            p["prior_m_r"],
            p["prior_d_r1"],
            p["heading_omega"],
            p["heading_zeta"],
            p["integral_ratio"] * p["heading_omega"],
        )
        self.surge = PidAxis(PidGains(kp_u, ki_u, 0.0, p["integral_limit_u"] * self.limits[0]))
        self.yaw = PidAxis(PidGains(kp_r, ki_r, kd_r, p["integral_limit_r"] * self.limits[1]))
        self.axes = {"tau_u": self.surge, "tau_r": self.yaw}
        self.sway_filter = SwayFilter(p["sway_filter_s"])
        self.rate_filter = SwayFilter(p["rate_filter_s"])  # (the same exact first-order low-pass)
        self.reset()

    @property
    def gains(self) -> dict:
        """{channel: PidGains} as placed (docs/equations.md, "Baselines")."""
        return {ch: ax.g for ch, ax in self.axes.items()}

    @property
    def errors(self) -> LosPidErrors | None:
        return self._errors

    def reset(self) -> None:
        for ax in self.axes.values():
            ax.reset()
        self.sway_filter.reset()
        self.rate_filter.reset()
        self._errors = None
        self.saturated = dict.fromkeys(CHANNELS, 0)
        self.held = dict.fromkeys(CHANNELS, False)

    def hold_adaptation(self, held: dict) -> None:
        """Hold channel ch's integrator at the next sample while ``held[ch]`` (the ship applies its safe
        command, not this law's: integrating the error would wind it up)."""
        self.held = {ch: bool(held.get(ch, False)) for ch in CHANNELS}

    def diagnostics(self) -> dict:
        return pid_diagnostics(self.axes)

    def compute(self, ship, ref, dt: float) -> tuple[float, float]:
        """tau_u, tau_r for ship state [x, y, psi, u, v, r] and LVS reference ``ref``."""
        p = self.p
        x, y, psi, u, v, r = map(float, ship)
        _, _, z_se, psi_sd, psi_se, omega, psi_sd_dot = line_of_sight(x, y, psi, u, self.sway_filter(v, dt), ref)
        u_d = omega + p["k_s"] * (z_se - self.delta)  # the speed the along-track gap asks for
        e_u = u_d - u
        tau_u, sat_u = self.surge(
            e_u, 0.0, dt, p["prior_d_u1"] * u_d, -self.limits[0], self.limits[0], hold=self.held["tau_u"]
        )
        e_psi = -psi_se  # psi_sd - psi, wrapped
        r_d = self.rate_filter(psi_sd_dot, dt)  # the rate reference, through the derivative filter
        tau_r, sat_r = self.yaw(
            e_psi, r_d - r, dt, p["prior_d_r1"] * r_d, -self.limits[1], self.limits[1], hold=self.held["tau_r"]
        )
        self.saturated["tau_u"] += sat_u
        self.saturated["tau_r"] += sat_r
        self._errors = LosPidErrors(z_se, psi_se, e_u)
        return tau_u, tau_r
