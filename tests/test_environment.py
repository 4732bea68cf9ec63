"""Tests of the pure environment module: spectra, sampled series, loads, seeding."""

import numpy as np
import pytest

from usvuav_sim.plant.environment import (
    WaveField,
    WaveLoadParams,
    WindField,
    WindLoadParams,
    jonswap_spectrum,
    norsok_mean_profile,
    norsok_wind_spectrum,
    ship_wind_loads,
)

HS, W0 = 1.0, 1.4  # sea state 3 defaults (reference sheet section 4)
U10, WIND_FROM = 4.75, np.deg2rad(20.0)  # paper, Section 5
THRUST, YAW_MOMENT = 3e5, 3e6  # cruising thrust [N], yaw moment scale [N m]


def rng(seed=0):
    return np.random.default_rng(seed)


def sample(fn, ts, chunks=8):
    """Evaluate a vectorised-in-t series in chunks (bounded memory)."""
    return np.concatenate([fn(c) for c in np.array_split(ts, chunks)])


# --- spectra -----------------------------------------------------------------


@pytest.mark.parametrize("w0", [0.8, 1.4, 2.0])
def test_jonswap_peaks_at_w0(w0):
    dw = 1e-3
    w = np.arange(0.2, 5.0, dw)
    s = jonswap_spectrum(w, HS, w0)
    assert abs(w[np.argmax(s)] - w0) <= dw


def test_jonswap_is_the_mss_form():
    # one point by hand: at w = w0 the peak factor is gamma
    g, gam = 9.81, 3.3
    alpha = 0.2 * HS**2 * W0**4 / g**2
    expected = (1 - 0.287 * np.log(gam)) * alpha * g**2 * W0**-5 * np.exp(-1.25) * gam
    assert jonswap_spectrum(np.array([W0]), HS, W0)[0] == pytest.approx(expected, rel=1e-12)
    assert jonswap_spectrum(np.array([0.0, -1.0]), HS, W0).tolist() == [0.0, 0.0]
    # the MSS coefficient 0.2 gives 4 sqrt(m0) = 0.80 Hs, and m0 scales with Hs^2
    w = np.geomspace(0.2 * W0, 30 * W0, 50001)
    m0 = np.trapezoid(jonswap_spectrum(w, HS, W0), w)
    assert 4 * np.sqrt(m0) == pytest.approx(0.80 * HS, rel=0.01)
    m0_2 = np.trapezoid(jonswap_spectrum(w, 2 * HS, W0), w)
    assert m0_2 == pytest.approx(4 * m0, rel=1e-9)


def test_wavefield_spectrum_normalised_to_hs():
    wf = WaveField(HS, W0, rng=rng())
    w = np.geomspace(0.2 * W0, 30 * W0, 50001)
    assert 4 * np.sqrt(np.trapezoid(wf.spectrum(w), w)) == pytest.approx(HS, rel=0.005)
    raw = WaveField(HS, W0, rng=rng(), normalise_hs=False)
    assert raw.scale == 1.0
    assert wf.scale == pytest.approx(1.56, rel=0.01)


def test_norsok_spectrum_values():
    # f = 0: S = 320 (U10/10)^2 (z/10)^0.45 ; decreasing in f
    assert norsok_wind_spectrum(np.array([0.0]), 10.0, 10.0)[0] == pytest.approx(320.0)
    f = np.geomspace(1e-4, 10, 200)
    s = norsok_wind_spectrum(f, U10, 10.0)
    assert np.all(np.diff(s) < 0)
    assert norsok_mean_profile(U10, 10.0) == pytest.approx(U10)
    assert norsok_mean_profile(U10, 50.0) > U10 > norsok_mean_profile(U10, 2.0)


# --- sampled series ------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
def test_wave_elevation_variance_matches_spectrum(seed):
    wf = WaveField(HS, W0, n_components=300, rng=rng(seed))
    ts = np.arange(0.0, 3 * 3600.0, 0.5)
    zeta = sample(wf.elevation, ts)
    w = np.linspace(wf.w_min, wf.w_max, 20001)
    m0 = np.trapezoid(wf.spectrum(w), w)
    assert zeta.var() == pytest.approx(m0, rel=0.05)
    assert 4 * np.sqrt(zeta.var()) == pytest.approx(HS, rel=0.05)
    assert abs(zeta.mean()) < 0.01 * HS


def test_wind_gust_statistics():
    wind = WindField(U10, WIND_FROM, rng=rng(3))
    ts = np.arange(0.0, 3 * 3600.0, 0.5)
    sp = sample(lambda t: wind.speed(t, 10.0), ts)
    f = np.geomspace(wind.f_min, wind.f_max, 50001)
    std = np.sqrt(np.trapezoid(norsok_wind_spectrum(f, U10, 10.0), f))
    assert sp.mean() == pytest.approx(U10, abs=0.02)
    assert sp.std() == pytest.approx(std, rel=0.10)
    assert 0.2 < std < 0.5  # a few percent turbulence at 4.75 m/s


def test_gusts_follow_height():
    wind = WindField(U10, WIND_FROM, rng=rng(4))
    a10, a50 = wind.amplitudes(10.0), wind.amplitudes(50.0)
    assert not np.allclose(a10, a50)
    assert wind.amplitudes(10.0) is a10  # cached
    for z in np.linspace(1.0, 100.0, 20):  # cache stays small
        wind.amplitudes(z)
    assert len(wind._amp_cache) <= WindField._CACHE_SIZE


# --- seeding -----------------------------------------------------------------


def series(seed):
    ts = np.arange(0.0, 600.0, 0.5)
    wf = WaveField(HS, W0, heading_rad=2.0, rng=rng(seed))
    wind = WindField(U10, WIND_FROM, rng=rng(seed))
    loads = np.array([wf.ship_loads(t, 3.0 * t, 1.0, 0.3, 3.0) for t in ts[:50]])
    return wf.elevation(ts), wind.speed(ts, 10.0), loads


def test_same_seed_same_series_different_seed_different():
    a, b, c = series(7), series(7), series(8)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    for x, z in zip(a, c):
        assert not np.allclose(x, z)


def test_no_global_random_state():
    np.random.seed(123)
    expected = np.random.random()
    np.random.seed(123)
    series(1)
    assert np.random.random() == expected


def test_rng_is_required():
    with pytest.raises(TypeError):
        WaveField(HS, W0)
    with pytest.raises(TypeError):
        WindField(U10, WIND_FROM, rng=42)


# --- wave loads --------------------------------------------------------------


def rms_loads(wf, psi, duration=3600.0, dt=0.5):
    loads = np.array([wf.ship_loads(t, 0.0, 0.0, psi, 0.0) for t in np.arange(0.0, duration, dt)])
    return np.sqrt(np.mean(loads**2, axis=0)), loads.mean(axis=0)


def test_wave_loads_default_rms_sea_state_3():
    head = WaveField(HS, W0, heading_rad=np.pi, rng=rng(5))  # psi = 0: beta = pi
    rms, mean = rms_loads(head, 0.0)
    assert 0.02 * THRUST <= rms[0] <= 0.05 * THRUST
    assert mean[0] < 0  # drift resists head seas
    assert abs(rms[1]) < 1e-6 and abs(rms[2]) < 1e-6  # no sway / yaw in head seas
    quart = WaveField(HS, W0, heading_rad=3 * np.pi / 4, rng=rng(5))
    rms, mean = rms_loads(quart, 0.0)
    assert 0.02 * YAW_MOMENT <= rms[2] <= 0.05 * YAW_MOMENT
    assert mean[1] > 0  # waves travelling toward +y body push to +y


def test_wave_loads_scale_with_hs():
    p = WaveLoadParams()
    lo = WaveField(0.5, W0, heading_rad=np.pi, rng=rng(6), params=p)
    hi = WaveField(1.0, W0, heading_rad=np.pi, rng=rng(6), params=p)
    t = 123.4
    l_lo, l_hi = lo.ship_loads(t, 0, 0, 0), hi.ship_loads(t, 0, 0, 0)

    def first(f, ls):
        return ls[0] - p.C_X * 0.5 * p.rho_w * 9.81 * p.L * f.sum_a2 * np.cos(np.pi)

    assert first(hi, l_hi) == pytest.approx(2 * first(lo, l_lo), rel=1e-9)  # linear in a
    assert hi.sum_a2 == pytest.approx(4 * lo.sum_a2, rel=1e-9)  # drift ~ a^2


def test_encounter_frequency_from_motion():
    # one component, ship running into head seas at 6 m/s
    wf = WaveField(HS, W0, heading_rad=np.pi, n_components=1, w_min=0.9, w_max=0.91, rng=rng(9))
    u, dt = 6.0, 0.1
    ts = np.arange(0.0, 1200.0, dt)
    zeta = np.array([wf.elevation(t, u * t, 0.0) for t in ts])
    crossings = np.count_nonzero(np.diff(np.sign(zeta)) != 0)
    w_measured = np.pi * crossings / ts[-1]
    w_e = wf.encounter_frequency(0.0, u)[0]
    assert w_e == pytest.approx(wf.w[0] + wf.w[0] ** 2 * u / 9.81)
    assert w_measured == pytest.approx(w_e, rel=0.01)


# --- wind loads --------------------------------------------------------------


def test_head_wind_negative_surge_no_sway():
    wind = WindField(U10, 0.3, rng=rng(10))
    tau = wind.ship_loads(50.0, 0.3, 6.0, 0.0)  # heading into the wind
    assert tau[0] < 0
    assert abs(tau[1]) < 1e-9 * abs(tau[0]) + 1e-9
    assert abs(tau[2]) < 1e-9 * abs(tau[0]) + 1e-9


def test_beam_wind_sway_sign():
    # wind from -y (south) blows toward +y; ship heading east: pushed to port (+y body)
    wind = WindField(U10, -np.pi / 2, rng=rng(11))
    assert wind.ship_loads(10.0, 0.0, 0.0, 0.0)[1] > 0
    # same wind, ship heading west: +y earth is -y body
    assert wind.ship_loads(10.0, np.pi, 0.0, 0.0)[1] < 0
    # direct form: air moving toward +y body, g = +pi/2
    tau = ship_wind_loads(0.0, -5.0)
    assert tau[1] == pytest.approx(0.5 * 1.224 * 25 * 0.7 * WindLoadParams().A_L)
    assert abs(tau[0]) < 1e-9 * tau[1]


def test_wind_loads_scale_with_vr_squared():
    for u_rw, v_rw in [(5.0, 0.0), (3.0, -2.0), (-1.0, 4.0)]:
        np.testing.assert_allclose(ship_wind_loads(2 * u_rw, 2 * v_rw), 4 * ship_wind_loads(u_rw, v_rw), rtol=1e-12)
    # through the field: steady head wind, ship at rest then at U10 -> V_r doubles
    steady = WindField(U10, 0.0, n_components=0, rng=rng(12))
    still = steady.ship_loads(0.0, 0.0, 0.0, 0.0)
    moving = steady.ship_loads(0.0, 0.0, U10, 0.0)
    assert moving[0] == pytest.approx(4 * still[0])
    p = WindLoadParams()
    assert still[0] == pytest.approx(-0.5 * p.c_x * p.rho_a * U10**2 * p.A_F)


def test_wind_velocity_direction_and_uav_drag():
    steady = WindField(U10, WIND_FROM, n_components=0, rng=rng(13))
    v = steady.velocity(0.0, 10.0)
    np.testing.assert_allclose(v, -U10 * np.array([np.cos(WIND_FROM), np.sin(WIND_FROM)]))
    k = np.array([0.01, 0.01, 0.01])
    f = steady.uav_force(0.0, 10.0, np.zeros(3), k)
    np.testing.assert_allclose(f, k * np.array([v[0], v[1], 0.0]))
    # a UAV moving with the air feels no drag
    np.testing.assert_allclose(steady.uav_force(0.0, 10.0, [v[0], v[1], 0.0], 0.01), 0.0, atol=1e-15)
    # higher altitude: stronger mean wind (log profile), gusts at that height
    gusty = WindField(U10, WIND_FROM, rng=rng(13))
    assert gusty.speed(5.0, 30.0) - gusty.gust(5.0, 30.0) == pytest.approx(norsok_mean_profile(U10, 30.0))
