"""Tests of the ship's adaptive fuzzy DSC controller (Section 4, eq 16-42) and its parts."""

import math
from dataclasses import replace

import numpy as np
import pytest

from usvuav_control.laws.fuzzy_dsc import AdaptiveFuzzyLoop, DscFilter, GaussianFLS, leaky_update
from usvuav_control.laws.ship_fuzzy_dsc import FuzzyDscShipController, FuzzyDscShipParams
from usvuav_guidance.lvs import LogicVirtualShip, WaypointPath
from usvuav_msgs_py.params import load_config
from usvuav_sim.plant.ship_model import Ship, ShipParams, steady_surge_force

DT, U_D = 0.1, 4.0
ANGLE = math.radians(30.0)
DIR = np.array([math.cos(ANGLE), math.sin(ANGLE)])
NORMAL = np.array([-DIR[1], DIR[0]])


@pytest.fixture(scope="module")
def params():
    return FuzzyDscShipParams.from_config(load_config()["usv_controller"])


def closed_loop(p, steps=3000, behind=10.0, lateral=3.0, dpsi_deg=10.0, controller=None):
    """Nominal ship (RK4, ZOH at DT) behind a straight-line LVS at U_D."""
    c = controller or FuzzyDscShipController(p)
    lvs = LogicVirtualShip(WaypointPath([0.0, 5000 * DIR[0]], [0.0, 5000 * DIR[1]]), U_D, 100.0)
    pos = -behind * DIR + lateral * NORMAL
    ship = Ship(ShipParams(), [pos[0], pos[1], ANGLE + math.radians(dpsi_deg), 0.0, 0.0, 0.0], 0.02)
    ref = lvs.state()
    log = np.empty((steps, 4))
    for k in range(steps):
        tau_u, tau_r = c.compute(ship.x, ref, DT)
        log[k] = (c.errors.z_se, c.errors.psi_se, tau_u, tau_r)
        ship.step(tau_u, tau_r, DT)
        ref = lvs.step(DT)
    return c, ship, log


@pytest.fixture(scope="module")
def nominal(params):
    return closed_loop(params)


def test_error_shrinks_on_the_nominal_model(params, nominal):
    """On the nominal ship, calm water: the FLS term of eq (22) learns the drag, so the ship ends
    about delta behind the LVS at its speed, on the line, with the virtual speed beta_u physical
    (within 0.1 m/s of u, where the loop without adaptation needs 2.4 m/s more: below)."""
    c, ship, log = nominal
    z, psi = log[:, 0], log[:, 1]
    assert np.all(np.isfinite(log)) and np.all(np.isfinite(ship.x))
    assert abs(psi[0]) > math.radians(20.0)  # it did start with a large heading error
    # what is left is the sigma-leakage's: at W_l = -w_rate phi_l e / w_leak the surge error is
    # e = -w_leak W^T phi / (w_rate ||phi||^2), and eq (18) puts the ship -e / k_ue beyond delta
    g, phi = params.surge, c.fls_u.basis(ship.x[3])
    e_ss = -g.w_leak * c.surge.estimates()["fls"] / (g.w_rate * float(phi @ phi))
    assert np.max(np.abs(z[-100:] - (params.delta - e_ss / params.k_ue))) < 0.01
    assert abs(e_ss / params.k_ue) < 0.5  # a small residual, against ~8 m without the FLS term (below)
    assert abs(c.filter_u.beta - ship.x[3]) < 0.1
    assert abs(psi[-1]) < 1e-3 * abs(psi[0])
    # the ship ends on the line at the LVS speed
    assert abs(ship.x[:2] @ NORMAL) < 0.01
    assert ship.x[3] == pytest.approx(U_D, abs=1e-3)
    assert abs(math.remainder(ship.x[2] - ANGLE, 2 * math.pi)) < math.radians(0.1)


def test_without_adaptation_the_drag_shows_as_lag(params):
    """adaptation off: tau_u = Gamma(0) chi alone, so holding u_d against f_u(u_d) needs a speed error
    u_ue = -f_u / (Gamma(0) k_u) (lambda held at 0): z_se ends delta - u_ue / k_ue behind, the bound
    the FLS term removes."""
    off = replace(params, surge=replace(params.surge, adaptive=False), yaw=replace(params.yaw, adaptive=False))
    c, ship, log = closed_loop(off, steps=3000)
    u_ue = -steady_surge_force(ShipParams(), U_D) / (off.surge.gamma0 * off.surge.k)
    z_pred = off.delta - u_ue / off.k_ue
    assert u_ue < -2.0  # the lag is large: Gamma(0) k_u = m_u a_u is the wanted 1 1/s loop, not the drag
    assert np.max(np.abs(log[-100:, 0] - z_pred)) < 0.05 * abs(u_ue / off.k_ue)
    assert (c.surge.lambda_hat, c.surge.gamma_hat, c.surge.weights) == (0.0, off.surge.gamma0, [0.0] * 5)


def test_tau_limits_are_respected(params):
    """Limits below what this start (3 m off the line, 10 deg off its heading) asks: the inputs stay
    within them, the controller counts the clipped samples, its estimates are held meanwhile, and it
    ends as without limits (no wind-up). (With tau_r_max = 1e6 N m it does not: the yaw loop falls
    into a saturated limit cycle; docs/equations.md, "Actuator limits".)"""
    p = replace(params, tau_u_max=4.0e5, tau_r_max=1.5e6)
    c, ship, log = closed_loop(p, steps=4000)
    tau_u, tau_r = log[:, 2], log[:, 3]
    assert np.max(np.abs(tau_u)) <= p.tau_u_max and np.max(np.abs(tau_r)) <= p.tau_r_max
    # the limits were active (the unlimited run asks for more), so the check can fail
    assert np.count_nonzero(np.abs(tau_u) == p.tau_u_max) > 5
    assert np.count_nonzero(np.abs(tau_r) == p.tau_r_max) > 5
    assert c.saturated == {
        "tau_u": int(np.count_nonzero(np.abs(tau_u) == p.tau_u_max)),
        "tau_r": int(np.count_nonzero(np.abs(tau_r) == p.tau_r_max)),
    }
    assert c.surge.samples == 4000 and np.all(np.isfinite(log))
    # once the limits stop binding the ship settles as without them: delta behind at the LVS speed
    assert not np.any(np.abs(tau_r[-500:]) == p.tau_r_max) and ship.x[3] == pytest.approx(U_D, abs=1e-2)
    assert abs(log[-1, 0] - p.delta) < 0.5
    assert c.saturated["tau_u"] > 5 and c.saturated["tau_r"] > 5


def test_reset_restores_initial_estimates(params, nominal):
    c, _, log = nominal
    assert c.surge.gamma_hat != params.surge.gamma0 or c.surge.lambda_hat != params.surge.lambda0
    c2, _, log2 = closed_loop(params, steps=200)
    c2.reset()
    assert (c2.surge.lambda_hat, c2.surge.gamma_hat) == (params.surge.lambda0, params.surge.gamma0)
    assert (c2.yaw.lambda_hat, c2.yaw.gamma_hat) == (params.yaw.lambda0, params.yaw.gamma0)
    assert c2.filter_u.beta is None and c2.filter_r.beta is None and c2.errors is None
    # after reset the controller repeats a fresh run exactly
    _, _, again = closed_loop(params, steps=200, controller=c2)
    np.testing.assert_array_equal(again, log[:200])


# --- the parts ---------------------------------------------------------------------


def test_dsc_filter_starts_at_alpha_and_responds_exponentially():
    f = DscFilter(eps=0.2)
    assert f.derivative(1.5) == 0.0 and f.beta == 1.5  # beta(0) = alpha(0)
    f.advance(1.5, 0.1)
    assert f.beta == 1.5
    alpha, t = 4.0, 0.0
    for _ in range(30):
        assert f.derivative(alpha) == pytest.approx((alpha - f.beta) / 0.2, rel=1e-15)
        f.advance(alpha, 0.1)
        t += 0.1
        assert f.beta == pytest.approx(alpha + (1.5 - alpha) * math.exp(-t / 0.2), rel=1e-13)
    f.reset()
    assert f.beta is None
    with pytest.raises(ValueError):
        DscFilter(0.0)


@pytest.mark.parametrize("k_rate,k_leak,forcing", [(1.0, 2.0, 3.0), (0.1, 0.5, -0.7), (2.0, 0.0, 1.5)])
def test_leaky_update_is_the_exact_solution(k_rate, k_leak, forcing):
    x, x0, dt = 0.3, 1.0, 0.1
    exact = leaky_update(x, x0, forcing, k_rate, k_leak, dt)
    n = 20000
    h, y = dt / n, x
    for _ in range(n):  # fine explicit Euler of x_dot = (F - k_leak (x - x0)) / k_rate
        y += h * (forcing - k_leak * (y - x0)) / k_rate
    assert abs(exact - x) > 1e-2  # it moved
    assert abs(exact - y) < 1e-4 * abs(exact - x)  # Euler's O(h) error is ~1e-5 of the move


def test_leaky_update_stiff_case_goes_to_equilibrium():
    # eq (58): k_Gamma^zeta / k_Gamma_zeta = 1e4 1/s; explicit Euler at dt = 0.1 would diverge
    x = leaky_update(500.0, 150.0, 2.0e4, 0.1, 1.0e3, 0.1)
    assert x == pytest.approx(150.0 + 2.0e4 / 1.0e3, rel=1e-12)


def test_gaussian_fls_basis():
    centres = [-8.0, -4.0, 0.0, 4.0, 8.0]
    fls = GaussianFLS(centres, 2.0)
    m = len(centres)
    for x in np.linspace(-30.0, 30.0, 601):
        phi = fls.basis(x)
        assert phi.sum() == pytest.approx(1.0, abs=1e-12) and np.all(phi >= 0)
        assert 1 / math.sqrt(m) - 1e-12 <= fls.norm(x) <= 1.0 + 1e-12
    for i, c in enumerate(centres):
        assert int(np.argmax(fls.basis(c))) == i  # each rule dominates at its centre
    xs = np.linspace(-3.0, 3.0, 601)
    mid = [fls.basis(x)[2] for x in xs]
    assert xs[int(np.argmax(mid))] == pytest.approx(0.0, abs=0.011)  # the central rule peaks at 0
    far = fls.basis(1e6)  # outside every receptive field: the nearest rule, not 0/0
    assert far.tolist() == [0.0, 0.0, 0.0, 0.0, 1.0]
    with pytest.raises(ValueError):
        GaussianFLS([1.0], 1.0)
    with pytest.raises(ValueError):
        GaussianFLS([0.0, 1.0], 0.0)


def test_adaptive_loop_laws(params):
    loop = AdaptiveFuzzyLoop(params.surge)
    g = params.surge
    tau = loop.compute(e=-2.0, beta_dot=0.5, damping=1.5)
    kappa = 1.5**2 / (2 * g.a**2)
    chi = -g.k * -2.0 + 0.5 - g.lambda0 * kappa * -2.0  # eq (27)
    assert tau == pytest.approx(g.gamma0 * chi, rel=1e-12)  # eq (26) (no FLS basis given: no W term)
    loop.adapt(DT)
    # eq (28), lambda forcing kappa e^2 >= 0 and Gamma forcing -chi e: both grow here
    assert loop.lambda_hat > g.lambda0 and loop.gamma_hat > g.gamma0
    assert loop.lambda_hat <= g.lambda_max and g.gamma_min <= loop.gamma_hat <= g.gamma_max
    loop.reset()
    assert (loop.lambda_hat, loop.gamma_hat) == (g.lambda0, g.gamma0)


def test_fls_weights_learn_a_constant_drag(params):
    """W of eq (22) with the gradient law: e < 0 (too slow) on a rule raises that rule's weight, and
    W^T phi enters chi; held while saturated; at the bound w_max the projection counts."""
    g = replace(params.surge, w_max=5.0)
    loop = AdaptiveFuzzyLoop(g)
    phi = (0.0, 0.0, 0.2, 0.8, 0.0)
    loop.compute(e=-0.5, beta_dot=0.0, damping=1.0, phi=phi)
    loop.adapt(DT)
    w = loop.weights
    assert w[3] > w[2] > 0.0 and w[0] == w[1] == w[4] == 0.0
    assert w[3] == pytest.approx(g.w_rate * 0.8 * 0.5 * DT, rel=0.01)  # W_l' = -w_rate phi_l e
    chi = loop.compute(e=0.0, beta_dot=0.0, damping=1.0, phi=phi) / loop.gamma_hat
    assert chi == pytest.approx(0.2 * w[2] + 0.8 * w[3], rel=1e-12)
    before = list(loop.weights)
    loop.compute(e=-0.5, beta_dot=0.0, damping=1.0, phi=phi)
    loop.adapt(DT, saturated=True)
    assert loop.weights == before and loop.samples == 2
    for _ in range(200):
        loop.compute(e=-0.5, beta_dot=0.0, damping=1.0, phi=phi)
        loop.adapt(DT)
    assert max(abs(v) for v in loop.weights) == 5.0 and loop.at_bound["fls"] > 0
    assert loop.at_bound["lambda"] == 0 and loop.estimates()["fls"] == pytest.approx(0.2 * 5.0 + 0.8 * 5.0)


@pytest.mark.parametrize("law", ["adaptive_fuzzy_dsc", "los_pid"])
def test_a_held_channel_keeps_its_estimates_and_the_other_adapts(law):
    """hold_adaptation (the ship on its safe command, docs/equations.md "Commands that grow old"):
    the held channel's estimates (the fuzzy law's hat-lambda, hat-Gamma, W; the PID's integral)
    stay where they are, sample after sample, while the other channel's keep moving."""
    from usvuav_control.factories import ship_controller

    cfg = load_config(overrides={"usv_controller": {"law": law}})["usv_controller"]
    c = ship_controller(cfg)
    lvs = LogicVirtualShip(WaypointPath([0.0, 5000 * DIR[0]], [0.0, 5000 * DIR[1]]), U_D, 100.0)
    ship = Ship(ShipParams(), [-10 * DIR[0], -10 * DIR[1], ANGLE + 0.2, 0.0, 0.0, 0.0], 0.02)
    ref = lvs.state()
    for _ in range(50):  # under way, the estimates moving
        ship.step(*c.compute(ship.x, ref, DT), DT)
        ref = lvs.step(DT)
    weights = list(getattr(getattr(c, "surge", None), "weights", None) or [])
    before = c.diagnostics()
    c.hold_adaptation({"tau_u": True, "tau_r": False})
    for _ in range(100):
        ship.step(*c.compute(ship.x, ref, DT), DT)
        ref = lvs.step(DT)
    after = c.diagnostics()
    # (the FLS term W^T phi(u) moves with u whatever W does: its weights are compared instead)
    states = [k for k in before if isinstance(before[k], float) and not k.endswith(("at_bound", ".fls"))]
    surge = [k for k in states if k.startswith("tau_u.")]
    yaw = [k for k in states if k.startswith("tau_r.")]
    assert surge and yaw, before
    assert all(after[k] == before[k] for k in surge), {k: (before[k], after[k]) for k in surge}
    assert list(getattr(getattr(c, "surge", None), "weights", None) or []) == weights
    assert any(after[k] != before[k] for k in yaw)
    c.hold_adaptation({"tau_u": False, "tau_r": False})  # released: it adapts again
    for _ in range(20):
        ship.step(*c.compute(ship.x, ref, DT), DT)
        ref = lvs.step(DT)
    assert any(c.diagnostics()[k] != after[k] for k in surge)
