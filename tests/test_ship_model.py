"""Tests of the pure ship model of eq (1)-(3) and the shared fixed-step integrators."""

import math

import numpy as np
import pytest

from usvuav_sim.plant.integrators import integrate_zoh, rk4_step
from usvuav_sim.plant.ship_model import (
    PSI,
    R,
    Ship,
    ShipParams,
    U,
    V,
    X,
    Y,
    kinetic_energy,
    nonlinear_damping,
    ship_derivative,
    steady_surge_force,
)

P = ShipParams()
NO_DAMPING = ShipParams(d_u=(0.0, 0.0, 0.0), d_v=(0.0, 0.0, 0.0), d_r=(0.0, 0.0, 0.0))
MOVING = np.array([0.0, 0.0, 0.3, 6.0, 1.5, 0.08])  # surging, swaying and turning


def test_defaults_are_the_reference_ship():
    # reference sheet section 1: the d_k2, d_k3 ratios and the 6 m/s check value
    assert P.d_u == pytest.approx((2.150e4, 0.2 * 2.150e4, 0.1 * 2.150e4), rel=1e-12)
    assert P.d_r == pytest.approx((8.020e6, 0.2 * 8.020e6, 0.1 * 8.020e6), rel=1e-12)
    assert steady_surge_force(P, 6.0) == pytest.approx(7.482e5, rel=1e-12)
    cfg = {
        "m_u": 1.2e5,
        "m_v": 1.779e5,
        "m_r": 6.36e7,
        "d_u1": 2.15e4,
        "d_v1": 1.47e5,
        "d_r1": 8.02e6,
        **{f"d_{k}{n}_ratio": r for k in "uvr" for n, r in (("2", 0.2), ("3", 0.1))},
    }
    assert ShipParams.from_config(cfg) == P


def test_damping_is_odd_and_dissipative():
    for x in (-7.0, -0.3, 0.0, 0.2, 5.0):
        assert nonlinear_damping(P.d_u, -x) == -nonlinear_damping(P.d_u, x)
        assert x * nonlinear_damping(P.d_u, x) >= 0.0


def test_energy_non_increasing_without_thrust():
    ship = Ship(P, MOVING, internal_step_s=0.02)
    energies = [kinetic_energy(P, ship.x)]
    for _ in range(600):  # 60 s
        ship.step(0.0, 0.0, 0.1)
        energies.append(kinetic_energy(P, ship.x))
    e = np.array(energies)
    assert np.all(np.diff(e) <= 1e-12 * e[:-1])  # step by step
    assert e[-1] < 0.05 * e[0]  # and it really dissipates


def test_coupling_terms_do_no_work():
    # dE/dt = u m_u du + v m_v dv + r m_r dr: the Coriolis terms cancel exactly
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = np.concatenate([rng.normal(0, 100, 3), rng.normal(0, [5.0, 2.0, 0.1])])
        dx = ship_derivative(NO_DAMPING, x, 0.0, 0.0)
        power = P.m_u * x[U] * dx[U] + P.m_v * x[V] * dx[V] + P.m_r * x[R] * dx[R]
        scale = P.m_v * abs(x[U] * x[V] * x[R])
        assert abs(power) <= 1e-12 * scale
    # and RK4 over a short run conserves it to ~1e-9 relative
    ship = Ship(NO_DAMPING, MOVING, internal_step_s=0.01)
    e0 = kinetic_energy(NO_DAMPING, ship.x)
    drift = 0.0
    for _ in range(200):  # 20 s
        ship.step(0.0, 0.0, 0.1)
        drift = max(drift, abs(kinetic_energy(NO_DAMPING, ship.x) - e0) / e0)
    assert drift < 1e-9
    # the motion is not trivial: energy moved between the degrees of freedom
    assert abs(ship.x[V] - MOVING[V]) > 1.0


@pytest.mark.parametrize("u_target", [4.0, 6.0])
def test_steady_surge_speed_from_damping_balance(u_target):
    ship = Ship(P, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], internal_step_s=0.02)
    tau = steady_surge_force(P, u_target)
    for _ in range(600):  # 60 s, the linearised time constant is below 1 s
        ship.step(tau, 0.0, 0.1)
    assert abs(ship.x[U] - u_target) < 1e-3
    # a pure surge force keeps a straight track: no sway, no yaw
    assert ship.x[V] == 0.0 and ship.x[R] == 0.0 and ship.x[PSI] == 0.0 and ship.x[Y] == 0.0
    assert ship.x[X] > 0.9 * u_target * 50.0


def test_pure_yaw_moment_steady_rate():
    r_target = 0.02  # rad/s
    tau_r = nonlinear_damping(P.d_r, r_target)  # d_r balance: f_r(r) = tau_r
    ship = Ship(P, np.zeros(6), internal_step_s=0.02)
    for _ in range(1500):  # 150 s, about 19 yaw time constants m_r / d_r1
        ship.step(0.0, tau_r, 0.1)
    assert ship.x[R] == pytest.approx(r_target, rel=1e-6)
    assert ship.x[U] == 0.0 and ship.x[V] == 0.0  # turning on the spot: no coupling at u = v = 0
    assert ship.x[PSI] == pytest.approx(r_target * 150.0, rel=0.1)


def _zoh_run(h, n=200, period=0.1):
    x = MOVING.copy()
    for k in range(n):
        tu, tr = 5e5 * math.sin(0.05 * k), 3e7 * math.cos(0.07 * k)
        x = integrate_zoh(lambda s: ship_derivative(P, s, tu, tr), x, period, h)
    return x


def test_zoh_internal_step_converges_like_rk4():
    x_coarse, x_half = _zoh_run(0.1), _zoh_run(0.05)
    x_a, x_b = _zoh_run(0.01), _zoh_run(0.005)
    # RK4 error ~ C h^4: estimate C from the coarse pair, scale to h = 0.01
    predicted = np.linalg.norm(x_coarse - x_half) * (0.01 / 0.1) ** 4
    diff = np.linalg.norm(x_a - x_b)
    assert diff <= 10.0 * predicted + 1e-12 * np.linalg.norm(x_b)
    assert diff < 1e-7
    assert np.linalg.norm(x_coarse - x_half) > 1e-6  # the coarse pair really differs


def test_integrate_zoh_splits_the_period_evenly():
    calls = []

    def f(x):
        calls.append(1)
        return np.ones(1)

    # period 0.1 with h_max 0.03 -> 4 equal steps of 0.025 (4 evaluations each)
    x = integrate_zoh(f, np.zeros(1), 0.1, 0.03)
    assert len(calls) == 16 and x[0] == pytest.approx(0.1, abs=1e-15)
    calls.clear()
    integrate_zoh(f, np.zeros(1), 0.1, 0.02)  # divides exactly: 5 steps, not 6
    assert len(calls) == 20


def test_rk4_exact_for_cubic_time():
    # x' = [1, 2 t, 3 t^2, 4 t^3] with x[0] = t: RK4 (Simpson) integrates cubics exactly
    def f(x):
        t = x[0]
        return np.array([1.0, 2 * t, 3 * t * t, 4 * t**3, 5 * t**4])

    x = np.zeros(5)
    for _ in range(10):
        x = rk4_step(f, x, 0.1)
    assert x[:4] == pytest.approx([1.0, 1.0, 1.0, 1.0], abs=1e-14)
    assert abs(x[4] - 1.0) > 1e-7  # a quartic integrand is not exact: the check can fail


def test_float_rk4_of_the_plant_equals_the_reference_integrator():
    """Ship.step (RK4 written out on floats, for speed) is integrate_zoh of ship_derivative,
    bit for bit, with and without loads."""
    rng = np.random.default_rng(5)
    for _ in range(100):
        x0 = rng.normal(0.0, [100.0, 100.0, 2.0, 4.0, 0.5, 0.05])
        tu, tr = rng.normal(0.0, 5e5), rng.normal(0.0, 3e7)
        d = rng.normal(0.0, [1e4, 1e4, 1e6]) if rng.random() < 0.5 else None
        ship = Ship(P, x0, internal_step_s=0.03)
        ship.step(tu, tr, 0.1, d)
        ref = integrate_zoh(lambda s: ship_derivative(P, s, tu, tr, d), x0, 0.1, 0.03)
        np.testing.assert_array_equal(ship.x, ref)
