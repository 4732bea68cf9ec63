"""The ship controller's loops and their rates, from its parameters: the numbers of
docs/equations.md ("Loops and bandwidths"), one place that computes them.

Each loop's rate is the pole of its linearised error dynamics [1/s]:

- surge inner loop (eq 26-27): m_u u_e' = -(Gamma k_u + f_u'(u)) u_e: inner_rate_u (the
  rule Gamma(0) k_u = m_u a_u of LoopGains.gamma0; ``surge``) plus the ship's own damping slope
  f_u'(u)/m_u where the FLS term has not learnt that slope (``surge_with_damping``): between the two;
- along-track outer loop (eq 18): z_se' = -k_ue (z_se - delta);
- yaw-rate inner loop (eq 40-41): inner_rate_r + d_r1 / m_r;
- heading loop (eq 32): psi_se' = -k_re psi_se;
- DSC filters (eq 19, 33): 1 / eps;
- the line of sight: the lateral offset y of the ship from the LVS's track turns the line of
  sight by y / z_se, so the heading reference moves at U / z_se per unit of lateral rate: the
  cross-track loop's rate. Its damping with the two yaw loops: :func:`lateral_mode`.
"""

from __future__ import annotations

import numpy as np


def damping_slope(d: tuple, x: float) -> float:
    """d f / dx of f(x) = d1 x + d2 |x| x + d3 x^3 (eq 3)."""
    return d[0] + 2.0 * d[1] * abs(x) + 3.0 * d[2] * x * x


def ship_loop_rates(p, m_u: float, d_u: tuple, m_r: float, d_r: tuple, u_d: float, z_se: float) -> dict:
    """{loop: rate [1/s]} of the ship controller ``p`` (FuzzyDscShipParams) on a ship of surge mass
    m_u, surge damping d_u (d_u1, d_u2, d_u3), yaw inertia m_r and yaw damping d_r, cruising at u_d
    with the LVS z_se ahead."""
    return {
        "surge": p.surge.gamma0 * p.surge.k / m_u,
        "surge_with_damping": p.surge.gamma0 * p.surge.k / m_u + damping_slope(d_u, u_d) / m_u,
        "along_track": p.k_ue,
        "surge_filter": 1.0 / p.eps_u,
        "yaw_rate": p.yaw.gamma0 * p.yaw.k / m_r + d_r[0] / m_r,
        "heading": p.k_re,
        "yaw_filter": 1.0 / p.eps_r,
        "line_of_sight": u_d / z_se,
    }


def lateral_mode(u: float, z_se: float, k_re: float, yaw_rate: float) -> tuple[float, float]:
    """(damping ratio, natural frequency [rad/s]) of the least damped mode of the lateral loop:
    state [y, psi, r] (cross-track offset, heading and yaw rate against the LVS's track), y' = u psi,
    psi' = r, r' = yaw_rate (beta_r - r) with beta_r = -k_re (psi + y / z_se) - u psi / z_se (eq 32
    with the line of sight's rate fed forward); waves, sway and sampling left out."""
    a = np.array([[0.0, u, 0.0], [0.0, 0.0, 1.0], [-yaw_rate * k_re / z_se, -yaw_rate * (k_re + u / z_se), -yaw_rate]])
    ev = np.linalg.eigvals(a)
    i = int(np.argmin([-e.real / abs(e) for e in ev]))
    return float(-ev[i].real / abs(ev[i])), float(abs(ev[i]))
