"""Tests of the UAV's adaptive fuzzy DSC controller (Section 4, eq 16-42) on the real quadrotor.

Every closed loop is the quadrotor of ``usvuav_sim.plant.quadrotor_model`` (RK4, 0.01 s) behind a
zero-order hold at the 0.1 s control period.
"""

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest

from usvuav_control.factories import link as make_link
from usvuav_control.laws.aircraft_fuzzy_dsc import CHANNELS, FuzzyDscAircraftController, FuzzyDscAircraftParams
from usvuav_control.laws.fuzzy_dsc import GaussianFLS
from usvuav_msgs_py.params import load_config, prefixed
from usvuav_sim.plant.quadrotor_model import (
    PHI,
    PSI,
    THETA,
    Quadrotor,
    QuadrotorParams,
    hover_thrust,
    tilt_angle,
)

DT, H_INT = 0.1, 0.01
MAX_TILT = math.radians(35.0)

# The gains of config/defaults.yaml's uav_controller block (reasons: docs/equations.md, "UAV loops",
# and the module docstring of usvuav_control.laws.aircraft_fuzzy_dsc)
PROPOSED = {
    "k_xe": 0.2,
    "k_ye": 0.2,
    "k_ze": 1.0,
    "k_psie": 1.0,
    "k_phie": 2.25,
    "k_thetae": 2.25,
    "k_x": 4.0,
    "k_y": 4.0,
    "k_z": 4.0,
    "k_psi": 5.0,
    "k_phi": 4.0,
    "k_theta": 4.0,
    "k_lambda_rate": 1.0,
    "k_lambda_leak": 0.05,
    "k_gamma_rate": 0.1,
    "k_gamma_leak": 1.0e3,
    "eps_x": 0.1,
    "eps_y": 0.1,
    "eps_z": 0.1,
    "eps_psi": 0.05,
    "eps_phi": 0.05,
    "eps_theta": 0.05,
    "m": 2.0,
    "g": 9.81,
    "max_tilt_deg": 25.0,
    "F_min": 0.0,
    "F_max": 49.05,
    "tau_phi_max": 12.26,
    "tau_theta_max": 12.26,
    "tau_psi_max": 0.42,
}
PROPOSED["adaptation"] = "on"
for _ch, _prior, _rate in (
    ("x", 1.0, 0.5),
    ("y", 1.0, 0.5),
    ("z", 1.0, 4.0),
    ("psi", 2.5, 5.0),
    ("phi", 6.25, 4.0),
    ("theta", 6.25, 4.0),
):
    # hat-Gamma(0) = prior * inner_rate / k (LoopGains.gamma0): 0.125 in x and y, the prior elsewhere
    PROPOSED.update(
        {
            f"prior_{_ch}": _prior,
            f"inner_rate_{_ch}": _rate,
            f"gamma_range_{_ch}": [0.5, 2.0],
            f"lambda0_{_ch}": 0.0,
            f"lambda_max_{_ch}": 0.25 if _ch == "psi" else 1.0,
            f"a_{_ch}": 0.7071,
            f"w_rate_{_ch}": 0.0,
            f"w_leak_{_ch}": 0.0,
            f"w_max_{_ch}": 1.0e6,
        }
    )
for _ch, _s in (("x", 4.0), ("y", 4.0), ("z", 2.0), ("psi", 1.0), ("phi", 1.0), ("theta", 1.0)):
    PROPOSED.update({f"fls_{_ch}_centres": [-2 * _s, -_s, 0.0, _s, 2 * _s], f"fls_{_ch}_width": _s / 2})


@dataclass(frozen=True)
class Ref:
    """Virtual leader: earth-frame position [m] and velocity [m/s]."""

    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float


@pytest.fixture(scope="module")
def params():
    cfg = load_config().get("uav_controller") or PROPOSED
    return FuzzyDscAircraftParams.from_config(cfg)


@pytest.fixture(scope="module")
def params_for_steps(params):
    """The law without the drone's moment limits, for the step tests below: a step of the
    reference's heading or speed asks for more than a real drone gives (the LVA never steps:
    it ramps its speed and governs its heading within them, tests/test_control_core.py)."""
    return replace(params, tau_max=dict.fromkeys(params.tau_max, 200.0))


def state(x=0.0, y=0.0, z=0.0, psi=0.0, vx=0.0, vy=0.0, vz=0.0):
    s = np.zeros(12)
    s[0:3], s[PSI], s[6:9] = (x, y, z), psi, (vx, vy, vz)
    return s


@dataclass(frozen=True)
class Flight:
    t: np.ndarray  # [s]
    err: np.ndarray  # x_ae, y_ae, z_ae [m], psi_ae, phi_ae, theta_ae [rad]
    tilt: np.ndarray  # [rad]
    u: np.ndarray  # F_f, tau_phi, tau_theta, tau_psi
    x: np.ndarray  # plant state after each step
    controller: FuzzyDscAircraftController


def fly(p, x0, reference, t_end, plant=None, controller=None, links=None) -> Flight:
    """Closed loop: ``reference(t) -> (Ref, psi_ref)`` sampled at DT, the input held over DT; with
    ``links`` (one per input, F_f, tau_phi, tau_theta, tau_psi) the plant gets, and ``u`` holds,
    what they deliver."""
    c = controller or FuzzyDscAircraftController(p)
    uav = Quadrotor(plant or QuadrotorParams(), x0, H_INT)
    n = int(round(t_end / DT))
    t = np.arange(n) * DT
    err, tilt, u, xs = np.empty((n, 6)), np.empty(n), np.empty((n, 4)), np.empty((n, 12))
    for k in range(n):
        ref, psi_ref = reference(t[k])
        u[k] = c.compute(uav.x, ref, psi_ref, DT)
        if links is not None:
            u[k] = [q(v) for q, v in zip(links, u[k])]
        e = c.errors
        err[k] = (e.x_ae, e.y_ae, e.z_ae, e.psi_ae, e.phi_ae, e.theta_ae)
        tilt[k] = tilt_angle(uav.x[PHI], uav.x[THETA])
        xs[k] = uav.step(*u[k], period_s=DT)
    return Flight(t, err, tilt, u, xs, c)


def hold(x, y, z, psi_ref=0.0):
    return lambda t: (Ref(x, y, z, 0.0, 0.0, 0.0), psi_ref)


LINE = math.radians(30.0)  # direction of the straight legs [rad]


def take_off_and_line(t):
    """Climb at 2 m/s to 20 m, then a straight line at 4 m/s (heading LINE)."""
    if t < 10.0:
        return Ref(0.0, 0.0, 2.0 * t, 0.0, 0.0, 2.0), LINE
    s = 4.0 * (t - 10.0)
    c, sn = math.cos(LINE), math.sin(LINE)
    return Ref(s * c, s * sn, 20.0, 4.0 * c, 4.0 * sn, 0.0), LINE


R_TURN, T_STEP, T_TURN = 30.0, 10.0, 20.0


def speed_step_and_turn(t):
    """Along +x at 4 m/s, 6 m/s from T_STEP, a 90 deg left turn of radius R_TURN from T_TURN."""
    if t < T_STEP:
        return Ref(4.0 * t, 0.0, 20.0, 4.0, 0.0, 0.0), 0.0
    x1 = 4.0 * T_STEP
    if t < T_TURN:
        return Ref(x1 + 6.0 * (t - T_STEP), 0.0, 20.0, 6.0, 0.0, 0.0), 0.0
    x2, t_arc = x1 + 6.0 * (T_TURN - T_STEP), 0.5 * math.pi * R_TURN / 6.0
    if t < T_TURN + t_arc:
        a = 6.0 * (t - T_TURN) / R_TURN
        return Ref(
            x2 + R_TURN * math.sin(a), R_TURN * (1.0 - math.cos(a)), 20.0, 6.0 * math.cos(a), 6.0 * math.sin(a), 0.0
        ), a
    return Ref(x2 + R_TURN, R_TURN + 6.0 * (t - T_TURN - t_arc), 20.0, 0.0, 6.0, 0.0), 0.5 * math.pi


# --- configuration ------------------------------------------------------------------


def test_from_config_reads_every_channel():
    p = FuzzyDscAircraftParams.from_config(PROPOSED)
    assert set(p.loops) == set(p.k_e) == set(p.eps) == set(CHANNELS)
    assert (p.loops["x"].k, p.loops["y"].k, p.loops["z"].k, p.loops["psi"].k) == (4.0, 4.0, 4.0, 5.0)
    assert p.k_e["theta"] == 2.25 and p.eps["psi"] == 0.05
    assert p.loops["phi"].gamma0 == pytest.approx(6.25, rel=1e-12) and p.loops["psi"].lambda_max == 0.25
    assert p.loops["x"].gamma0 == pytest.approx(0.125, rel=1e-12)
    assert p.fls_centres["z"] == (-4.0, -2.0, 0.0, 2.0, 4.0) and p.fls_width["z"] == 1.0
    assert p.max_tilt == pytest.approx(math.radians(25.0))
    for key in ("k_thetae", "eps_z", "prior_psi", "fls_phi_width", "tau_psi_max"):
        with pytest.raises(KeyError):
            FuzzyDscAircraftParams.from_config({k: v for k, v in PROPOSED.items() if k != key})


# --- closed loops on the nominal quadrotor ----------------------------------------------


def test_hover_holds_still(params):
    f = fly(params, state(z=10.0), hold(0.0, 0.0, 10.0), 60.0)
    assert np.max(np.abs(f.err[:, :3])) < 0.01
    assert np.max(np.abs(f.err[:, 3:])) < math.radians(0.1)
    np.testing.assert_allclose(f.u[:, 0], hover_thrust(QuadrotorParams()), rtol=1e-3)
    assert np.max(np.abs(f.u[:, 1:])) < 1e-3


def test_take_off_and_track_a_line(params_for_steps):
    f = fly(params_for_steps, state(), take_off_and_line, 60.0)
    after = f.t > 30.0
    assert np.max(np.abs(f.err[after, 0])) < 1.0 and np.max(np.abs(f.err[after, 1])) < 1.0
    assert np.max(np.abs(f.err[after, 2])) < 0.2
    assert np.max(f.tilt) < MAX_TILT
    # it really flew the line: 200 m along it at 20 m, on it within 0.1 m at the end
    along = f.x[-1, 0] * math.cos(LINE) + f.x[-1, 1] * math.sin(LINE)
    assert along == pytest.approx(4.0 * (60.0 - DT - 10.0), abs=1.0)
    assert f.x[-1, 2] == pytest.approx(20.0, abs=0.1)
    assert np.max(np.abs(f.err[-100:, :3])) < 0.1
    assert abs(f.err[-1, 3]) < math.radians(1.0)  # heading along the line
    assert np.max(np.abs(f.err[:, :2])) > 1.0  # the speed step did open a transient


def test_speed_step_and_turn_stay_bounded(params):
    f = fly(params, state(z=20.0, vx=4.0), speed_step_and_turn, 45.0)
    assert np.max(np.abs(f.err[:, :2])) < 5.0
    assert np.max(f.tilt) < MAX_TILT
    assert np.max(np.abs(f.err[:, 2])) < 0.5
    assert np.max(np.abs(f.err[f.t > 35.0, :2])) < 0.5  # recovered on the leg after the corner
    assert f.x[-1, PSI] == pytest.approx(0.5 * math.pi, abs=math.radians(1.0))
    assert f.x[-1, 7] == pytest.approx(6.0, abs=0.1)  # flying +y at 6 m/s


def test_errors_shrink_from_an_offset(params):
    f = fly(params, state(x=5.0, y=-5.0, z=5.0), hold(0.0, 0.0, 10.0), 30.0)
    np.testing.assert_allclose(f.err[0, :3], [5.0, -5.0, -5.0])
    norm = np.linalg.norm(f.err[:, :3], axis=1)
    windows = norm.reshape(6, -1).max(axis=1)  # 5 s windows
    assert np.all(np.diff(windows) < 0.0)
    assert norm[f.t >= 10.0][0] < 0.1 * norm[0]
    assert np.max(norm[f.t >= 20.0]) < 0.01
    assert np.max(f.tilt) < MAX_TILT


def test_yaw_step(params_for_steps):
    params = params_for_steps
    t_step = 1.0

    def ref(t):
        return (Ref(0.0, 0.0, 10.0, 0.0, 0.0, 0.0), 0.5 * math.pi if t >= t_step else 0.0)

    f = fly(params, state(z=10.0), ref, 15.0)
    assert f.err[int(round(t_step / DT)), 3] == pytest.approx(-0.5 * math.pi)
    assert np.max(np.abs(f.err[f.t >= t_step + 10.0, 3])) < math.radians(2.0)
    assert np.max(f.x[:, PSI]) - 0.5 * math.pi < math.radians(20.0)  # overshoot
    assert np.max(np.abs(f.err[:, :3])) < 0.05  # the position held while turning
    assert np.max(np.abs(f.u[:, 3])) <= params.tau_max["tau_psi"]


def test_yaw_error_is_wrapped(params):
    # from 170 deg to -170 deg is +20 deg through 180, not -340
    ref = hold(0.0, 0.0, 10.0, psi_ref=math.radians(-170.0))
    f = fly(params, state(z=10.0, psi=math.radians(170.0)), ref, 15.0)
    assert f.err[0, 3] == pytest.approx(math.radians(-20.0))
    assert np.max(np.abs(f.err[:, 3])) <= math.radians(20.0) + 1e-9
    assert np.max(f.x[:, PSI]) > math.pi  # it went through 180 deg
    assert abs(f.err[-1, 3]) < math.radians(1.0)


@pytest.mark.parametrize(
    "plant",
    [QuadrotorParams(m=2.4), QuadrotorParams(I_xx=1.6, I_yy=1.6, I_zz=3.0), QuadrotorParams(m=1.7, I_xx=1.0, I_yy=1.0)],
)
def test_offset_on_a_mismatched_quadrotor(params, plant):
    # m and the inertias in the controller (eq 29, gamma0) are the nominal ones
    f = fly(params, state(x=5.0, y=-5.0, z=5.0), hold(0.0, 0.0, 10.0), 30.0, plant=plant)
    assert np.all(np.isfinite(f.x)) and np.max(f.tilt) < MAX_TILT
    assert np.max(np.abs(f.err[f.t >= 20.0, :3])) < 0.3
    assert np.max(np.abs(f.err[f.t >= 20.0, 3:])) < math.radians(1.0)


# --- one sample by hand, eq (29), limits and reset ---------------------------------------


def test_first_sample_by_hand(params):
    # at rest, level, 1 m past a still reference in x: beta(0) = alpha(0), so beta_dot = 0
    c = FuzzyDscAircraftController(params)
    still = Ref(0.0, 0.0, 10.0, 0.0, 0.0, 0.0)
    F_f, tau_phi, tau_theta, tau_psi = c.compute(state(x=1.0, z=10.0), still, 0.0, DT)
    lx = params.loops["x"]
    gamma = c.fls["x"].norm(0.0) + 1.0  # eq (24)
    kappa = gamma**2 / (2 * lx.a**2)
    u_xe = 0.0 - (-params.k_e["x"] * 1.0)  # xdot - beta_x, beta_x = alpha_x of eq (18)
    chi_x = -lx.k * u_xe - lx.lambda0 * kappa * u_xe - 1.0  # eq (27), with its -x_ae
    a_x = lx.gamma0 * chi_x  # eq (26)
    assert F_f == pytest.approx(params.m * math.hypot(a_x, params.g), rel=1e-12)  # eq (29)
    theta_al = math.atan2(a_x, params.g)
    assert c.errors.theta_al == pytest.approx(theta_al, rel=1e-12) and c.errors.phi_al == 0.0
    # pitch: theta_ae = -theta_al, r_e = 0 - beta_theta = k_thetae theta_ae, eq (41) and (40)
    lt = params.loops["theta"]
    theta_ae = -theta_al
    r_e = params.k_e["theta"] * theta_ae
    kappa_t = (c.fls["theta"].norm(0.0) + 1.0) ** 2 / (2 * lt.a**2)
    chi_t = -lt.k * r_e - lt.lambda0 * kappa_t * r_e - theta_ae
    assert tau_theta == pytest.approx(lt.gamma0 * chi_t, rel=1e-12)
    assert tau_phi == 0.0 and tau_psi == 0.0


@pytest.mark.parametrize(
    "psi,psi_ref,dx,dy,theta_sign,phi_sign",
    [
        (0.0, 0.0, 1.0, 0.0, 1, 0),
        (0.0, 0.0, 0.0, 1.0, 0, -1),
        (0.5 * math.pi, 0.5 * math.pi, 0.0, 1.0, 1, 0),
        (0.0, 0.5 * math.pi, 1.0, 0.0, 1, 0),
    ],
)
def test_attitude_references_point_the_thrust_at_the_reference(params, psi, psi_ref, dx, dy, theta_sign, phi_sign):
    # reference ahead of a level hover: eq (29) at the measured yaw tilts the thrust toward it,
    # also while the yaw is still turning to psi_ref (last case)
    c = FuzzyDscAircraftController(params)
    c.compute(state(z=10.0, psi=psi), Ref(dx, dy, 10.0, 0.0, 0.0, 0.0), psi_ref, DT)
    e = c.errors
    for ref, sign in ((e.theta_al, theta_sign), (e.phi_al, phi_sign)):
        if sign:
            assert np.sign(ref) == sign and abs(ref) > math.radians(0.5)
        else:
            assert ref == pytest.approx(0.0, abs=1e-12)
    assert (e.phi_ae, e.theta_ae) == pytest.approx((-e.phi_al, -e.theta_al))  # the UAV is level
    assert e.psi_ad == psi_ref


def test_input_limits_are_respected(params):
    # from a 5 m offset, its thrust held at 30 N, the unlimited law asks up to 10 N m of roll
    p = replace(params, F_max=30.0, tau_max=dict.fromkeys(("tau_phi", "tau_theta", "tau_psi"), 2.5))
    f = fly(p, state(x=5.0, y=-5.0, z=5.0), hold(0.0, 0.0, 10.0), 30.0)
    assert np.max(f.u[:, 0]) <= 30.0 and np.min(f.u[:, 0]) >= p.F_min
    assert np.max(np.abs(f.u[:, 1:])) <= 2.5
    # the limits were active (the unlimited run asks for more), so the check can fail
    assert np.count_nonzero(f.u[:, 0] == 30.0) > 3
    assert np.count_nonzero(np.abs(f.u[:, 1:3]) == 2.5) > 3
    assert np.max(np.abs(f.err[f.t >= 25.0, :3])) < 0.05


def test_reset_restores_initial_estimates(params):
    f = fly(params, state(x=5.0, y=-5.0, z=5.0), hold(0.0, 0.0, 10.0), 5.0)
    c = f.controller
    assert c.loops["x"].lambda_hat > 0.0 and c.loops["z"].gamma_hat != params.loops["z"].gamma0
    c.reset()
    for ch in CHANNELS:
        g = params.loops[ch]
        assert (c.loops[ch].lambda_hat, c.loops[ch].gamma_hat) == (g.lambda0, g.gamma0)
        assert c.filters[ch].beta is None
    assert c.errors is None
    again = fly(params, state(x=5.0, y=-5.0, z=5.0), hold(0.0, 0.0, 10.0), 5.0, controller=c)
    np.testing.assert_array_equal(again.u, f.u)
    np.testing.assert_array_equal(again.x, f.x)


# --- the quantized attitude links (docs/equations.md, "UAV loops") ------------------------


def _link(cfg: dict, ch: str, u_min_scale: float = 1.0):
    """Channel ``ch``'s hysteresis link as configured, its u_min scaled by ``u_min_scale``."""
    q = prefixed(cfg["quantizer_channel"], f"{ch}.")
    return make_link("hysteresis", {**q, "u_min": u_min_scale * q["u_min"]})


def _roll_axis_share(p: FuzzyDscAircraftParams, link, phi0: float = 0.02, n: int = 6000) -> float:
    """One roll axis, the roll channel of the controller (its DSC filter, loop and eq 41) on the
    quadrotor's roll dynamics phi'' = tau_phi d / I_xx (held over DT, exact), behind ``link``,
    the reference still at 0, from ``phi0`` [rad]: the share of the steps after the first quarter on
    which the delivered torque changed."""
    from usvuav_control.laws import aircraft_fuzzy_dsc as U

    c = FuzzyDscAircraftController(p)
    parts = c._parts[CHANNELS.index("phi")]
    quad = QuadrotorParams()
    b = quad.d / quad.I_xx
    phi, rate, sent = phi0, 0.0, []
    for _ in range(n):
        tau, alpha = U._channel(parts, phi, 0.0, rate)
        parts[3].adapt(DT)
        parts[1].advance(alpha, DT)
        sent.append(link(tau))
        acc = sent[-1] * b
        phi, rate = phi + rate * DT + 0.5 * acc * DT * DT, rate + acc * DT
    s = np.array(sent[n // 4 :])
    return float(np.mean(np.diff(s) != 0.0))


@pytest.mark.parametrize("k_phi,k_phie", [(4.0, 2.25), (5.0, 3.0), (7.0, 3.0)])
def test_the_attitude_links_own_pulse_cycle_takes_k0_dt2_over_2_minus_d_dt(k_phi, k_phie):
    """With the reference still, the quantized roll loop settles into one-sample pulses of u_min
    that each reverse the roll rate: it drifts at half a pulse's rate change, u_min dt d / (2 I),
    across the band where |tau| < u_min, which takes 4 (1 - D dt / 2) / (K0 dt) s, and sends
    twice per crossing. Its share of the steps is K0 dt^2 / (2 - D dt), K0 = k_phi k_phie + 1 and
    D = k_phi + k_phie, with hat-Gamma_phi = I / d (the prior right) and the continuous beta_dot
    (the sampled DSC derivative puts the measured share within a fifth of it); u_min does not
    enter. With hat-lambda held at 0 (its forcing kappa e^2 does not scale; hat-Gamma's, -chi e,
    neither, but it is negligible under the 1e3 leakage) the loop and the quantizer are
    homogeneous: 10 x u_min from a 10 x larger start gives the same cycle, 10 x larger."""
    cfg = load_config("mission")
    c = dict(cfg["uav_controller"], k_phi=k_phi, inner_rate_phi=k_phi, k_phie=k_phie)
    p = FuzzyDscAircraftParams.from_config(c)
    k0, d = k_phi * k_phie + 1.0, k_phi + k_phie
    share = _roll_axis_share(p, _link(cfg, "tau_phi"))
    assert share == pytest.approx(k0 * DT**2 / (2.0 - d * DT), rel=0.2)
    linear = FuzzyDscAircraftParams.from_config(dict(c, lambda_max_phi=0.0))
    one = _roll_axis_share(linear, _link(cfg, "tau_phi"))
    assert one > 0.05
    assert _roll_axis_share(linear, _link(cfg, "tau_phi", 10.0), phi0=0.2) == pytest.approx(one, rel=0.05)


def _hover_with_links(p: FuzzyDscAircraftParams, cfg: dict, x0: float, y0: float, t_end: float = 120.0) -> Flight:
    """:func:`fly` behind the four hysteresis links (config quantizer_channel), holding a still
    reference at (0, 0, 10) m from (x0, y0, 10) at rest, no wind."""
    links = [_link(cfg, ch) for ch in ("f_f", "tau_phi", "tau_theta", "tau_psi")]
    return fly(p, state(x=x0, y=y0, z=10.0), hold(0.0, 0.0, 10.0), t_end, links=links)


def _dead_band_m(p: FuzzyDscAircraftParams, cfg: dict, lam: float) -> float:
    """The hover position error at which the pitch command reaches the link's u_min, hat-lambda_x
    at ``lam``: at rest eq (27) gives Gamma_x chi = -Gamma_x (k_x k_xe + 1 + lam kappa k_xe) x_ae
    (kappa of eq 24 at zero speed), eq (29) theta_al = that / g, and eq (41) tau_theta =
    Gamma_theta K0 theta_al, K0 = k_theta k_thetae + 1."""
    lx, lt = p.loops["x"], p.loops["theta"]
    kappa = (GaussianFLS(p.fls_centres["x"], p.fls_width["x"]).norm(0.0) + 1.0) ** 2 / (2.0 * lx.a**2)
    k0 = lt.k * p.k_e["theta"] + 1.0
    stiffness = lx.k * p.k_e["x"] + 1.0 + lam * kappa * p.k_e["x"]
    return cfg["quantizer_channel"]["tau_theta.u_min"] * p.g / (lt.gamma0 * k0 * lx.gamma0 * stiffness)


def _link_shares(u: np.ndarray) -> np.ndarray:
    """Per roll and pitch link, the share of the steps on which the delivered torque changed."""
    return np.mean(np.diff(u[:, 1:3], axis=0) != 0.0, axis=0)


def test_hover_behind_the_links_holds_the_dead_band_the_gains_give():
    """The default gains (hat-Gamma_x(0) = inner_rate_x / k_x = 0.125) in hover, no wind. A lasting
    offset drives hat-lambda_x to its bound, so the band in which the pitch and roll commands stay
    under u_min (nothing sent) is the one at lambda_max: a start just inside it stays where it is
    for two minutes, a start just outside the band at hat-lambda = 0 moves. From (2, 1) m the drone
    closes to within the band, and its links then pulse at their own cycle's share (about 8 %).
    With eq (27)'s -x_ae term weighted 1 (k_x = inner_rate_x, the old tuning) the band is a fifth
    as wide and the same hover keeps roll and pitch changing on about 20 % of the steps."""
    cfg = load_config("mission")
    c = cfg["uav_controller"]
    p = FuzzyDscAircraftParams.from_config(c)
    band, band_0 = _dead_band_m(p, cfg, c["lambda_max_x"]), _dead_band_m(p, cfg, 0.0)
    assert 0.45 < band < band_0 < 0.75  # 0.51 and 0.70 m at the defaults
    f = _hover_with_links(p, cfg, 0.9 * band, -0.9 * band)
    assert np.count_nonzero(np.diff(f.u[:, 1:3], axis=0)) == 0
    np.testing.assert_allclose(f.x[-1, :2], [0.9 * band, -0.9 * band], atol=1e-3)
    f = _hover_with_links(p, cfg, 1.1 * band_0, 0.0, t_end=30.0)
    assert np.count_nonzero(np.diff(f.u[:, 2])) > 0 and f.x[-1, 0] < 1.1 * band_0 - 0.1
    f = _hover_with_links(p, cfg, 2.0, 1.0)
    late = f.t >= 60.0
    assert np.max(np.hypot(*f.x[late, :2].T)) < band
    shares = _link_shares(f.u[late])
    assert np.all(0.05 < shares) and np.all(shares < 0.10)
    stiff = FuzzyDscAircraftParams.from_config(dict(c, k_x=0.5, k_y=0.5))
    assert _dead_band_m(stiff, cfg, c["lambda_max_x"]) < 0.25 * band
    f = _hover_with_links(stiff, cfg, 2.0, 1.0)
    assert np.all(_link_shares(f.u[late]) > 0.15)


@pytest.mark.parametrize("law", ["adaptive_fuzzy_dsc", "cascaded_pid"])
def test_a_drone_law_on_hold_keeps_its_estimates_and_adapts_again_once_released(law):
    """hold_adaptation (the drone on its own safe command: docs/equations.md "The drone's hold and
    return"): while held, every estimate of the law (the fuzzy law's hat-lambda, hat-Gamma, W; the
    PID's integrals) stays where it is however far the reference runs away (the hold keeps the drone
    still while its LVA goes on); released, they move again."""
    from usvuav_control.factories import aircraft_controller

    cfg = load_config(overrides={"/**": {"uav_enabled": True}, "uav_controller": {"law": law}})["uav_controller"]
    c = aircraft_controller(cfg)
    uav = Quadrotor(QuadrotorParams(), state(z=10.0), H_INT)
    ref = Ref(5.0, 3.0, 12.0, 0.0, 0.0, 0.0)
    for _ in range(50):  # flying to a point: the estimates moving
        uav.step(*c.compute(uav.x, ref, 0.3, DT), period_s=DT)
    before = c.diagnostics()
    c.hold_adaptation({"f_f": False, "tau_phi": True, "tau_theta": False, "tau_psi": False})
    far = Ref(80.0, -40.0, 12.0, 4.0, -2.0, 0.0)  # the LVA runs on
    for _ in range(100):
        c.compute(uav.x, far, 0.3, DT)  # (the drone does not apply these: it is on its own command)
    after = c.diagnostics()
    states = [k for k in before if isinstance(before[k], float) and not k.endswith(("at_bound", ".fls"))]
    assert states, before
    assert all(after[k] == before[k] for k in states), {k: (before[k], after[k]) for k in states}
    c.hold_adaptation(dict.fromkeys(("f_f", "tau_phi", "tau_theta", "tau_psi"), False))
    for _ in range(20):
        c.compute(uav.x, far, 0.3, DT)
    assert any(c.diagnostics()[k] != after[k] for k in states)
