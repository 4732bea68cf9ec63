"""The USV of eq (1)-(3): a 3-DOF underactuated surface ship (Do-Jiang-Pan monohull).

State ``x = [x_s, y_s, psi_s, u, v, r]`` in SI units (m, m, rad, m/s, m/s, rad/s),
positions in the earth-fixed frame (``map``, x east / y north as in the paper's
plots), velocities in the body frame. Inputs: surge force ``tau_u`` [N] and yaw
moment ``tau_r`` [N m]. Disturbances ``d_w = [d_wu, d_wv, d_wr]`` in N, N, N m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from usvuav_sim.plant.integrators import zoh_substeps

# named slices of the state vector
X, Y, PSI, U, V, R = range(6)


@dataclass(frozen=True)
class ShipParams:
    """Ship inertia and damping (reference sheet section 1)."""

    m_u: float = 1.200e5  # surge mass incl. added mass [kg]
    m_v: float = 1.779e5  # sway mass [kg]
    m_r: float = 6.360e7  # yaw inertia [kg m^2]
    d_u: tuple = (2.150e4, 4.300e3, 2.150e3)  # d_u1, d_u2, d_u3
    d_v: tuple = (1.470e5, 2.940e4, 1.470e4)
    d_r: tuple = (8.020e6, 1.604e6, 8.020e5)

    @staticmethod
    def from_config(cfg: dict) -> ShipParams:
        def damping(k: str) -> tuple:
            d1 = float(cfg[f"d_{k}1"])
            return (d1, float(cfg[f"d_{k}2_ratio"]) * d1, float(cfg[f"d_{k}3_ratio"]) * d1)

        return ShipParams(
            m_u=float(cfg["m_u"]),
            m_v=float(cfg["m_v"]),
            m_r=float(cfg["m_r"]),
            d_u=damping("u"),
            d_v=damping("v"),
            d_r=damping("r"),
        )


def nonlinear_damping(d: tuple, x: float) -> float:
    """f_k(x) = d_k1 x + d_k2 |x| x + d_k3 x^3, eq (3)."""
    return d[0] * x + d[1] * abs(x) * x + d[2] * x * x * x


def _ship_constants(p: ShipParams) -> tuple:
    """The parameter combinations of eq (2), computed once per parameter set."""
    return (p.m_v / p.m_u, -(p.m_u / p.m_v), (p.m_u - p.m_v) / p.m_r, p.m_u, p.m_v, p.m_r, *p.d_u, *p.d_v, *p.d_r)


def _ship_rates(
    c: tuple, psi: float, u: float, v: float, r: float, tau_u: float, tau_r: float, dwu: float, dwv: float, dwr: float
) -> tuple:
    """Right-hand side of eq (1)-(2) on floats, ``c`` from :func:`_ship_constants`; the
    damping written out as :func:`nonlinear_damping` (``Ship.step`` must stay bit-identical
    to ``integrate_zoh(ship_derivative)``: tests/test_ship_model.py)."""
    mv_mu, mu_mv, muv_mr, m_u, m_v, m_r, du1, du2, du3, dv1, dv2, dv3, dr1, dr2, dr3 = c
    cs, sn = math.cos(psi), math.sin(psi)
    return (
        u * cs - v * sn,  # eq (1)
        u * sn + v * cs,
        r,
        mv_mu * v * r + (tau_u - (du1 * u + du2 * abs(u) * u + du3 * u * u * u) + dwu) / m_u,  # eq (2), (3)
        mu_mv * u * r + (-(dv1 * v + dv2 * abs(v) * v + dv3 * v * v * v) + dwv) / m_v,
        muv_mr * u * v + (tau_r - (dr1 * r + dr2 * abs(r) * r + dr3 * r * r * r) + dwr) / m_r,
    )


def ship_derivative(
    p: ShipParams, x: np.ndarray, tau_u: float, tau_r: float, d_w: np.ndarray | None = None
) -> np.ndarray:
    """Right-hand side of eq (1)-(2) for the ship (written out as in the reference sheet).

    ``u' = (m_v/m_u) v r + (tau_u - f_u(u) + d_wu)/m_u``,
    ``v' = -(m_u/m_v) u r + (-f_v(v) + d_wv)/m_v``,
    ``r' = ((m_u - m_v)/m_r) u v + (tau_r - f_r(r) + d_wr)/m_r``, f_k of eq (3)
    (:func:`nonlinear_damping`).
    """
    dwu, dwv, dwr = (0.0, 0.0, 0.0) if d_w is None else (d_w[0], d_w[1], d_w[2])
    return np.array(
        _ship_rates(
            _ship_constants(p),
            float(x[PSI]),
            float(x[U]),
            float(x[V]),
            float(x[R]),
            tau_u,
            tau_r,
            float(dwu),
            float(dwv),
            float(dwr),
        )
    )


def kinetic_energy(p: ShipParams, x: np.ndarray) -> float:
    """E = (m_u u^2 + m_v v^2 + m_r r^2)/2 [J]; non-increasing without thrust (damping only)."""
    return 0.5 * (p.m_u * x[U] ** 2 + p.m_v * x[V] ** 2 + p.m_r * x[R] ** 2)


def steady_surge_force(p: ShipParams, u: float) -> float:
    """Thrust that holds a straight-line surge speed ``u`` (damping balance) [N]."""
    return nonlinear_damping(p.d_u, u)


class Ship:
    """Ship plant: holds the state and advances it over one control period by RK4.

    ``x`` is a new float array after every :meth:`step`; inside, the RK4 of
    :func:`.integrators.rk4_step` runs on floats (the same stages and the same split of the
    period, :func:`.integrators.zoh_substeps`).
    """

    def __init__(self, params: ShipParams, x0, internal_step_s: float):
        self.params = params
        self.x = np.asarray(x0, dtype=float).copy()
        self.internal_step_s = float(internal_step_s)
        self._c_for, self._c = None, None

    def step(self, tau_u: float, tau_r: float, period_s: float, d_w=None) -> np.ndarray:
        if self._c_for is not self.params:
            self._c_for, self._c = self.params, _ship_constants(self.params)
        pc = self._c
        tau_u, tau_r = float(tau_u), float(tau_r)
        dwu, dwv, dwr = (0.0, 0.0, 0.0) if d_w is None else (float(d_w[0]), float(d_w[1]), float(d_w[2]))
        n, h = zoh_substeps(period_s, self.internal_step_s)
        hh, h6 = 0.5 * h, h / 6.0
        x, y, psi, u, v, r = self.x.tolist()
        f = _ship_rates
        for _ in range(n):  # rk4_step, stage by stage
            a0, a1, a2, a3, a4, a5 = f(pc, psi, u, v, r, tau_u, tau_r, dwu, dwv, dwr)
            b0, b1, b2, b3, b4, b5 = f(
                pc, psi + hh * a2, u + hh * a3, v + hh * a4, r + hh * a5, tau_u, tau_r, dwu, dwv, dwr
            )
            c0, c1, c2, c3, c4, c5 = f(
                pc, psi + hh * b2, u + hh * b3, v + hh * b4, r + hh * b5, tau_u, tau_r, dwu, dwv, dwr
            )
            d0, d1, d2, d3, d4, d5 = f(
                pc, psi + h * c2, u + h * c3, v + h * c4, r + h * c5, tau_u, tau_r, dwu, dwv, dwr
            )
            x += h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            y += h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            psi += h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            u += h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
            v += h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
            r += h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
        self.x = np.array((x, y, psi, u, v, r))
        return self.x
