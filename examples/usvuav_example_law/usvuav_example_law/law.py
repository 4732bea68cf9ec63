"""``example_pd`` (entry-point group usvuav.ship_controller): a PD law on the line of sight to the LVS.

- Surge: the speed the along-track gap asks for, u_d = omega + k_s (z_se - delta) (omega: the LVS's
  speed along the line of sight), held by a P loop with the nominal damping fed forward:
  tau_u = f_u(u_d) + k_u m_u (u_d - u) [N], f_u(u) = d_u1 (u + c_u2 |u| u + c_u3 u^3) (eq 3).
- Heading: tau_r = f_r(psi_sd_dot) + m_r (k_heading e_psi + k_rate (psi_sd_dot - r)) [N m],
  e_psi = psi_sd - psi; on the nominal ship, linearised, e'' + (k_rate + d_r1 / m_r) e' + k_heading e = 0.
No integrator: a force the feed-forward misses (the waves' drift, a heavier ship) stays as a gap of
at most (that force) / (k_u m_u k_s) beyond delta. Both outputs clipped to the node's tau_u_max, tau_r_max.
"""

from __future__ import annotations

from dataclasses import dataclass

from usvuav_control.laws.line_of_sight import SwayFilter, line_of_sight
from usvuav_msgs_py.spec import NONNEG, POS

PREFIX = "example_pd."
PARAMS = {
    PREFIX + k: v
    for k, v in {
        "k_s": POS("along-track gain: the closing speed per metre of gap beyond delta [1/s]", default=0.3),
        "k_u": POS("rate of the speed loop on the nominal ship, at least 3 k_s [1/s]", default=1.0),
        "k_heading": POS("yaw acceleration asked per radian of heading error [1/s^2]", default=0.22),
        "k_rate": POS("yaw acceleration asked per rad/s of yaw-rate error [1/s]", default=0.75),
        "prior_m_u": POS("surge mass m_u of the nominal ship [kg]", default=1.2e5),
        "prior_d_u1": NONNEG("linear surge damping d_u1 of the nominal ship [kg/s]", default=2.15e4),
        "prior_c_u2": NONNEG("quadratic surge damping over linear, d_u2 / d_u1 [s/m]", default=0.2),
        "prior_c_u3": NONNEG("cubic surge damping over linear, d_u3 / d_u1 [s^2/m^2]", default=0.1),
        "prior_m_r": POS("yaw inertia m_r of the nominal ship [kg m^2]", default=6.36e7),
        "prior_d_r1": NONNEG("linear yaw damping d_r1 of the nominal ship [kg m^2/s]", default=8.02e6),
        "prior_c_r2": NONNEG("quadratic yaw damping over linear, d_r2 / d_r1 [s]", default=0.2),
        "prior_c_r3": NONNEG("cubic yaw damping over linear, d_r3 / d_r1 [s^2]", default=0.1),
        "sway_filter_s": NONNEG(
            "time constant of the low-pass on the sway v in the line of sight [s], 0 = none", default=5.0
        ),
    }.items()
}


@dataclass(frozen=True)
class PdErrors:
    """The law's errors at one sample: z_se [m], psi_se = psi - psi_sd [rad], e_u = u_d - u [m/s]."""

    z_se: float
    psi_se: float
    e_u: float


def damping(d1: float, c2: float, c3: float, x: float) -> float:
    """f(x) = d1 (x + c2 |x| x + c3 x^3): the nominal ship's damping of eq (3) [N or N m]."""
    return d1 * (x + c2 * abs(x) * x + c3 * x * x * x)


def clip(v: float, limit: float) -> tuple[float, bool]:
    """(v clipped to [-limit, limit], whether it was clipped)."""
    return max(-limit, min(limit, v)), abs(v) > limit


class PdShipController:
    """The PD ship law (a ``usvuav_control.interfaces.ShipController``)."""

    PARAMS = PARAMS

    @staticmethod
    def check_params(params: dict) -> None:
        k_u, k_s = params[PREFIX + "k_u"], params[PREFIX + "k_s"]
        if k_u < 3.0 * k_s:
            raise ValueError(
                f"{PREFIX}k_u = {k_u:g} must be at least 3 k_s = {3.0 * k_s:g} "
                "(the speed loop faster than the along-track loop it serves)"
            )

    @classmethod
    def from_params(cls, params: dict) -> PdShipController:
        return cls(params)

    def __init__(self, params: dict):
        self.p = {k[len(PREFIX) :]: float(v) for k, v in params.items() if k.startswith(PREFIX)}
        self.delta = float(params["delta"])
        self.limits = (float(params["tau_u_max"]), float(params["tau_r_max"]))
        self.sway_filter = SwayFilter(self.p["sway_filter_s"])
        self.reset()

    @property
    def errors(self) -> PdErrors | None:
        return self._errors

    def reset(self) -> None:
        self.sway_filter.reset()
        self._errors = None
        self.samples = 0
        self.saturated = {"tau_u": 0, "tau_r": 0}

    def diagnostics(self) -> dict:
        return {"samples": self.samples}  # no estimates: metrics.json's adaptation block stays empty

    def compute(self, ship, ref, dt: float) -> tuple[float, float]:
        """tau_u [N], tau_r [N m] for the ship state [x, y, psi, u, v, r] and the LVS ``ref``."""
        p = self.p
        x, y, psi, u, v, r = map(float, ship)
        _, _, z_se, _, psi_se, omega, psi_sd_dot = line_of_sight(x, y, psi, u, self.sway_filter(v, dt), ref)
        u_d = omega + p["k_s"] * (z_se - self.delta)
        tau_u, sat_u = clip(
            damping(p["prior_d_u1"], p["prior_c_u2"], p["prior_c_u3"], u_d) + p["k_u"] * p["prior_m_u"] * (u_d - u),
            self.limits[0],
        )
        tau_r, sat_r = clip(
            damping(p["prior_d_r1"], p["prior_c_r2"], p["prior_c_r3"], psi_sd_dot)
            + p["prior_m_r"] * (p["k_heading"] * -psi_se + p["k_rate"] * (psi_sd_dot - r)),
            self.limits[1],
        )
        self.saturated["tau_u"] += sat_u
        self.saturated["tau_r"] += sat_r
        self.samples += 1
        self._errors = PdErrors(z_se, psi_se, u_d - u)
        return tau_u, tau_r
