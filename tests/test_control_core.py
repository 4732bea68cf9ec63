"""The control core in closed loop, ROS-free (usvuav_sim.run.closed_loop): a clean start, the loops'
time-scale ordering, adaptation that moves and matters, and the metrics issue 12 added."""

import math

import numpy as np
import pytest

from usvuav_control.laws.bandwidths import lateral_mode, ship_loop_rates
from usvuav_control.laws.ship_fuzzy_dsc import FuzzyDscShipParams
from usvuav_msgs_py.params import load_config
from usvuav_msgs_py.schemes import scheme_file
from usvuav_sim.analysis import metrics as M
from usvuav_sim.plant.ship_model import ShipParams
from usvuav_sim.run.closed_loop import ClosedLoop


def run(scenario, scheme=None, overrides=None, seed=1):
    cfg = load_config(
        scenario, dict(overrides or {}, **{"/**": {"seed": seed}}), [scheme_file(scheme)] if scheme else ()
    )
    return cfg, ClosedLoop(cfg).run()


@pytest.fixture(scope="module")
def comparison():
    return run("comparison", "proposed")


@pytest.fixture(scope="module")
def mission_calm():
    return run("mission_calm")


def usv_block(cfg, log):
    c = cfg["usv_controller"]
    return M.usv_metrics(
        log.ship,
        log.lvs,
        log.usv_cmd,
        (0.0, 0.0),
        1.0,
        True,
        0,
        t=log.t,
        t_settle=cfg["plant"]["t_settle_s"],
        raw=log.usv_raw,
        limits=(c["tau_u_max"], c["tau_r_max"]),
        surge=log.ship[:, 3],
    )


# --- a clean start ------------------------------------------------------------------------


@pytest.mark.parametrize("fixture", ["comparison", "mission_calm"])
def test_start_without_reversal_or_saturation(fixture, request):
    """The LVS starts start_ahead_m ahead of the ship on its heading at its speed: z_se(0) >= delta,
    no initial heading error, eq (18) asks for a forward speed, and no input reaches its limit."""
    cfg, log = request.getfixturevalue(fixture)
    c = cfg["usv_controller"]
    z0 = math.hypot(*(log.lvs[0, :2] - log.ship[0, :2]))
    assert z0 == pytest.approx(cfg["guidance"]["usv.start_ahead_m"]) and z0 >= c["delta"]
    assert log.lvs[0, 2] == pytest.approx(log.ship[0, 2]) and log.lvs[0, 3] == log.ship[0, 3] == 0.0
    m = usv_block(cfg, log)
    assert m["min_surge_mps"] >= 0.0  # no reversal, ever
    assert m["saturated_steps"] == {"tau_u": 0, "tau_r": 0}
    assert m["max_abs_raw"]["tau_u"] < 0.7 * c["tau_u_max"] and m["max_abs_raw"]["tau_r"] < 0.8 * c["tau_r_max"]
    # the first 10 s: tau_r well inside the steady turn's scale (no 1e9 N m spike as before)
    first = log.t < 10.0
    assert np.max(np.abs(log.usv_raw[first, 1])) < 0.5 * c["tau_r_max"]


def test_the_tau_r_link_never_runs_out_of_levels_in_the_comparison(comparison):
    """Quantizer rule 3 (docs/equations.md): a level is reached only once the input exceeds its
    step-up threshold, and the input is clipped at tau_r_max, so the link has a top level. The
    largest moment the controller asks stays below it: the top level is never even needed (rho 0.25,
    u_min 4.25e5 gave a top level of 1.7e6 N m against asks of 2.09e6)."""
    from usvuav_control.factories import link as make_link
    from usvuav_msgs_py.params import prefixed

    asked = 0.0
    for seed in (1, 2, 3):
        cfg, log = comparison if seed == 1 else run("comparison", "proposed", seed=seed)
        asked = max(asked, float(np.max(np.abs(log.usv_raw[:, 1]))))
    q = cfg["quantizer_channel"]
    # from level 0 one input steps up through every level whose threshold it exceeds: the top one
    top = make_link("hysteresis", prefixed(q, "tau_r."))(cfg["usv_controller"]["tau_r_max"])
    assert asked < top < cfg["usv_controller"]["tau_r_max"]


def test_lvs_speed_ramps_from_the_ships(comparison):
    cfg, log = comparison
    g = cfg["guidance"]
    u = log.lvs[:-1, 3]  # (the last sample: the LVS has stopped at the end of the profile)
    assert np.all(np.diff(u) >= -1e-12) and np.max(np.diff(u)) <= g["usv.accel_mps2"] * 0.1 + 1e-9
    assert u[-1] == pytest.approx(g["usv.u_d"])
    r = log.lvs[:, 4]
    assert np.max(np.abs(np.diff(r[:-1]))) <= g["usv.yaw_accel_max_rad_s2"] * 0.1 + 1e-12  # no step in r_sl


def test_waypoint_lvs_turns_within_its_yaw_acceleration_bound(mission_calm):
    """The L1 law of eq (11) slew-limited: r_sl never changes faster than yaw_accel_max, across steps
    too (at the W2 corner it would ask for more)."""
    cfg, log = mission_calm
    r = log.lvs[:-1, 4]
    bound = cfg["guidance"]["usv.yaw_accel_max_rad_s2"] * 0.1
    assert np.max(np.abs(np.diff(r))) <= bound * (1 + 1e-9)
    assert np.max(np.abs(np.diff(r))) > 0.9 * bound  # the bound was reached, so the check can fail


def test_drone_starts_clean_and_stays_within_its_physical_limits(mission_calm):
    """The drone's limits are a real quadrotor's (F_max 49.05 N, roll/pitch 12.26 N over the arm,
    yaw 0.42 N m): its reference starts where it is and joins the accompany point (a quintic
    blend), ramps its speed and climb rate at uav.accel_mps2, turns its heading within
    uav.yaw_accel_max_rad_s2 and passes the reference smoother (the detour's curvature steps), so
    no input reaches its limit."""
    cfg, log = mission_calm
    g = cfg["guidance"]
    lva, uav = log.lva, log.uav
    assert np.hypot(*(lva[0, :2] - uav[0, :2])) < 1e-9 and lva[0, 3] == pytest.approx(uav[0, 5])
    psi = np.unwrap(lva[:, 3])
    yaw_acc = np.diff(psi, 2) / 0.1**2
    assert np.max(np.abs(yaw_acc)) <= g["uav.yaw_accel_max_rad_s2"] * 1.001
    assert log.controllers["uav"].saturated == {"f_f": 0, "tau_phi": 0, "tau_theta": 0, "tau_psi": 0}
    raw = np.abs(log.uav_raw)
    c = cfg["uav_controller"]
    assert np.max(raw[:, 0]) < 0.6 * c["F_max"]
    assert np.max(raw[:, 1]) < 0.7 * c["tau_phi_max"] and np.max(raw[:, 2]) < 0.7 * c["tau_theta_max"]
    assert np.max(raw[:, 3]) < 0.6 * c["tau_psi_max"]


@pytest.mark.slow
def test_drone_fls_learns_the_mass_eq_29_misses():
    """uav_mismatch: a drone 30 % heavier than eq (29) assumes. With adaptation off it hangs about
    g (1 - 2.0/2.6) / (k_z k_ze) below its reference; the z channel's FLS weights (eq 22) learn
    the missing thrust (the rule at zero climb rate carries it) and take most of that error out,
    without more thrust changes; no input reaches its limit."""
    out = {}
    for adapt in ("on", "off"):
        cfg, log = run("uav_mismatch", overrides={"uav_controller": {"adaptation": adapt}})
        late = log.t > 60.0
        out[adapt] = (np.mean(np.abs(log.uav[late, 2] - log.lva[late, 2])), log)
    (z_on, on), (z_off, off) = out["on"], out["off"]
    assert 0.4 < z_off < 0.8 and z_on < 0.2 * z_off
    w = on.controllers["uav"].loops["z"].weights
    assert max(w) > 1.0 and off.controllers["uav"].loops["z"].weights in (None, [0.0] * len(w))
    assert on.controllers["uav"].saturated == dict.fromkeys(("f_f", "tau_phi", "tau_theta", "tau_psi"), 0)
    changes = [np.count_nonzero(np.diff(lg.uav_cmd[:, 0])) for lg in (on, off)]
    assert changes[0] <= 1.1 * changes[1]


# --- loops ------------------------------------------------------------------------------------


def test_every_inner_loop_is_faster_than_the_loop_it_serves():
    cfg = load_config("comparison")
    p, ship = FuzzyDscShipParams.from_config(cfg["usv_controller"]), ShipParams()
    for u_d in (4.0, 6.0):
        r = ship_loop_rates(p, ship.m_u, ship.d_u, ship.m_r, ship.d_r, u_d, p.delta)
        assert r["surge"] > 3.0 * r["along_track"] and r["surge_filter"] > r["along_track"]
        assert r["yaw_rate"] > 3.0 * r["heading"] and r["yaw_filter"] > r["yaw_rate"]
        # the line of sight at delta is not slower than the yaw-rate loop (docs/equations.md): its
        # lateral mode stays damped, zeta >= 0.3, which is what the default delta is chosen for
        zeta, _ = lateral_mode(u_d, p.delta, p.k_re, r["yaw_rate"])
        assert 0.3 <= zeta < 0.7


def test_uav_loops_are_ordered():
    """Each UAV channel's inner loop (its rate inner_rate = hat-Gamma(0) k / prior, eq 26/40) is
    faster than its outer gain k_e, and the attitude's outer loop k_phie at least 3 times faster
    than the x / y loop it serves. That loop is one second-order loop: with the attitude ideal,
    eq (18), (26) and (27) give x_ae'' + G (k_x + k_xe) x_ae' + G (k_x k_xe + 1) x_ae = 0, G =
    hat-Gamma_x (eq 27's -x_ae term adds the G). At the old G = 1 (k_x = 0.5) it ran at 1.05 rad/s,
    within 3 times of k_phie."""
    from usvuav_control.laws.aircraft_fuzzy_dsc import FuzzyDscAircraftParams

    p = FuzzyDscAircraftParams.from_config(load_config("mission")["uav_controller"])
    for ch in ("x", "y", "z", "psi", "phi", "theta"):
        assert p.loops[ch].inner_rate > p.k_e[ch], ch
    for ch in ("x", "y"):
        g, k, k_e = p.loops[ch].gamma0, p.loops[ch].k, p.k_e[ch]
        rate = max(abs(np.roots([1.0, g * (k + k_e), g * (k * k_e + 1.0)])))
        assert 3.0 * rate < min(p.k_e["phi"], p.k_e["theta"]), ch


def test_surge_loop_rate_is_what_the_rule_gives():
    """A speed step on the nominal ship, adaptation off, the drag at the start speed fed forward
    (what the FLS term supplies at cruise): the speed error decays at a_u + f_u'(u)/m_u (the rule
    hat-Gamma(0) = m_u a_u / k_u plus the ship's own damping slope), within 15 %; with the whole
    drag curve fed forward, at a_u alone."""
    from dataclasses import replace

    from usvuav_control.laws.fuzzy_dsc import AdaptiveFuzzyLoop
    from usvuav_sim.plant.ship_model import Ship, steady_surge_force

    p = FuzzyDscShipParams.from_config(load_config()["usv_controller"])
    g = replace(p.surge, adaptive=False)
    ship, u0 = ShipParams(), 4.0
    loop = AdaptiveFuzzyLoop(g)
    beta = u0 + 0.2  # a small step of the virtual speed

    def decay_rate(feedforward):
        loop.reset()
        s = Ship(ship, [0.0, 0.0, 0.0, u0, 0.0, 0.0], 0.02)
        errs = []
        for _ in range(40):
            tau = loop.compute(s.x[3] - beta, 0.0, 1.0) + feedforward(s.x[3])
            loop.adapt(0.1)
            s.step(tau, 0.0, 0.1)
            errs.append(abs(s.x[3] - beta))
        return -np.polyfit(np.arange(3, 20) * 0.1, np.log(errs[3:20]), 1)[0]

    f0 = steady_surge_force(ship, beta)
    r = ship_loop_rates(p, ship.m_u, ship.d_u, ship.m_r, ship.d_r, u0, p.delta)
    assert r["surge_with_damping"] == pytest.approx(
        g.inner_rate + (ship.d_u[0] + 2 * ship.d_u[1] * u0 + 3 * ship.d_u[2] * u0**2) / ship.m_u
    )
    assert decay_rate(lambda u: f0) == pytest.approx(r["surge_with_damping"], rel=0.15)
    assert decay_rate(lambda u: steady_surge_force(ship, u)) == pytest.approx(r["surge"], rel=0.15)


# --- adaptation -------------------------------------------------------------------------------


def test_estimates_move_and_stay_off_their_bounds(comparison):
    cfg, log = comparison
    ctl = log.controllers["usv"]
    for ch, loop in ctl.loops.items():
        assert loop.at_bound == {"lambda": 0, "gamma": 0, "fls": 0}, ch
        lam, fls = log.usv_est[(ch, "lambda")], log.usv_est[(ch, "fls")]
        assert np.ptp(lam) > 0.1 and np.ptp(fls) > 100.0  # they move
    # the surge FLS term carries the drag: W^T phi Gamma ~ f_u(6 m/s) at cruise
    from usvuav_sim.plant.ship_model import steady_surge_force

    cruise = log.t > 60.0
    drag = steady_surge_force(ShipParams(), 6.0)
    fls_force = np.median(log.usv_est[("tau_u", "fls")][cruise]) * ctl.surge.gamma_hat
    assert fls_force == pytest.approx(drag, rel=0.15)


def test_adaptation_matters():
    """adaptation off (estimates held): the drag shows as a lag of several metres; on: z_se ~ delta."""
    cfg_on, on = run("comparison", "adaptive_fuzzy")
    cfg_off, off = run("comparison", "adaptive_fuzzy", {"usv_controller": {"adaptation": "off"}})
    m_on, m_off = usv_block(cfg_on, on)["settled"], usv_block(cfg_off, off)["settled"]
    delta = cfg_on["usv_controller"]["delta"]
    assert m_on["mae_z_se_m"] < delta + 1.5 and m_off["mae_z_se_m"] > delta + 10.0
    assert m_on["mae_psi_e_lvs_deg"] < 0.25 * m_off["mae_psi_e_lvs_deg"]


# --- the metrics issue 12 added ------------------------------------------------------------


def test_flip_backs_on_a_chattering_signal():
    q = np.array([0, 1, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2], float)
    # 0->1 at 1 undone at 2; 1->0 at 2 undone at 6; 0->1 at 6 held (12 steps); 1->2 at 18 held
    assert M.flip_backs(q) == 2
    assert M.flip_backs(q, window=3) == 1
    assert M.flip_backs(np.full(50, 3.0)) == 0
    square = np.tile([1.0, 1.0, 2.0, 2.0], 25)  # a square wave of period 4: every change undone
    changes = np.count_nonzero(np.diff(square))
    assert M.flip_backs(square) == changes - 1  # all but the last, which the series ends before undoing


def test_settled_block_against_a_hand_computation():
    t = np.arange(200) * 0.1
    ship = np.zeros((200, 3))
    lvs = np.zeros((200, 3))
    lvs[:, 0] = np.where(t < 10.0, 20.0, 5.0)  # z_se 20 m before t_settle, 5 m after
    cmd = np.zeros((200, 2))
    cmd[:, 0] = np.where(t < 10.0, 1.0e6, 7.0e5)
    cmd[150:, 1] = 1.0e5
    m = M.usv_metrics(ship, lvs, cmd, (0, 0), 1.0, True, 0, t=t, t_settle=10.0)
    s = m["settled"]
    assert m["mae_z_se_m"] == pytest.approx((100 * 20 + 100 * 5) / 200)
    assert s["mae_z_se_m"] == pytest.approx(5.0) and s["steps"] == 100 and s["t_settle_s"] == 10.0
    assert s["mci_tau_u"] == pytest.approx(7.0e5) and s["mvc_tau_u"] == 0.0
    assert s["mci_tau_r"] == pytest.approx(0.5e5) and s["mvc_tau_r"] == pytest.approx(1.0e5 / 99)
    assert s["transmissions_tau_u"] == 1  # the change 1e6 -> 7e5 at t_settle, from the value held before
    assert s["transmissions_tau_r"] == 1 and m["transmissions_tau_u"] == 2
    # a value held across t_settle is no transmission of the settled part (a [42] run: 1600 of 1601)
    held = np.full((200, 2), 5.0e5)
    held[150:, 0] = 6.0e5
    m2 = M.usv_metrics(ship, lvs, held, (0, 0), 1.0, True, 0, t=t, t_settle=10.0)
    assert m2["transmissions_tau_u"] == 2 and m2["settled"]["transmissions_tau_u"] == 1
    assert m2["settled"]["transmissions_tau_r"] == 0
    # the settled block has the whole run's indexes (with raw, limits and surge given)
    m3 = M.usv_metrics(
        ship,
        lvs,
        cmd,
        (0, 0),
        1.0,
        True,
        0,
        t=t,
        t_settle=10.0,
        raw=cmd,
        limits=(1.0e6, 1.0e6),
        surge=np.linspace(-1.0, 4.0, 200),
    )
    assert m3["saturated_steps"] == {"tau_u": 100, "tau_r": 0} and m3["settled"]["saturated_steps"]["tau_u"] == 0
    assert m3["min_surge_mps"] == -1.0 and m3["settled"]["min_surge_mps"] > 1.4


def test_saturated_steps_counts_the_clipped_samples():
    raw = np.array([0.0, 5.0, -5.0, 4.999, 5.0])
    assert M.saturated_steps(raw, 5.0) == 3
