"""The classic baselines on the cores, ROS-free: the PID axis and its pole placement, the ship's LOS-PID
and the drone's cascaded PID in closed loop (they settle, no input at its limit, their loops ordered and
at the paper's law's bandwidths), and the uniform and logarithmic links (their defining properties)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvuav_control.factories import link, ship_controller
from usvuav_control.laws.pid import PidAxis, PidGains, pi_first_order, pid_second_order
from usvuav_control.links.logarithmic import LogarithmicQuantizer
from usvuav_control.links.uniform import UniformQuantizer
from usvuav_msgs_py.params import ConfigError, load_config
from usvuav_msgs_py.schemes import scheme_file
from usvuav_sim.analysis import metrics as M
from usvuav_sim.run.closed_loop import ClosedLoop


def run(scenario, scheme=None, overrides=None, seed=1):
    cfg = load_config(
        scenario, dict(overrides or {}, **{"/**": {"seed": seed}}), [scheme_file(scheme)] if scheme else ()
    )
    return cfg, ClosedLoop(cfg).run()


# --- the PID axis -----------------------------------------------------------------------------


def test_conditional_integration_holds_the_integrator_at_the_limit():
    ax = PidAxis(PidGains(kp=1.0, ki=10.0))
    u, clipped = ax(5.0, 0.0, 0.1, 0.0, -2.0, 2.0)  # 5 > 2: clipped, the error drives further out
    assert (u, clipped) == (2.0, True) and ax.integral == 0.0 and ax.at_bound == 1
    u, clipped = ax(-1.0, 0.0, 0.1, 0.0, -2.0, 2.0)  # inside: integrates
    assert not clipped and ax.integral == pytest.approx(-1.0) and ax.at_bound == 1


def test_the_integral_term_is_clamped():
    ax = PidAxis(PidGains(kp=0.0, ki=1.0, i_max=0.25))
    for _ in range(10):
        ax(1.0, 0.0, 0.1, 0.0, -10.0, 10.0)
    assert ax.integral == 0.25 and ax.at_bound == 10 - 2  # the third sample reaches the bound


def test_pole_placement_puts_the_poles_where_asked():
    m, d, w, z = 1.2e5, 2.15e4, 1.0, 1.0
    kp, ki = pi_first_order(m, d, w, z)
    assert np.allclose(np.sort(np.roots([m, d + kp, ki]).real), [-w, -w], atol=1e-6)
    m, d, w, z, wi = 6.36e7, 8.02e6, 0.469, 0.938, 0.0469
    kp, ki, kd = pid_second_order(m, d, w, z, wi)
    got = np.sort_complex(np.roots([m, d + kd, kp, ki]))
    want = np.sort_complex(np.roots(np.polymul([1.0, 2 * z * w, w * w], [1.0, wi])))
    assert np.allclose(got, want, atol=1e-9)


# --- the ship's LOS-PID -----------------------------------------------------------------------


def test_los_pid_heading_is_placed_at_the_paper_laws_heading_poles():
    """Equal bandwidth: on the nominal ship the PID's heading loop has the two poles of the paper's
    heading cascade s^2 + a s + a k_re (a = inner_rate_r + d_r1 / m_r), plus its slow integral pole."""
    cfg = load_config()
    c, pl = cfg["usv_controller"], cfg["plant"]
    law = ship_controller(dict(c, law="los_pid"))
    a = c["inner_rate_r"] + pl["usv.d_r1"] / pl["usv.m_r"]
    paper = np.roots([1.0, a, a * c["k_re"]])
    g = law.gains["tau_r"]
    poles = np.roots([pl["usv.m_r"], pl["usv.d_r1"] + g.kd, g.kp, g.ki])
    slow = poles[np.argmin(np.abs(poles))]
    fast = np.sort_complex(poles[np.abs(poles) > abs(slow) * 1.5])
    assert np.allclose(fast, np.sort_complex(paper), rtol=5e-3)
    assert abs(slow) == pytest.approx(c["los_pid.integral_ratio"] * c["los_pid.heading_omega"], rel=1e-6)
    # the speed loop (double pole at -surge_omega) at least 3 times faster than the along-track loop
    assert c["los_pid.surge_omega"] * min(1.0, c["los_pid.surge_zeta"]) >= 3.0 * c["los_pid.k_s"]


@pytest.mark.parametrize("scheme", ["los_pid", "los_pid_hysteresis"])
def test_los_pid_settles_in_the_comparison_without_saturation(scheme):
    cfg, log = run("comparison", scheme)
    c = cfg["usv_controller"]
    m = M.usv_metrics(
        log.ship,
        log.lvs,
        log.usv_cmd,
        (0.0, 0.0),
        1.0,
        True,
        0,
        t=log.t,
        t_settle=10.0,
        raw=log.usv_raw,
        limits=(c["tau_u_max"], c["tau_r_max"]),
        surge=log.ship[:, 3],
    )
    assert log.finished
    s = m["settled"]
    assert s["mae_z_se_m"] < c["delta"] + 0.5 and s["mae_psi_e_deg"] < 2.0
    assert m["saturated_steps"] == {"tau_u": 0, "tau_r": 0} and m["min_surge_mps"] >= 0.0
    assert m["max_abs_raw"]["tau_r"] < 0.7 * c["tau_r_max"] and m["max_abs_raw"]["tau_u"] < 0.7 * c["tau_u_max"]
    law = log.controllers["usv"]
    assert set(law.diagnostics()) == {
        "tau_u.integral",
        "tau_u.integral.at_bound",
        "tau_r.integral",
        "tau_r.integral.at_bound",
        "samples",
    }
    # the speed integrator carries the drag the linear feed-forward misses: most of f_u(6 m/s), never clamped
    d = law.diagnostics()
    assert d["tau_u.integral"] > 0.3 * M.mci(log.usv_cmd[:, 0]) and d["tau_u.integral.at_bound"] == 0


def test_los_pid_integrator_matters_on_the_mismatched_ship():
    """The integral term is what holds the gap on a heavier, more damped ship in a wind: bounded at a
    tenth of tau_u_max it clamps, and the ship falls behind by more than a metre."""
    _, free = run("mismatch", "los_pid", seed=1)
    _, clamped = run("mismatch", "los_pid", {"usv_controller": {"los_pid.integral_limit_u": 0.1}}, seed=1)
    z = [np.mean(np.hypot(*(lg.lvs[lg.t >= 10, :2] - lg.ship[lg.t >= 10, :2]).T)) for lg in (free, clamped)]
    assert clamped.controllers["usv"].diagnostics()["tau_u.integral.at_bound"] > 1000
    assert z[1] > z[0] + 1.0


def test_a_bad_gain_of_a_law_names_the_law_and_the_parameter():
    with pytest.raises(ConfigError, match=r"usv_controller\.los_pid\.surge_omega = -1.0 is not allowed"):
        load_config(overrides={"usv_controller": {"law": "los_pid", "los_pid.surge_omega": -1.0}})
    with pytest.raises(
        ConfigError,
        match=r"usv_controller\.los_pid\.surge_omega = 0\.05 is not allowed \(surge_zeta 1\): "
        r"2 surge_zeta surge_omega must exceed prior_d_u1 / prior_m_u = 0\.179 1/s",
    ):
        load_config(overrides={"usv_controller": {"law": "los_pid", "los_pid.surge_omega": 0.05}})
    with pytest.raises(
        ConfigError,
        match=r"los_pid\.heading_omega = 0\.05 is not allowed .* must be at least "
        r"prior_d_r1 / prior_m_r = 0\.126 1/s",
    ):
        load_config(
            overrides={"usv_controller": {"law": "los_pid", "los_pid.heading_omega": 0.05, "los_pid.heading_zeta": 0.5}}
        )


# --- the drone's cascaded PID -----------------------------------------------------------------


@pytest.mark.parametrize("links", ["hysteresis", "pass_through"])
def test_cascaded_pid_flies_the_mission_within_its_limits(links):
    cfg, log = run(
        "mission_calm",
        overrides={
            "uav_controller": {"law": "cascaded_pid"},
            "quantizer_channel": {f"{ch}.mode": links for ch in ("f_f", "tau_phi", "tau_theta", "tau_psi")},
        },
    )
    c = cfg["uav_controller"]
    assert log.finished
    tilt = M.tilt_deg(log.uav[:, 3], log.uav[:, 4])
    assert tilt.max() < 15.0
    assert [
        M.saturated_steps(log.uav_raw[:, i], c[f"{ch}_max"])
        for i, ch in enumerate(("tau_phi", "tau_theta", "tau_psi"), start=1)
    ] == [0, 0, 0]
    assert log.uav_raw[:, 0].max() < c["F_max"] and log.uav_raw[:, 0].min() > c["F_min"]
    e = np.abs(log.uav[:, :3] - log.lva[:, :3]).mean(axis=0)
    assert e[0] < 1.0 and e[1] < 1.0 and e[2] < 0.1
    assert math.hypot(*(log.uav[-1, :2] - log.ship[-1, :2])) < 5.0  # the rendezvous


def test_cascaded_pid_loops_are_ordered():
    """On the gains the law builds: the attitude loop (s^2 + rate s + rate k_att, the rate PI's kp over the
    inertia) at least 3 times faster than the x / y loop it serves (s^2 + kp_v s + kp_v k_pos), the rate
    loop faster than the attitude's; and x / y at the paper's law's closed loop s^2 + 0.525 s + 0.225."""
    from usvuav_control.factories import aircraft_controller

    c = load_config()["uav_controller"]
    law = aircraft_controller(dict(c, law="cascaded_pid"))
    kv = law.velocity["x"].g.kp
    rate = law.rate["phi"].g.kp / c["cascaded_pid.prior_roll_pitch"]
    pos = math.sqrt(kv * c["cascaded_pid.k_pos_xy"])
    att = math.sqrt(rate * c["cascaded_pid.k_att_rp"])
    assert att >= 3.0 * pos and rate > c["cascaded_pid.k_att_rp"]
    assert kv == pytest.approx(0.525) and kv * c["cascaded_pid.k_pos_xy"] == pytest.approx(0.225, rel=0.01)
    assert law.velocity["z"].g.kp >= 3.0 * c["cascaded_pid.k_pos_z"]


def test_cascaded_pid_velocity_integrators_hold_where_the_tilt_limit_cuts():
    """A position error far beyond what max_tilt can give: the x integrator holds (counted at its
    bound) instead of winding up; a small error integrates."""
    from types import SimpleNamespace

    from usvuav_control.factories import aircraft_controller

    c = load_config()["uav_controller"]
    law = aircraft_controller(dict(c, law="cascaded_pid"))
    ref = SimpleNamespace(x=500.0, y=0.0, z=0.0, vx=0.0, vy=0.0, vz=0.0, psi=0.0, r=0.0)
    hover = [0.0] * 12
    for _ in range(50):
        law.compute(hover, ref, 0.0, 0.1)
    assert law.velocity["x"].integral == 0.0 and law.velocity["x"].at_bound == 50
    law.reset()
    law.compute(hover, SimpleNamespace(**{**vars(ref), "x": 0.5}), 0.0, 0.1)
    assert law.velocity["x"].integral > 0.0 and law.velocity["x"].at_bound == 0


# --- the uniform and logarithmic links --------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e7, 1e7, allow_nan=False), st.floats(1e-3, 1e6))
def test_uniform_quantizer_rounds_to_the_nearest_level(u, step):
    """Within half a step of u, on a multiple of the step, odd (the halves at the boundary: below)."""
    q = UniformQuantizer(step)
    v = q(u)
    ulp = 1e-12 * max(abs(u), step)  # floating point's share
    assert abs(v - u) <= 0.5 * step + ulp
    assert v / step == pytest.approx(round(v / step), rel=1e-12, abs=1e-9)
    assert UniformQuantizer(step)(-u) == -v or (v == 0.0 and UniformQuantizer(step)(-u) == 0.0)


def test_uniform_quantizer_dead_zone_and_halves_exactly():
    for step in (1.0, 3.0, 2.4e4, 0.05):
        q = UniformQuantizer(step)
        assert q(math.nextafter(0.5 * step, 0.0)) == 0.0 and q(0.5 * step) == step and q(-0.5 * step) == -step
        assert q(math.nextafter(1.5 * step, 0.0)) == step and q(1.5 * step) == 2.0 * step
        held = q(7.2 * step)
        assert q(float("nan")) == held and q(float("inf")) == held  # not sent: the actuator keeps its value


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e7, 1e7, allow_nan=False), st.floats(0.05, 0.95))
def test_logarithmic_quantizer_keeps_the_sector_bound(u, rho):
    """Fu and Xie's sector bound: |q(u) - u| <= delta |u| outside the dead zone, q(u) a level u_j."""
    q = LogarithmicQuantizer(rho, 2.0e4)
    v = q(u)
    if abs(u) <= q.u_min / (1 + q.delta):
        assert v == 0.0
        return
    assert abs(v - u) <= q.delta * abs(u) * (1 + 1e-9)
    j = q.level_index(abs(u))
    assert abs(v) == q.u_j(j) and math.copysign(1.0, v) == math.copysign(1.0, u)


def test_logarithmic_quantizer_has_no_memory_and_the_hysteresis_one_has():
    """The same input gives the same output whatever came before (the static quantizer); the
    hysteresis quantizer holds its level inside the gap (eq 8's Q(t^-) case)."""
    cfg = load_config()["quantizer_channel"]
    p = {"rho": cfg["tau_u.rho"], "u_min": cfg["tau_u.u_min"]}
    log_q, hyst = link("logarithmic", p), link("hysteresis", p)
    ramp = np.linspace(0.0, 8e5, 400)
    level = [hyst(u) for u in ramp][-1]
    [log_q(u) for u in ramp]
    u_back = 0.995 * level  # just below the level: inside the hysteresis gap
    assert hyst(u_back) == level  # eq (8)'s Q(t^-): held
    fresh = link("logarithmic", p)
    assert log_q(u_back) == fresh(u_back) != level  # the static quantizer: decided by u alone, the level below


def test_static_quantizers_chatter_where_the_hysteresis_one_does_not():
    """A command jittering around a level's threshold: the uniform and logarithmic links change on
    most samples, the hysteresis quantizer (its gap wider than the jitter: rule 2) never after its first."""
    cfg = load_config()["quantizer_channel"]
    rng = np.random.default_rng(3)
    hyst = link("hysteresis", {"rho": cfg["tau_u.rho"], "u_min": cfg["tau_u.u_min"]})
    log_q = link("logarithmic", {"rho": cfg["tau_u.rho"], "u_min": cfg["tau_u.u_min"]})
    uni = link("uniform", {"step": cfg["tau_u.step"]})
    threshold = log_q.u_j(60) / (1 - log_q.delta)  # a boundary of the static quantizer near 7.5e5 N
    jitter = threshold + rng.uniform(-5e3, 5e3, 500)  # 1e4 N peak to peak, under the 3.1 % gap
    for q in (hyst, log_q):
        [q(u) for u in jitter]
    [uni(u) for u in uni.step * (np.round(threshold / uni.step) + 0.5) + rng.uniform(-5e3, 5e3, 500)]
    assert hyst.transmissions <= 2
    assert log_q.transmissions > 100 and uni.transmissions > 100


@pytest.mark.parametrize("scheme", ["fuzzy_uniform", "fuzzy_logarithmic"])
def test_the_static_links_in_closed_loop_settle_without_saturation(scheme):
    """The paper's law behind the uniform and the logarithmic quantizer: the comparison completes, no
    input at its limit, and the links send far more than the hysteresis quantizer (>= 10 % of the steps
    on tau_u against its 3 %): they have no memory to hold a level."""
    cfg, log = run("comparison", scheme)
    c = cfg["usv_controller"]
    m = M.usv_metrics(
        log.ship,
        log.lvs,
        log.usv_cmd,
        (0.0, 0.0),
        1.0,
        True,
        0,
        t=log.t,
        t_settle=10.0,
        raw=log.usv_raw,
        limits=(c["tau_u_max"], c["tau_r_max"]),
        surge=log.ship[:, 3],
    )
    assert log.finished and m["saturated_steps"] == {"tau_u": 0, "tau_r": 0}
    assert m["settled"]["mae_z_se_m"] < c["delta"] + 1.0 and m["settled"]["mae_psi_e_deg"] < 2.0
    assert m["settled"]["transmission_fraction_tau_u"] > 0.1
