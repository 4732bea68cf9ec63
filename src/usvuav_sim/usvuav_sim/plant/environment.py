"""Marine environment of the paper's Section 5: JONSWAP waves and NORSOK wind.

Pure numpy (no ROS). Everything random is drawn once, at construction, from
the ``numpy.random.Generator`` passed in (one seeded generator per run, reference
sheet section 4): the same seed gives the same series, and nothing here touches
numpy's global random state. After construction a field is a deterministic
function of time (and position / height), so it can be sampled at any rate.

Speed: the sums over the spectral components (200 of them) stay vectorised; the
scalar part of each sample (angles, the load formulas) is float math (numpy's
per-call overhead dominates on scalars), and the samplers of every control step
(:meth:`WaveField.ship_loads`, :meth:`WindField.ship_loads`, :meth:`WindField.uav_force`)
work in buffers allocated once.

Frames and angles (the same as ``ship_model``): earth frame ``map`` with x east,
y north, z up; angles in radians from the x axis, counter-clockwise, like the
ship heading ``psi``. Body frame of the ship: x forward, y to port.

- Waves: ``heading_rad`` is the direction the waves travel TOWARD. The encounter
  angle ``beta = heading - psi`` is Fossen's: ``beta = pi`` head seas,
  ``beta = 0`` following seas, ``beta = pi/2`` waves from starboard.
- Wind: ``direction_rad`` is the direction the wind comes FROM (nautical
  meaning, math-frame angle); the air moves toward ``direction_rad + pi``.
  A wind sea aligned with the wind travels where the wind blows to:
  ``heading_rad = direction_rad + pi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

G = 9.81  # [m/s^2]
RHO_WATER = 1025.0  # sea water [kg/m^3]
RHO_AIR = 1.224  # air, reference sheet section 4 [kg/m^3]
NORSOK_N = 0.468  # exponent n of the NORSOK (Froya) wind spectrum


def _from_config(cls, cfg: dict):
    """Build a frozen params dataclass from a dict of its field names (unknown keys are errors)."""
    names = {f.name for f in fields(cls)}
    unknown = set(cfg) - names
    if unknown:
        raise KeyError(f"unknown {cls.__name__} keys: {sorted(unknown)}")
    return cls(**{k: float(v) for k, v in cfg.items()})


def _require_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            "rng must be a seeded numpy.random.Generator "
            "(e.g. numpy.random.default_rng(seed)); no global random state is used"
        )
    return rng


# ---------------------------------------------------------------------------
# spectra
# ---------------------------------------------------------------------------


def jonswap_spectrum(w, hs: float, w0: float, gamma: float = 3.3, g: float = G) -> np.ndarray:
    """JONSWAP wave spectrum in Fossen's MSS ``waveSpectrum`` form (type 7).

    ``alpha = 0.2 Hs^2 w0^4 / g^2``, ``sigma = 0.07`` for ``w <= w0`` else 0.09,
    ``S(w) = (1 - 0.287 ln gamma) alpha g^2 w^-5 exp(-1.25 (w0/w)^4)
    gamma^exp(-(w - w0)^2 / (2 sigma^2 w0^2))`` (reference sheet section 4).

    Parameters
    ----------
    w : array_like
        Wave frequencies [rad/s]; ``S = 0`` where ``w <= 0``.
    hs : float
        Significant wave height parameter [m].
    w0 : float
        Peak (modal) frequency [rad/s].
    gamma : float
        Peak enhancement factor [-].
    g : float
        Gravity [m/s^2].

    Returns
    -------
    S : ndarray, shape of ``w``
        Spectral density [m^2 s].

    Notes
    -----
    This is the MSS formula as written, and its coefficient 0.2 is not the
    Hs-normalised one: the zeroth moment is ``m0 = 0.040 Hs^2`` (gamma = 3.3),
    i.e. ``4 sqrt(m0) = 0.80 Hs``. The DNV / modified Pierson-Moskowitz
    normalisation uses 5/16 instead of 0.2 and gives ``4 sqrt(m0) = 1.00 Hs``.
    :class:`WaveField` rescales to the requested Hs by default
    (``normalise_hs=True``).
    """
    w = np.asarray(w, dtype=float)
    out = np.zeros_like(w)
    pos = w > 0.0
    wp = w[pos]
    alpha = 0.2 * hs**2 * w0**4 / g**2
    sigma = np.where(wp <= w0, 0.07, 0.09)
    peak = gamma ** np.exp(-((wp - w0) ** 2) / (2.0 * sigma**2 * w0**2))
    out[pos] = (1.0 - 0.287 * np.log(gamma)) * alpha * g**2 * wp**-5 * np.exp(-1.25 * (w0 / wp) ** 4) * peak
    return out


def norsok_wind_spectrum(f, u10: float, z: float) -> np.ndarray:
    """NORSOK (Froya) wind-gust spectrum, reference sheet section 4.

    ``S(f) = 320 (U10/10)^2 (z/10)^0.45 / (1 + x^n)^(5/(3n))``,
    ``x = 172 f (z/10)^(2/3) (U10/10)^(-0.75)``, ``n = 0.468``.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz]; ``S = 0`` where ``f < 0``.
    u10 : float
        One-hour mean wind speed at 10 m [m/s].
    z : float
        Height above the sea surface [m], > 0.

    Returns
    -------
    S : ndarray, shape of ``f``
        Gust spectral density [m^2/s^2 per Hz].
    """
    f = np.asarray(f, dtype=float)
    n = NORSOK_N
    x = 172.0 * np.maximum(f, 0.0) * (z / 10.0) ** (2.0 / 3.0) * (u10 / 10.0) ** -0.75
    s = 320.0 * (u10 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + x**n) ** (5.0 / (3.0 * n))
    return np.where(f >= 0.0, s, 0.0)


def norsok_mean_profile(u10: float, z: float) -> float:
    """One-hour mean wind speed at height ``z`` (NORSOK N-003 / DNV-RP-C205 log profile) [m/s].

    ``U(z) = U10 (1 + C ln(z/10))``, ``C = 0.0573 sqrt(1 + 0.148 U10)``; equals
    U10 at z = 10 m. Heights below 0.5 m are taken as 0.5 m (the log profile
    is not meant for the wave zone).
    """
    z = max(float(z), 0.5)
    c = 5.73e-2 * math.sqrt(1.0 + 0.148 * u10)
    return float(u10 * (1.0 + c * math.log(z / 10.0)))


# ---------------------------------------------------------------------------
# waves
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class WaveLoadParams:
    """Gains of the simple wave-load model of :meth:`WaveField.ship_loads`.

    First order (wave frequency): ``K_X``, ``K_Y`` [N per m of wave amplitude],
    ``K_N`` [N m per m]. Mean second-order drift (Fossen 2011 sec 9.7 / Daidola
    form, coefficients held constant over wavelength for simplicity): ``C_X``,
    ``C_Y``, ``C_N`` [-] times ``rho_w g L / 2`` (force) or ``rho_w g L^2 / 2``
    (moment) times ``sum a_i^2``.

    The defaults are scaled, not derived: with the Hs-normalised JONSWAP
    spectrum at Hs = 1.0 m, w0 = 1.4 rad/s (sea state 3), ``sum a_i^2 = 2 m0``
    ~ 0.124 m^2 and first-order RMS ``K sqrt(m0)`` ~ 0.249 K, they give

    - head seas (beta = pi): RMS surge load ~ 1.0e4 N (mean drift -2.2e3 N),
      about 3.4 % of a cruising thrust of 3e5 N;
    - bow-quartering seas (beta = 3 pi / 4): RMS yaw moment ~ 1.0e5 N m (mean
      drift -3.1e4 N m), about 3.5 % of 3e6 N m;
    - beam seas (beta = pi / 2): RMS sway load ~ 2.2e4 N (mean drift 8.7e3 N).
    """

    K_X: float = 4.0e4  # first-order surge gain [N/m]
    K_Y: float = 8.0e4  # first-order sway gain [N/m]
    K_N: float = 4.0e5  # first-order yaw gain [N m/m]
    C_X: float = 0.05  # mean surge drift coefficient [-]
    C_Y: float = 0.20  # mean sway drift coefficient [-]
    C_N: float = 0.01  # mean yaw drift coefficient [-]
    L: float = 70.0  # ship length in the drift terms [m]
    rho_w: float = RHO_WATER  # [kg/m^3]

    @staticmethod
    def from_config(cfg: dict) -> WaveLoadParams:
        return _from_config(WaveLoadParams, cfg)


class WaveField:
    """Long-crested irregular sea from a JONSWAP spectrum (sum of N cosines).

    The band ``[w_min, w_max]`` is cut into ``n_components`` equal bins of
    width ``dw``; component i has a frequency drawn uniformly inside bin i
    (so the series does not repeat with period ``2 pi / dw``), amplitude
    ``a_i = sqrt(2 S(w_i) dw)`` and a uniform random phase ``phi_i``. Draw
    order from ``rng``: the n frequency offsets, then the n phases.

    Elevation at earth position (x, y), deep water (``k_i = w_i^2 / g``,
    Fossen 2011 sec 8.2 / 10.2):
    ``zeta(t, x, y) = sum a_i cos(theta_i)``,
    ``theta_i = w_i t - k_i (x cos chi + y sin chi) + phi_i``, ``chi = heading_rad``.
    Along a ship track with speed U the phase advances at the encounter
    frequency ``w_e = w - k U cos(beta)``, so passing the ship's position gives
    the encounter effect without a separate speed term.

    Parameters
    ----------
    hs : float
        Significant wave height [m] (sea state 3: 0.5 to 1.25 m).
    w0 : float
        Peak frequency [rad/s].
    gamma : float
        JONSWAP peak enhancement [-].
    heading_rad : float
        Direction the waves travel toward [rad], math frame.
    n_components : int
        Number of sinusoids N.
    w_min, w_max : float
        Frequency band [rad/s]; the defaults hold 99 % of m0 for w0 = 1.4.
    rng : numpy.random.Generator
        The run's seeded generator (required).
    params : WaveLoadParams
        Load-model gains.
    normalise_hs : bool
        If True (default) the MSS spectrum is scaled by ``Hs^2 / (16 m0)``
        (m0 over the whole spectrum) so that ``4 sqrt(m0) = Hs``; if False
        the MSS formula is used as written (``4 sqrt(m0) = 0.80 Hs``).
    g : float
        Gravity [m/s^2].
    """

    def __init__(
        self,
        hs: float,
        w0: float,
        gamma: float = 3.3,
        heading_rad: float = 0.0,
        n_components: int = 200,
        w_min: float = 0.4,
        w_max: float = 4.0,
        rng: np.random.Generator | None = None,
        params: WaveLoadParams = WaveLoadParams(),
        normalise_hs: bool = True,
        g: float = G,
    ):
        rng = _require_rng(rng)
        if not (0.0 < w_min < w_max) or n_components < 1:
            raise ValueError("need 0 < w_min < w_max and n_components >= 1")
        self.hs, self.w0, self.gamma, self.g = float(hs), float(w0), float(gamma), float(g)
        self.heading_rad = float(heading_rad)
        self.params = params
        self.w_min, self.w_max = float(w_min), float(w_max)

        self.scale = 1.0
        if normalise_hs and hs > 0.0:
            # m0 of the MSS form over (practically) all frequencies: below 0.2 w0
            # the spectrum is exp(-780) and above 30 w0 the w^-5 tail holds < 1e-6 of m0
            wf = np.geomspace(0.2 * w0, 30.0 * w0, 20001)
            m0 = np.trapezoid(jonswap_spectrum(wf, hs, w0, gamma, g), wf)
            self.scale = hs**2 / (16.0 * m0)

        edges = np.linspace(w_min, w_max, int(n_components) + 1)
        self.dw = np.diff(edges)
        self.w = edges[:-1] + rng.uniform(0.0, 1.0, self.dw.size) * self.dw
        self.phase = rng.uniform(0.0, 2.0 * np.pi, self.w.size)
        self.a = np.sqrt(2.0 * self.spectrum(self.w) * self.dw)  # [m]
        self.k = self.w**2 / g  # deep-water dispersion [rad/m]
        self._kx = self.k * np.cos(self.heading_rad)
        self._ky = self.k * np.sin(self.heading_rad)
        self.sum_a2 = float(np.sum(self.a**2))  # = 2 m0 of the discretised sea [m^2]
        # work buffers of ship_loads (one control step at a time)
        self._th = np.empty(self.w.size)
        self._tmp = np.empty((2, self.w.size))

    def spectrum(self, w) -> np.ndarray:
        """The spectrum this field samples (MSS JONSWAP times ``scale``) [m^2 s]."""
        return self.scale * jonswap_spectrum(w, self.hs, self.w0, self.gamma, self.g)

    def _theta(self, t, x: float, y: float) -> np.ndarray:
        """Component phases, shape (N,) for scalar t or (len(t), N) for an array t [rad]."""
        return np.multiply.outer(np.asarray(t, dtype=float), self.w) - (self._kx * x + self._ky * y) + self.phase

    def elevation(self, t, x: float = 0.0, y: float = 0.0):
        """Wave elevation ``zeta`` [m] at time ``t`` [s] (scalar or 1-D array) and point (x, y) [m]."""
        return np.cos(self._theta(t, x, y)) @ self.a

    def encounter_frequency(self, psi: float, u: float) -> np.ndarray:
        """``w_e = w - k u cos(beta)`` per component [rad/s] for a ship at heading psi, speed u."""
        return self.w - self.k * u * np.cos(self.heading_rad - psi)

    def ship_loads(self, t: float, x: float, y: float, psi: float, u: float | None = None) -> np.ndarray:
        """Wave loads on the ship ``[d_wu, d_wv, d_wr]`` in N, N, N m (body frame).

        With ``beta = heading - psi`` and, at the ship's position,
        ``s = sum a_i sin(theta_i)`` and ``c = sum a_i cos(theta_i)``:

        - ``d_wu = K_X cos(beta) s + C_X (rho g L / 2) cos(beta) sum a_i^2``
        - ``d_wv = K_Y sin(beta) s + C_Y (rho g L / 2) sin(beta) sum a_i^2``
        - ``d_wr = K_N sin(2 beta) c + C_N (rho g L^2 / 2) sin(2 beta) sum a_i^2``

        The first-order part stands in for Froude-Krylov excitation (force in
        quadrature with the elevation at midship, a moment in phase with it);
        the drift terms push along the wave travel (head seas: resistance).
        Slowly varying (difference-frequency) drift is left out.

        Parameters
        ----------
        t : float
            Time [s].
        x, y : float
            Ship position in the earth frame [m]; its motion gives the
            encounter frequency.
        psi : float
            Ship heading [rad].
        u : float, optional
            Surge speed [m/s]. Not needed by this model (the encounter
            frequency comes from the position); accepted so the plant can
            pass its state uniformly. See :meth:`encounter_frequency`.

        Returns
        -------
        ndarray, shape (3,)
        """
        return np.array(self._ship_loads(t, x, y, psi))

    def _ship_loads(self, t: float, x: float, y: float, psi: float) -> tuple[float, float, float]:
        """:meth:`ship_loads` as a tuple of floats, through the buffers of this field."""
        p = self.params
        th, tmp = self._th, self._tmp
        # th = w t - (k_x x + k_y y) + phi, as _theta, in place
        np.multiply(self.w, float(t), out=th)
        np.multiply(self._kx, x, out=tmp[0])
        np.multiply(self._ky, y, out=tmp[1])
        np.add(tmp[0], tmp[1], out=tmp[0])
        np.subtract(th, tmp[0], out=th)
        np.add(th, self.phase, out=th)
        np.sin(th, out=tmp[0])
        np.cos(th, out=tmp[1])
        s = float(self.a @ tmp[0])  # sum a_i sin(theta_i)
        c = float(self.a @ tmp[1])  # sum a_i cos(theta_i)
        beta = self.heading_rad - psi
        cb, sb, s2b = math.cos(beta), math.sin(beta), math.sin(2.0 * beta)
        q = 0.5 * p.rho_w * self.g * p.L * self.sum_a2  # drift scale [N]
        return (
            p.K_X * cb * s + p.C_X * q * cb,
            p.K_Y * sb * s + p.C_Y * q * sb,
            p.K_N * s2b * c + p.C_N * q * p.L * s2b,
        )


# ---------------------------------------------------------------------------
# wind
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class WindLoadParams:
    """Isherwood-type simplified wind-load model (reference sheet section 4).

    Defaults are for a ~70 m offshore-supply-like hull (beam ~16 m,
    superstructure forward): frontal projected area 200 m^2, lateral 650 m^2.
    With the paper's U10 = 4.75 m/s and the ship at 6 m/s into the wind
    (V_r = 10.75 m/s) the surge load is -7.1e3 N (2.4 % of 3e5 N); at a
    relative wind angle g = 45 deg and the same V_r: surge -5.0e3 N, sway
    2.3e4 N, yaw 2.6e5 N m (the largest yaw moment at that V_r).
    """

    A_F: float = 200.0  # frontal projected area [m^2]
    A_L: float = 650.0  # lateral projected area [m^2]
    L: float = 70.0  # length overall [m]
    c_x: float = 0.5  # C_X = -c_x cos(g)
    c_y: float = 0.7  # C_Y = c_y sin(g)
    c_n: float = 0.08  # C_N = c_n sin(2 g)
    rho_a: float = RHO_AIR  # [kg/m^3]
    z_ref: float = 10.0  # height the ship's wind speed is taken at [m]

    @staticmethod
    def from_config(cfg: dict) -> WindLoadParams:
        return _from_config(WindLoadParams, cfg)


def ship_wind_loads(u_rw: float, v_rw: float, params: WindLoadParams = WindLoadParams()) -> np.ndarray:
    """Wind loads ``[tau_X, tau_Y, tau_N]`` (N, N, N m) from the ship's velocity relative to the air.

    ``u_rw = u - u_w``, ``v_rw = v - v_w`` (body frame, ``u_w, v_w`` the air
    velocity), ``V_r^2 = u_rw^2 + v_rw^2``, ``g = -atan2(v_rw, u_rw)``
    (Fossen 2011 sec 10.1): g = 0 is a head wind, g = +pi/2 a wind blowing
    toward +y. Then ``tau_X = 0.5 rho_a V_r^2 A_F C_X``,
    ``tau_Y = 0.5 rho_a V_r^2 A_L C_Y``, ``tau_N = 0.5 rho_a V_r^2 A_L L C_N``
    with ``C_X = -c_x cos g``, ``C_Y = c_y sin g``, ``C_N = c_n sin 2g``.
    (The formula keeps its signs under y -> -y, so it holds in this z-up
    body frame as in Fossen's NED one.)
    """
    return np.array(_ship_wind_loads(float(u_rw), float(v_rw), params))


def _ship_wind_loads(u_rw: float, v_rw: float, p: WindLoadParams) -> tuple[float, float, float]:
    """:func:`ship_wind_loads` on floats, as a tuple."""
    gam = -math.atan2(v_rw, u_rw)
    qa = 0.5 * p.rho_a * (u_rw * u_rw + v_rw * v_rw)  # dynamic pressure [Pa]
    return (
        -p.c_x * math.cos(gam) * qa * p.A_F,
        p.c_y * math.sin(gam) * qa * p.A_L,
        p.c_n * math.sin(2.0 * gam) * qa * p.A_L * p.L,
    )


class WindField:
    """Mean wind plus NORSOK gusts, along a fixed direction.

    ``U(t, z) = U_mean(z) + U_g(t, z)``, ``U_mean`` the NORSOK log profile
    (:func:`norsok_mean_profile`, = U10 at 10 m) and
    ``U_g(t, z) = sum sqrt(2 S(f_i; U10, z) df_i) cos(2 pi f_i t + phi_i)``.
    The band ``[f_min, f_max]`` is cut into ``n_components`` log-spaced bins
    (the spectrum spans decades); ``f_i`` is drawn uniformly inside bin i and
    ``phi_i`` uniformly in [0, 2 pi). Draw order from ``rng``: the n frequency
    offsets, then the n phases. Frequencies and phases are shared by all
    heights (gusts fully coherent over height); only the amplitudes follow
    the spectrum at the height asked for. They are recomputed per height and
    kept in a small cache (the ship asks for one height every step).
    Only the along-wind gust is modelled; the direction stays fixed.

    Parameters
    ----------
    u10 : float
        One-hour mean wind speed at 10 m [m/s] (paper: 4.75).
    direction_rad : float
        Direction the wind comes FROM [rad], math frame (x east,
        counter-clockwise, as psi). Paper: 20 deg.
    n_components : int
        Number of gust sinusoids; 0 gives the steady mean wind.
    f_min, f_max : float
        Gust band [Hz]. The defaults (1e-3 to 1 Hz) hold 0.324 m/s of the
        0.368 m/s total gust RMS at U10 = 4.75 m/s, z = 10 m; slower
        variations are part of the one-hour mean.
    rng : numpy.random.Generator
        The run's seeded generator (required).
    """

    _CACHE_SIZE = 8

    def __init__(
        self,
        u10: float,
        direction_rad: float,
        n_components: int = 200,
        f_min: float = 1e-3,
        f_max: float = 1.0,
        rng: np.random.Generator | None = None,
    ):
        rng = _require_rng(rng)
        if not (0.0 < f_min < f_max) or n_components < 0:
            raise ValueError("need 0 < f_min < f_max and n_components >= 0")
        self.u10 = float(u10)
        self.direction_rad = float(direction_rad)
        self.f_min, self.f_max = float(f_min), float(f_max)
        edges = np.geomspace(f_min, f_max, int(n_components) + 1)
        self.df = np.diff(edges)
        self.f = edges[:-1] + rng.uniform(0.0, 1.0, self.df.size) * self.df
        self.phase = rng.uniform(0.0, 2.0 * np.pi, self.f.size)
        self._two_pi_f = 2.0 * np.pi * self.f
        # unit vector the air moves along (toward direction + pi)
        self.blow = -np.array([np.cos(self.direction_rad), np.sin(self.direction_rad)])
        self._blow = (float(self.blow[0]), float(self.blow[1]))
        self._amp_cache: dict[float, np.ndarray] = {}
        # the height-free factors of norsok_wind_spectrum, for amplitudes (every f_i > f_min > 0)
        self._x_f = 172.0 * np.maximum(self.f, 0.0)
        self._x_u = (self.u10 / 10.0) ** -0.75
        self._s_u = 320.0 * (self.u10 / 10.0) ** 2
        self._mean_cache: dict[float, float] = {}
        # cos(2 pi f_i t + phi_i) of the last scalar t: the ship and the UAV ask at the same t
        self._cos_t = None
        self._cos_ph = np.empty(self.f.size)

    def amplitudes(self, z: float) -> np.ndarray:
        """Gust amplitudes ``sqrt(2 S(f_i; U10, z) df_i)`` at height ``z`` [m/s]."""
        z = max(float(z), 0.5)  # same floor as the mean profile
        a = self._amp_cache.get(z)
        if a is None:
            # norsok_wind_spectrum(self.f, self.u10, z): the same operations in the same order
            n = NORSOK_N
            x = self._x_f * (z / 10.0) ** (2.0 / 3.0)
            x *= self._x_u
            np.power(x, n, out=x)
            x += 1.0
            np.power(x, 5.0 / (3.0 * n), out=x)
            spec = np.divide(self._s_u * (z / 10.0) ** 0.45, x, out=x)
            spec *= 2.0
            spec *= self.df
            a = np.sqrt(spec, out=spec)
            if len(self._amp_cache) >= self._CACHE_SIZE:
                self._amp_cache.pop(next(iter(self._amp_cache)))  # drop the oldest
            self._amp_cache[z] = a
        return a

    def gust(self, t, z: float):
        """Gust ``U_g(t, z)`` [m/s]; ``t`` [s] scalar or 1-D array."""
        ph = np.multiply.outer(np.asarray(t, dtype=float), self._two_pi_f) + self.phase
        return np.cos(ph) @ self.amplitudes(z)

    def _gust_at(self, t: float, z: float) -> float:
        """:meth:`gust` at one time ``t`` [s], the cosines shared by calls at the same t."""
        if t != self._cos_t:
            c = self._cos_ph
            np.multiply(self._two_pi_f, t, out=c)
            np.add(c, self.phase, out=c)
            np.cos(c, out=c)
            self._cos_t = t
        return float(self._cos_ph @ self.amplitudes(z))

    def _mean_at(self, z: float) -> float:
        """:func:`norsok_mean_profile` of this field, cached per height."""
        u = self._mean_cache.get(z)
        if u is None:
            u = norsok_mean_profile(self.u10, z)
            if len(self._mean_cache) >= self._CACHE_SIZE:
                self._mean_cache.pop(next(iter(self._mean_cache)))
            self._mean_cache[z] = u
        return u

    def _velocity_at(self, t: float, z: float) -> tuple[float, float]:
        """:meth:`velocity` at one time ``t`` [s], as two floats."""
        sp = self._mean_at(z) + self._gust_at(t, z)
        return sp * self._blow[0], sp * self._blow[1]

    def speed(self, t, z: float):
        """Wind speed ``U_mean(z) + U_g(t, z)`` [m/s] at time ``t`` [s] and height ``z`` [m]."""
        return norsok_mean_profile(self.u10, z) + self.gust(t, z)

    def velocity(self, t, z: float) -> np.ndarray:
        """Air velocity in the earth frame [m/s], shape (2,) (or (len(t), 2)); blows toward direction + pi."""
        return np.multiply.outer(self.speed(t, z), self.blow)

    def ship_loads(
        self, t: float, psi: float, u: float, v: float, params: WindLoadParams = WindLoadParams()
    ) -> np.ndarray:
        """Wind loads on the ship ``[tau_X, tau_Y, tau_N]`` (N, N, N m, body frame).

        The air velocity at ``params.z_ref`` is turned into the body frame of
        a ship at heading ``psi`` [rad] with body velocity (u, v) [m/s]; see
        :func:`ship_wind_loads`.
        """
        return np.array(self._ship_loads(t, psi, u, v, params))

    def _ship_loads(
        self, t: float, psi: float, u: float, v: float, params: WindLoadParams
    ) -> tuple[float, float, float]:
        """:meth:`ship_loads` as a tuple of floats."""
        vx, vy = self._velocity_at(float(t), params.z_ref)
        c, s = math.cos(psi), math.sin(psi)
        u_w = c * vx + s * vy  # air velocity, body frame
        v_w = -s * vx + c * vy
        return _ship_wind_loads(u - u_w, v - v_w, params)

    def uav_force(self, t: float, z: float, vel_world_xyz, k_d) -> np.ndarray:
        """Linear drag on the quadrotor ``k_d (v_air - v_uav)`` [N], earth frame, shape (3,).

        Parameters
        ----------
        t : float
            Time [s].
        z : float
            UAV altitude [m]; gusts are taken at this height.
        vel_world_xyz : array_like, shape (3,)
            UAV velocity in the earth frame [m/s].
        k_d : float or array_like, shape (3,)
            Drag coefficients (k_dx, k_dy, k_dz) [N s/m]; the air has no
            vertical component.

        Notes
        -----
        This is the whole translational drag. A UAV model that already
        applies ``-k_d v`` should add only the wind part, ``k_d v_air``
        (call with ``vel_world_xyz = 0``).
        """
        vx, vy = self._velocity_at(float(t), z)
        v_air = np.array([vx, vy, 0.0])
        return np.asarray(k_d, dtype=float) * (v_air - np.asarray(vel_world_xyz, dtype=float))

    def _uav_wind_force(self, t: float, z: float, k_d) -> tuple[float, float, float]:
        """:meth:`uav_force` with the UAV velocity 0 (the wind part ``k_d v_air``), as floats;
        ``k_d`` three floats."""
        vx, vy = self._velocity_at(float(t), z)
        return k_d[0] * vx, k_d[1] * vy, 0.0
