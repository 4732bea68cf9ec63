"""The run's environment: JONSWAP waves and NORSOK wind turned into the loads d_w of eq (2).

One seeded generator builds every random component (waves first, then wind),
so the same seed gives the same sea and the same gusts. Loads are evaluated at
the start of each control period and held over it (the wave peak period is
~4.5 s against the 0.1 s period).
"""

from __future__ import annotations

import math

import numpy as np

from usvuav_msgs_py.params import prefixed
from usvuav_sim.plant.environment import WaveField, WaveLoadParams, WindField, WindLoadParams

WAVE_LOAD_KEYS = ("K_X", "K_Y", "K_N", "C_X", "C_Y", "C_N", "L", "rho_w")
WIND_LOAD_KEYS = ("A_F", "A_L", "L", "c_x", "c_y", "c_n", "rho_a", "z_ref")


class Environment:
    """Waves and wind of one run (either can be switched off)."""

    def __init__(self, cfg: dict, rng: np.random.Generator):
        w = prefixed(cfg, "env.waves.")
        a = prefixed(cfg, "env.wind.")
        self.waves = None
        self.wind = None
        if w["enabled"]:
            self.waves = WaveField(
                w["hs_m"],
                w["w0_rad_s"],
                w["gamma"],
                math.radians(w["heading_deg"]),
                int(w["n_components"]),
                w["w_min_rad_s"],
                w["w_max_rad_s"],
                rng=rng,
                params=WaveLoadParams.from_config({k: w[k] for k in WAVE_LOAD_KEYS}),
            )
        if a["enabled"]:
            self.wind = WindField(
                a["u10_mps"],
                math.radians(a["direction_deg"]),
                int(a["n_components"]),
                a["f_min_hz"],
                a["f_max_hz"],
                rng=rng,
            )
            self.wind_loads = WindLoadParams.from_config({k: a[k] for k in WIND_LOAD_KEYS})

    def usv(self, t: float, x: np.ndarray) -> np.ndarray:
        """[d_wu, d_wv, d_wr] on the ship (N, N, N m, body frame) for state [x, y, psi, u, v, r]."""
        d = (0.0, 0.0, 0.0)
        if self.waves is not None:
            d = self.waves._ship_loads(t, float(x[0]), float(x[1]), float(x[2]))
        if self.wind is not None:
            w = self.wind._ship_loads(t, float(x[2]), float(x[3]), float(x[4]), self.wind_loads)
            d = (d[0] + w[0], d[1] + w[1], d[2] + w[2])
        return np.array(d)

    def uav(self, t: float, q: np.ndarray, k_d) -> np.ndarray:
        """6-vector d_w on the quadrotor: wind force on the air velocity at its altitude (N, map
        frame; the model already applies -k_d v, so this is k_d v_air), no torques."""
        if self.wind is None:
            return np.zeros(6)
        kd = (float(k_d),) * 3 if np.ndim(k_d) == 0 else (float(k_d[0]), float(k_d[1]), float(k_d[2]))
        f = self.wind._uav_wind_force(t, float(q[2]), kd)
        return np.array((*f, 0.0, 0.0, 0.0))
