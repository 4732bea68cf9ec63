"""The USV of eq (1)-(3): a 3-DOF underactuated surface ship (Do-Jiang-Pan monohull).

State ``x = [x_s, y_s, psi_s, u, v, r]`` in SI units (m, m, rad, m/s, m/s, rad/s),
positions in the earth-fixed frame (``map``, x east / y north as in the paper's
plots), velocities in the body frame. Inputs: surge force ``tau_u`` [N] and yaw
moment ``tau_r`` [N m]. Disturbances ``d_w = [d_wu, d_wv, d_wr]`` in N, N, N m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .integrators import integrate_zoh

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
    def from_config(cfg: dict) -> "ShipParams":
        def damping(k: str) -> tuple:
            d1 = float(cfg[f"d_{k}1"])
            return (d1, float(cfg[f"d_{k}2_ratio"]) * d1, float(cfg[f"d_{k}3_ratio"]) * d1)

        return ShipParams(
            m_u=float(cfg["m_u"]), m_v=float(cfg["m_v"]), m_r=float(cfg["m_r"]),
            d_u=damping("u"), d_v=damping("v"), d_r=damping("r"),
        )


def nonlinear_damping(d: tuple, x: float) -> float:
    """f_k(x) = d_k1 x + d_k2 |x| x + d_k3 x^3, eq (3)."""
    return d[0] * x + d[1] * abs(x) * x + d[2] * x * x * x


def ship_derivative(p: ShipParams, x: np.ndarray, tau_u: float, tau_r: float,
                    d_w: np.ndarray | None = None) -> np.ndarray:
    """Right-hand side of eq (1)-(2) for the ship (written out as in the reference sheet)."""
    psi, u, v, r = x[PSI], x[U], x[V], x[R]
    dwu, dwv, dwr = (0.0, 0.0, 0.0) if d_w is None else (d_w[0], d_w[1], d_w[2])
    c, s = np.cos(psi), np.sin(psi)
    dx = np.empty(6)
    dx[X] = u * c - v * s  # eq (1)
    dx[Y] = u * s + v * c
    dx[PSI] = r
    dx[U] = (p.m_v / p.m_u) * v * r + (tau_u - nonlinear_damping(p.d_u, u) + dwu) / p.m_u  # eq (2)
    dx[V] = -(p.m_u / p.m_v) * u * r + (-nonlinear_damping(p.d_v, v) + dwv) / p.m_v
    dx[R] = ((p.m_u - p.m_v) / p.m_r) * u * v + (tau_r - nonlinear_damping(p.d_r, r) + dwr) / p.m_r
    return dx


def kinetic_energy(p: ShipParams, x: np.ndarray) -> float:
    """E = (m_u u^2 + m_v v^2 + m_r r^2)/2 [J]; non-increasing without thrust (damping only)."""
    return 0.5 * (p.m_u * x[U] ** 2 + p.m_v * x[V] ** 2 + p.m_r * x[R] ** 2)


def steady_surge_force(p: ShipParams, u: float) -> float:
    """Thrust that holds a straight-line surge speed ``u`` (damping balance) [N]."""
    return nonlinear_damping(p.d_u, u)


class Ship:
    """Ship plant: holds the state and advances it over one control period by RK4."""

    def __init__(self, params: ShipParams, x0, internal_step_s: float):
        self.params = params
        self.x = np.asarray(x0, dtype=float).copy()
        self.internal_step_s = float(internal_step_s)

    def step(self, tau_u: float, tau_r: float, period_s: float, d_w=None) -> np.ndarray:
        p = self.params
        self.x = integrate_zoh(lambda s: ship_derivative(p, s, tau_u, tau_r, d_w),
                               self.x, period_s, self.internal_step_s)
        return self.x
