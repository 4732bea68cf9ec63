"""The paper's drone law, ``adaptive_fuzzy_dsc`` (entry-point group usvuav.aircraft_controller): the
UAV's adaptive fuzzy DSC controller, position loop eq (16)-(29), attitude loop eq (30)-(42).

Inputs per sample: the quadrotor state ``[x, y, z, phi, theta, psi, xdot, ydot,
zdot, phi_dot, theta_dot, psi_dot]`` of ``usvuav_sim.plant.quadrotor_model``, the
virtual leader's earth-frame reference (attributes ``x, y, z, vx, vy, vz``) and
the yaw reference psi_ad [rad] (eq 15's line-of-sight angle, or the LVA heading
near the LVA: the caller chooses). Outputs F_f [N], tau_phi, tau_theta, tau_psi [N m].

Readings of the paper:
- Gamma_hat of eq (26) is dimensionless: Gamma chi is the demanded acceleration [m/s^2]; the
  mass is known to the controller through m in eq (29), which gives F_f, phi_al and theta_al.
  hat-Gamma(0) = inner_rate / k (the ship's rule): 0.125 in x and y, 1 in z.
- Gamma_hat of eq (40) absorbs the inertia, so chi is the demanded angular acceleration [rad/s^2]:
  gamma0 = I/d for roll and pitch (6.25 kg m^2/m), I_zz for yaw (2.5 kg m^2: the plant applies
  tau_psi / I_zz, reference sheet section 2). In config terms (the rule of ``LoopGains.gamma0``):
  prior = that inertia, inner_rate = k, so that hat-Gamma(0) = prior.
- eq (29) is evaluated at the measured yaw psi_a (the yaw the thrust is applied at), not psi_ad.
- Reference rates of eq (32) = 0 (beta_dot of eq 41 carries the references' motion): finite
  differences track a smooth path better (0.05 vs 0.18 m, at the gains of then: 5 | 3,
  hat-Gamma_x = 1) but turn each jump of phi_al, theta_al into a rate spike (58 deg of tilt from a
  (5, -5, -5) m offset).
- gamma of eq (24)/(38) = ||phi(v)|| + 1, phi a GaussianFLS on the channel's own velocity
  (xdot, ydot, zdot) or Euler rate (phi_dot, theta_dot, psi_dot).
- kappa and the lambda and Gamma laws are those of ``fuzzy_dsc.AdaptiveFuzzyLoop`` (as the ship's).

Gains (config ``uav_controller``), tuned at dt = 0.1 s (zero-order hold) on the real quadrotor and
checked on the linearised sampled loop (``DscFilter.derivative`` with eps < dt returns
dt / (eps (1 - exp(-dt/eps))) times alpha_dot, 2.3 at eps = 0.05 s: continuous poles only guide):
- k_lambda 1 / 0.05, k_Gamma 0.1 / 1e3: eq (58). Retuned from eq (58) (docs/equations.md,
  "UAV loops"; measured on the mission): k_x = k_y = 4 (0.1 and 0.5) with inner_rate_x =
  inner_rate_y = 0.5 (> k_xe = k_ye = 0.2): hat-Gamma_x = 0.125 weighs eq (27)'s -x_ae term (a
  stiffness of 0.125 1/s^2, not 1), and the x / y loop runs at 0.47 rad/s, 4.8 times below
  k_phie; at 1 it pushed the quantized attitude loop into a slow cycle (roll and pitch changes
  16 -> 9.4 % of the steps, at MAE x / y 0.04 -> 0.23 m); k_z = 4 (10): the thrust limit cycle around m g slows with
  k_z, f_f changes 13 -> 8 % of the steps; k_psi = 5 (17): k_psi dt = 1.7 overshot each sample,
  tau_psi changed on 36 % of the steps, now 7.2 %.
- k_phi = k_theta = 4, retuned from eq (58)'s 0.2: with 0.2 the roll loop is <= 1.2 rad/s and the
  sampled x cascade is unstable once lambda kappa in x passes ~2-3.
- k_phie = k_thetae = 2.25: with k_phi = 4, K0 = k_phi k_phie + 1 = 10 and D = k_phi + k_phie =
  6.25; the quantized attitude link's own pulse cycle takes K0 dt^2 / (2 - D dt) = 7 % of the
  steps (5 | 3: 13 %).
- k_psie = 1: a 90 deg yaw step settles in ~5 s without overshoot.
- eps = 0.1 s in x, y, z and 0.05 s in psi, phi, theta: the sampled cascade stays stable for every
  hat-lambda in [0, lambda_max] (every estimate held at its bound, from a (5, -5, -5) m offset:
  settled within 1e-4 m in 60 s, largest tilt 20 deg).
- lambda0 = 0 (no extra damping at start); lambda_max = 1 (lambda kappa <= 4), 0.25 in psi
  (k_psi + lambda kappa <= 6, far inside the sampled limit 2 / dt = 20).
- hat-Gamma(0) = 0.125 in x and y, 1 in z, the inertias above in the attitude; gamma_range = [0.5, 2] x
  hat-Gamma(0) (projection).
- a = 0.7071, so kappa = gamma^2 (as the ship's controller).
- FLS: 5 rules; velocity centres -8..8 m/s (x, y), -4..4 m/s (z), rate centres -2..2 rad/s;
  width half the spacing.
- max_tilt_deg = 25: the tilt stays <= 25 deg in the tests (29.4 with 30), well inside 35 deg.
- F_min = 0, F_max = 2.5 m g = 49.05 N: four rotors of 12.26 N each (a thrust-to-weight ratio of
  2.5); tau_phi_max = tau_theta_max = 12.26 N (the model's roll and pitch inputs are the moment over
  the arm d: one rotor at full thrust against its opposite at zero, 2.45 N m); tau_psi_max = 0.42 N m
  (the rotors' drag torque, Q/T = 0.017 m for a 10-inch propeller, two rotors at full thrust against
  two at zero). docs/equations.md, "Actuator limits".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from usvuav_guidance.lvs import wrap_angle
from usvuav_msgs_py.spec import POS, A

from .attitude import AircraftErrors, attitude_references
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

POSITION_CHANNELS = ("x", "y", "z")
ATTITUDE_CHANNELS = ("psi", "phi", "theta")
CHANNELS = POSITION_CHANNELS + ATTITUDE_CHANNELS
TORQUES = ("tau_phi", "tau_theta", "tau_psi")  # the bounded moment inputs
INPUTS = ("f_f", "tau_phi", "tau_theta", "tau_psi")  # the outputs, in order

# the law's own parameters (uav_controller.<key>); the nominal mass and the limits are the node's
PARAMS = {
    **adaptive_law_params("28)/(42"),
    **{
        k: v
        for ch in CHANNELS
        for k, v in {
            **loop_gain_params(ch),
            f"k_{ch}e": POS(f"virtual-control gain k_{ch}e of eq (18)/(32)"),
            f"eps_{ch}": POS(f"DSC filter time constant eps_{ch} of eq (19)/(33) [s]"),
            f"fls_{ch}_centres": A(f"FLS centres for the {ch} channel's rate", 2),
            f"fls_{ch}_width": POS(f"FLS width for the {ch} channel's rate"),
        }.items()
    },
}


@dataclass(frozen=True)
class FuzzyDscAircraftParams:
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
    tau_max: dict  # bound on |tau_phi|, |tau_theta| [N, the model's d tau form] and |tau_psi| [N m]

    @staticmethod
    def from_config(c: dict) -> FuzzyDscAircraftParams:
        return FuzzyDscAircraftParams(
            k_e={ch: float(c[f"k_{ch}e"]) for ch in CHANNELS},
            eps={ch: float(c[f"eps_{ch}"]) for ch in CHANNELS},
            loops={ch: LoopGains.from_config(c, ch) for ch in CHANNELS},
            fls_centres={ch: tuple(float(v) for v in c[f"fls_{ch}_centres"]) for ch in CHANNELS},
            fls_width={ch: float(c[f"fls_{ch}_width"]) for ch in CHANNELS},
            m=float(c["m"]),
            g=float(c["g"]),
            max_tilt=math.radians(float(c["max_tilt_deg"])),
            F_min=float(c["F_min"]),
            F_max=float(c["F_max"]),
            tau_max={ch: float(c[f"{ch}_max"]) for ch in TORQUES},
        )


class FuzzyDscAircraftController:
    """Discrete-time implementation of the UAV controller at sample period dt
    (a ``usvuav_control.interfaces.AircraftController``)."""

    PARAMS = PARAMS

    @classmethod
    def from_params(cls, params: dict) -> FuzzyDscAircraftController:
        return cls(FuzzyDscAircraftParams.from_config(params))

    @staticmethod
    def check_params(params: dict) -> None:
        check_loop_params(params, CHANNELS)

    def __init__(self, p: FuzzyDscAircraftParams):
        self.p = p
        self.fls = {ch: GaussianFLS(p.fls_centres[ch], p.fls_width[ch]) for ch in CHANNELS}
        self.filters = {ch: DscFilter(p.eps[ch]) for ch in CHANNELS}
        self.loops = {ch: AdaptiveFuzzyLoop(p.loops[ch]) for ch in CHANNELS}
        # per channel, in CHANNELS order: (k_e, filter, FLS, loop), for the loop in compute
        self._parts = tuple((p.k_e[ch], self.filters[ch], self.fls[ch], self.loops[ch]) for ch in CHANNELS)
        self.reset()

    @property
    def errors(self) -> AircraftErrors | None:
        """The errors of the last :meth:`compute` (None before the first), built when asked for."""
        e = self._errors
        if e is not None and not isinstance(e, AircraftErrors):
            e = self._errors = AircraftErrors(*e)
        return e

    @errors.setter
    def errors(self, value) -> None:
        self._errors = value

    def reset(self) -> None:
        """Re-initialise filters, adaptive estimates and counters from the configuration."""
        for part in (*self.filters.values(), *self.loops.values()):
            part.reset()
        self.errors = None
        self.saturated = dict.fromkeys(INPUTS, 0)
        self.held = False

    def hold_adaptation(self, held: dict) -> None:
        """Hold every estimate (eq 28, 42) at the next sample while any of ``held``'s channels is: the
        drone is on its own safe command, so the errors say nothing of the estimates (as at a limit)."""
        self.held = any(bool(v) for v in held.values())

    def diagnostics(self) -> dict:
        """The estimates and their bound counts, as diagnostics key-values (``fuzzy_dsc.adaptation_values``)."""
        return adaptation_values(self.loops)

    def _channel(self, ch: str, err: float, ref_rate: float, rate: float) -> tuple[float, float]:
        """Steps 1-2 of one channel: alpha (eq 18/32), beta_dot (eq 19-20/33-34),
        step-2 error, gamma (eq 24/38) and the input Gamma chi (eq 26-27/40-41).
        Returns (input, alpha); the filter is advanced later, after every channel."""
        return _channel(self._parts[CHANNELS.index(ch)], err, ref_rate, rate)

    def compute(self, uav, ref, psi_ref: float, dt: float) -> tuple[float, float, float, float]:
        """F_f, tau_phi, tau_theta, tau_psi for the 12-vector ``uav``, leader reference ``ref``
        (x, y, z [m], vx, vy, vz [m/s], earth frame) and yaw reference ``psi_ref`` [rad]."""
        p = self.p
        x, y, z, phi, theta, psi, vx, vy, vz, w_phi, w_theta, w_psi = map(float, uav)
        x_ae, y_ae, z_ae = x - ref.x, y - ref.y, z - ref.z  # eq (16)
        cx, cy, cz, c_psi, c_phi, c_theta = self._parts
        a_x, al_x = _channel(cx, x_ae, ref.vx, vx)
        a_y, al_y = _channel(cy, y_ae, ref.vy, vy)
        a_z, al_z = _channel(cz, z_ae, ref.vz, vz)
        # eq (26): Gamma chi = R F_f / m (- g for z); eq (29) inverts it at the measured yaw
        F_f, phi_al, theta_al = attitude_references(a_x, a_y, a_z, psi, p.g, p.m, p.max_tilt)
        sat = self.saturated
        F_f, sat_f = clip_counted(F_f, p.F_min, p.F_max, sat, "f_f")

        psi_ae = wrap_angle(psi - psi_ref)  # eq (30), wrapped (remark after eq 30)
        phi_ae = wrap_angle(phi - phi_al)
        theta_ae = wrap_angle(theta - theta_al)
        # reference rates of eq (32) taken as 0 (module docstring)
        t_psi, al_psi = _channel(c_psi, psi_ae, 0.0, w_psi)
        t_phi, al_phi = _channel(c_phi, phi_ae, 0.0, w_phi)
        t_theta, al_theta = _channel(c_theta, theta_ae, 0.0, w_theta)
        m = p.tau_max
        tau_phi, sat_phi = clip_counted(t_phi, -m["tau_phi"], m["tau_phi"], sat, "tau_phi")
        tau_theta, sat_theta = clip_counted(t_theta, -m["tau_theta"], m["tau_theta"], sat, "tau_theta")
        tau_psi, sat_psi = clip_counted(t_psi, -m["tau_psi"], m["tau_psi"], sat, "tau_psi")

        # estimates held while their input is clipped (x, y, z act through the thrust F_f), and all of
        # them while the drone flies on its own safe command (hold_adaptation)
        held = tuple(h or self.held for h in (sat_f, sat_f, sat_f, sat_psi, sat_phi, sat_theta))
        for (_, filt, _, loop), alpha, h in zip(self._parts, (al_x, al_y, al_z, al_psi, al_phi, al_theta), held):
            loop.adapt(dt, h)  # eq (28)/(42)
            filt.advance(alpha, dt)
        self._errors = (
            x_ae,
            y_ae,
            z_ae,
            psi_ae,
            phi_ae,
            theta_ae,
            psi_ref,
            phi_al,
            theta_al,
        )  # AircraftErrors when read
        return F_f, tau_phi, tau_theta, tau_psi


def _channel(parts: tuple, err: float, ref_rate: float, rate: float) -> tuple[float, float]:
    """:meth:`FuzzyDscAircraftController._channel` for the channel ``parts`` = (k_e, filter, FLS, loop)."""
    k_e, filt, fls, loop = parts
    alpha = -k_e * err + ref_rate  # eq (18)/(32)
    beta_dot = filt.derivative(alpha)  # eq (19)-(20)/(33)-(34)
    e = rate - filt.beta  # u_xe = xdot_a - beta_x, r_phie = phi_dot - beta_phi
    if loop.g.w_rate > 0.0:  # the FLS estimate W^T phi(rate) of eq (22) takes part
        phi, norm = fls.basis_and_norm(rate)
        return loop.compute(e, beta_dot, norm + 1.0, extra=-err, phi=phi), alpha  # eq (24), (27)/(41)
    damping = fls.norm(rate) + 1.0  # eq (24)/(38)
    return loop.compute(e, beta_dot, damping, extra=-err), alpha  # eq (27)/(41)
