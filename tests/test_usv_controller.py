"""Tests of the ship's adaptive fuzzy DSC controller (Section 4, eq 16-42) and its parts."""
import math
from dataclasses import replace

import numpy as np
import pytest

from usvuav_control.fuzzy_dsc import AdaptiveFuzzyLoop, DscFilter, GaussianFLS, leaky_update
from usvuav_control.usv_controller import UsvController, UsvControllerParams
from usvuav_guidance.lvs import LogicVirtualShip, WaypointPath
from usvuav_msgs_py.params import load_config
from usvuav_sim.ship_model import Ship, ShipParams, steady_surge_force

DT, U_D = 0.1, 4.0
ANGLE = math.radians(30.0)
DIR = np.array([math.cos(ANGLE), math.sin(ANGLE)])
NORMAL = np.array([-DIR[1], DIR[0]])


@pytest.fixture(scope="module")
def params():
    return UsvControllerParams.from_config(load_config()["usv_controller"])


def closed_loop(p, steps=3000, behind=10.0, lateral=3.0, dpsi_deg=10.0, controller=None):
    """Nominal ship (RK4, ZOH at DT) behind a straight-line LVS at U_D."""
    c = controller or UsvController(p)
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


def predicted_steady_z(p, c, ship):
    """Steady z_se on a straight line at u_d: the surge loop has no integral action, so
    tau_u = f_u(u_d) needs u_ue = -f_u / (Gamma (k_u + lambda kappa)), i.e. alpha_u above u_d
    by the same amount, which eq (18) turns into z_se = delta + that / k_ue."""
    gamma = 0.5 * (ship.x[4] ** 2 + ship.x[5] ** 2) + c.fls_u.norm(ship.x[3]) + 1.0  # eq (23)
    kappa = gamma ** 2 / (2 * p.surge.a ** 2)
    u_ue = -steady_surge_force(ShipParams(), U_D) / (c.surge.gamma_hat * (p.surge.k + c.surge.lambda_hat * kappa))
    return p.delta - u_ue / p.k_ue


def test_error_shrinks_on_the_nominal_model(params, nominal):
    c, ship, log = nominal
    z, psi = log[:, 0], log[:, 1]
    assert np.all(np.isfinite(log)) and np.all(np.isfinite(ship.x))
    z_ss = predicted_steady_z(params, c, ship)
    assert params.delta < z_ss < params.delta + 3.0  # a bounded lag behind delta
    t120, t60 = int(120 / DT), int(60 / DT)
    assert np.max(np.abs(z[t120:] - z_ss)) < 3.0
    assert np.max(np.abs(z[-100:] - z_ss)) < 1e-3  # and the tail is the predicted value
    assert np.max(np.abs(psi[t60:])) < math.radians(1.0)
    assert abs(psi[0]) > math.radians(20.0)  # it did start with a large heading error
    assert abs(z[-1] - params.delta) < abs(z[0] - params.delta)
    assert abs(psi[-1]) < 1e-3 * abs(psi[0])
    # the ship ends on the line at the LVS speed
    assert abs(ship.x[:2] @ NORMAL) < 0.01
    assert ship.x[3] == pytest.approx(U_D, abs=1e-3)
    assert abs(math.remainder(ship.x[2] - ANGLE, 2 * math.pi)) < math.radians(0.1)


def test_tau_limits_are_respected(params):
    p = replace(params, tau_u_max=4.0e5, tau_r_max=1.0e7)
    _, ship, log = closed_loop(p, steps=1500)
    tau_u, tau_r = log[:, 2], log[:, 3]
    assert np.max(np.abs(tau_u)) <= p.tau_u_max and np.max(np.abs(tau_r)) <= p.tau_r_max
    # the limits were active (the unlimited run asks for more), so the check can fail
    assert np.count_nonzero(np.abs(tau_u) == p.tau_u_max) > 5
    assert np.count_nonzero(np.abs(tau_r) == p.tau_r_max) > 5
    assert np.all(np.isfinite(log)) and ship.x[3] == pytest.approx(U_D, abs=1e-2)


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
    kappa = 1.5 ** 2 / (2 * g.a ** 2)
    chi = -g.k * -2.0 + 0.5 - g.lambda0 * kappa * -2.0  # eq (27)
    assert tau == pytest.approx(g.gamma0 * chi, rel=1e-12)  # eq (26)
    loop.adapt(DT)
    # eq (28), lambda forcing kappa e^2 >= 0 and Gamma forcing -chi e: both grow here
    assert loop.lambda_hat > g.lambda0 and loop.gamma_hat > g.gamma0
    assert loop.lambda_hat <= g.lambda_max and g.gamma_min <= loop.gamma_hat <= g.gamma_max
    loop.reset()
    assert (loop.lambda_hat, loop.gamma_hat) == (g.lambda0, g.gamma0)
