"""The UAV's adaptive fuzzy DSC controller: position loop eq (16)-(29), attitude loop eq (30)-(42).

Inputs per sample: the quadrotor state ``[x, y, z, phi, theta, psi, xdot, ydot,
zdot, phi_dot, theta_dot, psi_dot]`` of ``usvuav_sim.quadrotor_model``, the
virtual leader's earth-frame reference (attributes ``x, y, z, vx, vy, vz``) and
the yaw reference psi_ad [rad] (eq 15's line-of-sight angle, or the LVA heading
near the LVA: the caller chooses). Outputs F_f [N], tau_phi, tau_theta, tau_psi [N m].

Readings of the paper (each one line):
- Gamma_hat of eq (26) is dimensionless (~1): Gamma chi is the demanded acceleration, and the
  mass enters only through m in eq (29), so F_f and phi_al, theta_al come from
  ``attitude_references(Gamma_x chi_x, Gamma_y chi_y, Gamma_z chi_z, ...)``.
- Gamma_hat of eq (40) absorbs the inertia: gamma0 = I/d for roll and pitch (6.25 kg m^2/m),
  I_zz for yaw (2.5 kg m^2; the plant applies tau_psi / I_zz, reference sheet section 2),
  so chi is the demanded angular acceleration [rad/s^2].
- eq (29) is evaluated at the measured yaw psi_a, the yaw at which the thrust is actually
  applied; with psi_ad a yaw transient would rotate the horizontal thrust off its demand.
- Reference rates in eq (32) are 0: the references' derivatives reach the loop through the
  DSC filter (beta_dot of eq 41) instead; finite differences of phi_al, theta_al add a half
  sample of lag, and of psi_ad a spike at every jump of the line of sight (tuned: no gain).
- gamma of eq (24)/(38) = ||phi(v)|| + 1, phi a GaussianFLS on the channel's own velocity
  (xdot, ydot, zdot) or Euler rate (phi_dot, theta_dot, psi_dot).
- kappa, the lambda and Gamma laws and their projection bounds are those of
  ``fuzzy_dsc.AdaptiveFuzzyLoop`` (shared with the ship's controller).

Gains (config ``uav_controller``), tuned in a pure Python loop on the real quadrotor model at
dt = 0.1 s with a zero-order hold (tests/test_uav_controller.py):
- k_x = 0.1, k_y = 0.5, k_z = 10, k_psi = 17, k_lambda 1 / 0.05, k_Gamma 0.1 / 1e3: eq (58) as given.
- k_phi = k_theta = 5 (eq 58 gives 0.2): retuned. With the -phi_ae term of eq (41) the
  roll loop is s^2 + (k_phie + k_phi) s + (k_phie k_phi + 1), so k_phi = 0.2 caps its
  bandwidth at ~1.2 rad/s, no faster than the position loop it serves; 5 gives ~3 rad/s.
- k_xe = k_ye = 1.0, k_ze = 1.0: with the -x_ae term of eq (27) they set the damping the
  weak eq (58) k_x = 0.1 cannot give (x loop: s^2 + 1.1 s + 1.1).
- k_phie = k_thetae = 5: rate reference stiff enough that roll/pitch follow eq (29) within
  ~0.3 s; more makes the sampled loop ring at dt = 0.1 s.
- k_psie = 1.0: a 90 deg yaw step settles in ~5 s without overshoot (k_psi = 17 damps it).
- eps (DSC time constants): 0.2 s in the position loop (the reference's velocity steps
  give beta_dot ~ dv/eps, 0.2 s keeps it under the tilt limit), 0.05 s in the attitude loop.
- gamma0 (hat-Gamma(0)): 1 in x, y, z; I/d, I/d, I_zz in phi, theta, psi (readings above);
  gamma_min/max = 0.5/2 x gamma0 keep the sign and scale of the input.
- lambda0 = 0 (the estimate starts from no extra damping); lambda_max = 1 in x, y, phi,
  theta, 0.2 in z and psi, where k_z = 10 and k_psi = 17 already use most of the
  sampled loop's margin (k dt < 2).
- a = 0.7071, so kappa = gamma^2 (as in the ship's controller).
- FLS: 5 rules, velocity centres -8..8 m/s (x, y), -4..4 m/s (z), rate centres -2..2 rad/s,
  widths half the spacing.
- max_tilt_deg = 30: below the 35 deg the tests allow, room for the attitude loop's lag.
- F_min = 0, F_max = 2.5 m g, tau_max = 50 N m: actuator bounds, not reached in the tests
  except transiently at take-off and yaw steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from usvuav_guidance.lvs import wrap_angle
from usvuav_sim.quadrotor_model import attitude_references

from .fuzzy_dsc import AdaptiveFuzzyLoop, DscFilter, GaussianFLS, LoopGains

POSITION_CHANNELS = ("x", "y", "z")
ATTITUDE_CHANNELS = ("psi", "phi", "theta")
CHANNELS = POSITION_CHANNELS + ATTITUDE_CHANNELS


@dataclass(frozen=True)
class UavControllerParams:
    k_e: dict  # k_xe, k_ye, k_ze of eq (18); k_psie, k_phie, k_thetae of eq (32)
    eps: dict  # DSC time constants of eq (19)/(33) [s]
    loops: dict  # step-2 gains per channel, eq (27)-(28)/(41)-(42)
    fls_centres: dict
    fls_width: dict
    m: float  # mass the controller uses in eq (29) [kg]
    g: float  # [m/s^2]
    max_tilt: float  # largest thrust tilt from vertical [rad]
    F_min: float  # thrust bounds [N]
    F_max: float
    tau_max: float  # bound on |tau_phi|, |tau_theta|, |tau_psi| [N m]

    @staticmethod
    def from_config(c: dict) -> "UavControllerParams":
        def loop(ch: str) -> LoopGains:
            return LoopGains(
                k=float(c[f"k_{ch}"]), k_lambda_rate=float(c["k_lambda_rate"]),
                k_lambda_leak=float(c["k_lambda_leak"]), k_gamma_rate=float(c["k_gamma_rate"]),
                k_gamma_leak=float(c["k_gamma_leak"]), lambda0=float(c[f"lambda0_{ch}"]),
                gamma0=float(c[f"gamma0_{ch}"]), a=float(c[f"a_{ch}"]),
                gamma_min=float(c[f"gamma_min_{ch}"]), gamma_max=float(c[f"gamma_max_{ch}"]),
                lambda_max=float(c[f"lambda_max_{ch}"]))

        return UavControllerParams(
            k_e={ch: float(c[f"k_{ch}e"]) for ch in CHANNELS},
            eps={ch: float(c[f"eps_{ch}"]) for ch in CHANNELS},
            loops={ch: loop(ch) for ch in CHANNELS},
            fls_centres={ch: tuple(float(v) for v in c[f"fls_{ch}_centres"]) for ch in CHANNELS},
            fls_width={ch: float(c[f"fls_{ch}_width"]) for ch in CHANNELS},
            m=float(c["m"]), g=float(c["g"]), max_tilt=math.radians(float(c["max_tilt_deg"])),
            F_min=float(c["F_min"]), F_max=float(c["F_max"]), tau_max=float(c["tau_max"]))


@dataclass(frozen=True)
class UavErrors:
    """Tracking errors at one sample: x_ae, y_ae, z_ae [m] (eq 16), psi_ae, phi_ae, theta_ae [rad]
    (eq 30), and the attitude references psi_ad (input) and phi_al, theta_al (eq 29) [rad]."""

    x_ae: float
    y_ae: float
    z_ae: float
    psi_ae: float
    phi_ae: float
    theta_ae: float
    psi_ad: float
    phi_al: float
    theta_al: float


class UavController:
    """Discrete-time implementation of the UAV controller at sample period dt."""

    def __init__(self, p: UavControllerParams):
        self.p = p
        self.fls = {ch: GaussianFLS(p.fls_centres[ch], p.fls_width[ch]) for ch in CHANNELS}
        self.filters = {ch: DscFilter(p.eps[ch]) for ch in CHANNELS}
        self.loops = {ch: AdaptiveFuzzyLoop(p.loops[ch]) for ch in CHANNELS}
        self.errors = None

    def reset(self) -> None:
        """Re-initialise filters and adaptive estimates from the configuration."""
        for part in (*self.filters.values(), *self.loops.values()):
            part.reset()
        self.errors = None

    def _channel(self, ch: str, err: float, ref_rate: float, rate: float) -> tuple[float, float]:
        """Steps 1-2 of one channel: alpha (eq 18/32), beta_dot (eq 19-20/33-34),
        step-2 error, gamma (eq 24/38) and the input Gamma chi (eq 26-27/40-41).
        Returns (input, alpha); the filter is advanced later, after every channel."""
        alpha = -self.p.k_e[ch] * err + ref_rate  # eq (18)/(32)
        beta_dot = self.filters[ch].derivative(alpha)
        e = rate - self.filters[ch].beta  # u_xe = xdot_a - beta_x, r_phie = phi_dot - beta_phi
        damping = self.fls[ch].norm(rate) + 1.0  # eq (24)/(38)
        return self.loops[ch].compute(e, beta_dot, damping, extra=-err), alpha  # eq (27)/(41)

    def compute(self, uav, ref, psi_ref: float, dt: float) -> tuple[float, float, float, float]:
        """F_f, tau_phi, tau_theta, tau_psi for the 12-vector ``uav``, leader reference ``ref``
        (x, y, z [m], vx, vy, vz [m/s], earth frame) and yaw reference ``psi_ref`` [rad]."""
        p = self.p
        x, y, z, phi, theta, psi, vx, vy, vz, w_phi, w_theta, w_psi = (float(s) for s in uav)
        x_ae, y_ae, z_ae = x - ref.x, y - ref.y, z - ref.z  # eq (16)
        alphas = {}
        a_x, alphas["x"] = self._channel("x", x_ae, ref.vx, vx)
        a_y, alphas["y"] = self._channel("y", y_ae, ref.vy, vy)
        a_z, alphas["z"] = self._channel("z", z_ae, ref.vz, vz)
        # eq (26): Gamma chi = R F_f / m (- g for z); eq (29) inverts it at the measured yaw
        F_f, phi_al, theta_al = attitude_references(a_x, a_y, a_z, psi, p.g, p.m, p.max_tilt)
        F_f = min(max(F_f, p.F_min), p.F_max)

        psi_ae = wrap_angle(psi - psi_ref)  # eq (30), wrapped (remark after eq 30)
        phi_ae = wrap_angle(phi - phi_al)
        theta_ae = wrap_angle(theta - theta_al)
        # reference rates of eq (32) taken as 0 (module docstring)
        t_psi, alphas["psi"] = self._channel("psi", psi_ae, 0.0, w_psi)
        t_phi, alphas["phi"] = self._channel("phi", phi_ae, 0.0, w_phi)
        t_theta, alphas["theta"] = self._channel("theta", theta_ae, 0.0, w_theta)
        tau_phi = min(max(t_phi, -p.tau_max), p.tau_max)
        tau_theta = min(max(t_theta, -p.tau_max), p.tau_max)
        tau_psi = min(max(t_psi, -p.tau_max), p.tau_max)

        for ch in CHANNELS:
            self.loops[ch].adapt(dt)  # eq (28)/(42)
            self.filters[ch].advance(alphas[ch], dt)
        self.errors = UavErrors(x_ae, y_ae, z_ae, psi_ae, phi_ae, theta_ae, psi_ref, phi_al, theta_al)
        return F_f, tau_phi, tau_theta, tau_psi
