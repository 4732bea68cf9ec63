"""Quadrotor of eq (1)-(3) and the attitude references of eq (29)."""

import numpy as np
import pytest

from usvuav_control.laws.attitude import attitude_references
from usvuav_sim.plant.quadrotor_model import (
    ATT,
    PHI,
    POS,
    PSI,
    RATE,
    THETA,
    VEL,
    VZ,
    P,
    Q,
    Quadrotor,
    QuadrotorParams,
    R,
    Z,
    hover_thrust,
    quadrotor_derivative,
    rotational_kinetic_energy,
    thrust_direction,
    tilt_angle,
)

NO_DRAG = dict(k_dx=0.0, k_dy=0.0, k_dz=0.0, k_ax=0.0, k_ay=0.0, k_az=0.0)


def test_from_config_round_trip():
    p = QuadrotorParams()
    cfg = {
        k: getattr(p, k)
        for k in ("m", "g", "I_xx", "I_yy", "I_zz", "k_dx", "k_dy", "k_dz", "k_ax", "k_ay", "k_az", "d")
    }
    assert QuadrotorParams.from_config(cfg) == p
    assert QuadrotorParams.from_config({**cfg, "m": 3.0}).m == 3.0


def test_thrust_direction_is_unit_and_level_is_up():
    rng = np.random.default_rng(0)
    for phi, theta, psi in rng.uniform(-np.pi, np.pi, size=(20, 3)):
        assert np.linalg.norm(thrust_direction(phi, theta, psi)) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(thrust_direction(0.0, 0.0, 1.3), [0.0, 0.0, 1.0], atol=1e-15)


def test_hover_holds_still():
    p = QuadrotorParams()
    x0 = np.array([1.0, -2.0, 10.0, 0.0, 0.0, 0.7, 0, 0, 0, 0, 0, 0])
    uav = Quadrotor(p, x0, internal_step_s=0.01)
    for _ in range(100):  # 10 s
        uav.step(hover_thrust(p), 0.0, 0.0, 0.0, period_s=0.1)
    np.testing.assert_allclose(uav.x, x0, atol=1e-9)


def test_free_fall_without_drag():
    p = QuadrotorParams(**NO_DRAG)
    z0 = 100.0
    x0 = np.zeros(12)
    x0[Z] = z0
    uav = Quadrotor(p, x0, internal_step_s=0.01)
    t = 0.0
    for _ in range(30):
        uav.step(0.0, 0.0, 0.0, 0.0, period_s=0.1)
        t += 0.1
        assert uav.x[Z] == pytest.approx(z0 - 0.5 * p.g * t * t, abs=1e-6)
        assert uav.x[VZ] == pytest.approx(-p.g * t, abs=1e-6)
    np.testing.assert_allclose(uav.x[ATT], 0.0, atol=1e-15)


def test_terminal_velocity_with_drag():
    p = QuadrotorParams()
    v_inf = p.m * p.g / p.k_dz  # 1962 m/s, time constant m/k_dz = 200 s
    tau = p.m / p.k_dz
    uav = Quadrotor(p, np.zeros(12), internal_step_s=1.0)
    t = 0.0
    for _ in range(20):
        uav.step(0.0, 0.0, 0.0, 0.0, period_s=100.0)
        t += 100.0
        # first-order lag toward -v_inf
        assert uav.x[VZ] == pytest.approx(-v_inf * (1.0 - np.exp(-t / tau)), rel=1e-6)
    assert abs(uav.x[VZ] + v_inf) < 1e-4 * v_inf  # 10 time constants
    # and the drag balance is exact at -v_inf
    x = np.zeros(12)
    x[VZ] = -v_inf
    assert quadrotor_derivative(p, x, 0.0, 0.0, 0.0, 0.0)[VZ] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("axis", [P, Q, R])
def test_single_axis_spin_keeps_rate_without_drag(axis):
    p = QuadrotorParams(**NO_DRAG)
    x0 = np.zeros(12)
    x0[axis] = 0.8
    uav = Quadrotor(p, x0, internal_step_s=0.01)
    e0 = rotational_kinetic_energy(p, x0)
    for _ in range(50):
        uav.step(0.0, 0.0, 0.0, 0.0, period_s=0.1)
    np.testing.assert_allclose(uav.x[RATE], x0[RATE], atol=1e-9)
    assert abs(rotational_kinetic_energy(p, uav.x) - e0) < 1e-9
    assert uav.x[ATT][axis - P] == pytest.approx(0.8 * 5.0, abs=1e-9)


def test_multi_axis_spin_conserves_energy_without_drag():
    # the coupling terms of eq (3) do no work; with different inertias they do exchange rates
    p = QuadrotorParams(I_xx=1.0, I_yy=1.5, I_zz=2.5, ir_omega_r=0.3, **NO_DRAG)
    x0 = np.zeros(12)
    x0[RATE] = [0.5, -0.4, 0.3]
    uav = Quadrotor(p, x0, internal_step_s=0.005)
    e0 = rotational_kinetic_energy(p, x0)
    for _ in range(50):
        uav.step(0.0, 0.0, 0.0, 0.0, period_s=0.1)
    assert abs(uav.x[P] - x0[P]) > 1e-3  # something actually moved
    assert abs(rotational_kinetic_energy(p, uav.x) - e0) < 1e-9 * e0 + 1e-12


def test_rotational_drag_dissipates_monotonically():
    p = QuadrotorParams()
    x0 = np.zeros(12)
    x0[RATE] = [1.0, -2.0, 1.5]
    uav = Quadrotor(p, x0, internal_step_s=0.01)
    energies = [rotational_kinetic_energy(p, x0)]
    for _ in range(100):
        uav.step(0.0, 0.0, 0.0, 0.0, period_s=0.1)
        energies.append(rotational_kinetic_energy(p, uav.x))
    assert np.all(np.diff(energies) < 0.0)
    assert energies[-1] < 0.9 * energies[0]


def test_torque_labels_drive_their_own_axes():
    p = QuadrotorParams()
    x = np.zeros(12)
    for k, _axis in enumerate((P, Q, R)):
        tau = [0.0, 0.0, 0.0]
        tau[k] = 1.0
        dx = quadrotor_derivative(p, x, hover_thrust(p), *tau)
        expected = np.zeros(3)
        gain = (p.d / p.I_xx, p.d / p.I_yy, 1.0 / p.I_zz)[k]  # eq (2): d/I roll-pitch, 1/I_zz yaw
        expected[k] = gain
        np.testing.assert_allclose(dx[RATE], expected, atol=1e-15)


def test_disturbance_units():
    p = QuadrotorParams()
    x = np.zeros(12)
    d_w = np.array([1.0, -2.0, 0.5, 0.1, -0.2, 0.3])
    dx = quadrotor_derivative(p, x, hover_thrust(p), 0.0, 0.0, 0.0, d_w)
    np.testing.assert_allclose(dx[VEL], d_w[:3] / p.m, atol=1e-12)
    np.testing.assert_allclose(dx[RATE], d_w[3:] / [p.I_xx, p.I_yy, p.I_zz], atol=1e-15)


def _accel(p, F_f, phi, theta, psi):
    x = np.zeros(12)
    x[PHI], x[THETA], x[PSI] = phi, theta, psi
    return quadrotor_derivative(p, x, F_f, 0.0, 0.0, 0.0)[VEL]


def test_attitude_references_round_trip():
    p = QuadrotorParams()
    rng = np.random.default_rng(29)
    for _ in range(200):
        chi = np.array([rng.normal(0, 4.0), rng.normal(0, 4.0), rng.uniform(-5.0, 5.0)])
        psi = rng.uniform(-np.pi, np.pi)
        F_f, phi_d, theta_d = attitude_references(*chi, psi, p.g, p.m)
        assert F_f > 0.0
        np.testing.assert_allclose(_accel(p, F_f, phi_d, theta_d, psi), chi, atol=1e-9)


def test_hover_references():
    p = QuadrotorParams()
    for psi in (0.0, 1.0, -2.5):
        F_f, phi_d, theta_d = attitude_references(0.0, 0.0, 0.0, psi, p.g, p.m)
        assert F_f == pytest.approx(hover_thrust(p), abs=1e-12)
        assert phi_d == pytest.approx(0.0, abs=1e-15)
        assert theta_d == pytest.approx(0.0, abs=1e-15)


def test_sign_convention_plus_x_is_positive_pitch():
    # z up, ZYX: theta > 0 turns body x down, tilting the thrust toward +x
    p = QuadrotorParams()
    F_f, phi_d, theta_d = attitude_references(2.0, 0.0, 0.0, 0.0, p.g, p.m)
    assert theta_d > 0.0
    assert phi_d == pytest.approx(0.0, abs=1e-15)
    # +y needs negative roll at psi = 0
    _, phi_d, theta_d = attitude_references(0.0, 2.0, 0.0, 0.0, p.g, p.m)
    assert phi_d < 0.0 and theta_d == pytest.approx(0.0, abs=1e-15)
    # at psi = pi/2 the heading is +y, so +y is again positive pitch
    _, phi_d, theta_d = attitude_references(0.0, 2.0, 0.0, np.pi / 2, p.g, p.m)
    assert theta_d > 0.0 and phi_d == pytest.approx(0.0, abs=1e-12)


def test_tilt_clamp():
    p = QuadrotorParams()
    max_tilt = np.radians(20.0)
    chi = np.array([30.0, -40.0, 1.0])
    psi = 0.4
    F_f, phi_d, theta_d = attitude_references(*chi, psi, p.g, p.m, max_tilt=max_tilt)
    assert tilt_angle(phi_d, theta_d) == pytest.approx(max_tilt, abs=1e-12)
    a = _accel(p, F_f, phi_d, theta_d, psi)
    assert a[2] == pytest.approx(chi[2], abs=1e-9)  # altitude kept
    # horizontal direction kept, magnitude cut
    assert a[0] * chi[1] - a[1] * chi[0] == pytest.approx(0.0, abs=1e-9)
    assert np.dot(a[:2], chi[:2]) > 0.0
    assert np.linalg.norm(a[:2]) < np.linalg.norm(chi[:2])
    # below the limit nothing changes
    small = (0.5, 0.3, 0.2)
    assert attitude_references(*small, psi, p.g, p.m, max_tilt=max_tilt) == pytest.approx(
        attitude_references(*small, psi, p.g, p.m)
    )
    without = attitude_references(*chi, psi, p.g, p.m)
    assert tilt_angle(without[1], without[2]) > max_tilt


def test_lift_floor_keeps_thrust_positive():
    p = QuadrotorParams()
    for chi_z in (-p.g, -2.0 * p.g):
        F_f, phi_d, theta_d = attitude_references(1.0, 0.5, chi_z, 0.2, p.g, p.m, max_tilt=np.radians(30.0))
        assert F_f > 0.0 and np.isfinite(phi_d) and np.isfinite(theta_d)
        a = _accel(p, F_f, phi_d, theta_d, 0.2)
        assert a[2] == pytest.approx((0.1 - 1.0) * p.g, abs=1e-9)
        assert tilt_angle(phi_d, theta_d) <= np.radians(30.0) + 1e-12


def test_plant_step_matches_manual_zoh():
    p = QuadrotorParams()
    x0 = np.array([0, 0, 5, 0.1, -0.05, 0.3, 1, 0, 0, 0.2, 0.1, -0.1])
    x0_saved = x0.copy()
    a = Quadrotor(p, x0, internal_step_s=0.01)
    b = Quadrotor(p, x0, internal_step_s=0.001)
    u = (hover_thrust(p) * 1.1, 0.2, -0.1, 0.05)
    a.step(*u, period_s=0.5)
    b.step(*u, period_s=0.5)
    np.testing.assert_allclose(a.x, b.x, atol=1e-7)  # RK4 converged
    assert not np.allclose(a.x[POS], x0[POS])
    np.testing.assert_array_equal(x0, x0_saved)  # the plant copies its initial state


def test_float_rk4_of_the_plant_equals_the_reference_integrator():
    """Quadrotor.step (RK4 written out on floats) is integrate_zoh of quadrotor_derivative,
    bit for bit, with and without loads."""
    from usvuav_sim.plant.integrators import integrate_zoh
    from usvuav_sim.plant.quadrotor_model import quadrotor_derivative

    p = QuadrotorParams()
    rng = np.random.default_rng(6)
    for _ in range(100):
        x0 = rng.normal(0.0, [50, 50, 20, 0.3, 0.3, 2, 3, 3, 1, 0.5, 0.5, 0.5])
        u = (hover_thrust(p) * rng.uniform(0.5, 1.5), *rng.normal(0.0, 0.2, 3))
        d = rng.normal(0.0, [2, 2, 1, 0.1, 0.1, 0.1]) if rng.random() < 0.5 else None
        q = Quadrotor(p, x0, internal_step_s=0.01)
        q.step(*u, period_s=0.1, d_w=d)
        ref = integrate_zoh(lambda s: quadrotor_derivative(p, s, *u, d), x0, 0.1, 0.01)
        np.testing.assert_array_equal(q.x, ref)
