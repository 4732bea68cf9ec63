"""Eq (29): the thrust and the attitude references the position loop's accelerations ask for, and the
errors an aircraft law reports (:class:`AircraftErrors`).

A control law (the UAV controller's), so it lives here; the quadrotor plant
(usvuav_sim.plant.quadrotor_model) uses the same ZYX Euler angles, and the round
trip through the plant's R e3 is tested (tests/test_quadrotor.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def attitude_references(
    chi_x: float,
    chi_y: float,
    chi_z: float,
    psi_ref: float,
    g: float,
    m: float,
    max_tilt: float | None = None,
    min_lift_frac: float = 0.1,
) -> tuple[float, float, float]:
    """Thrust and roll/pitch references from the position-loop accelerations, eq (29).

    Inverts ``chi = R(phi, theta, psi) e3 F_f / m - g e3`` for the ZYX Euler
    angles of this module. With ``A = c psi chi_x + s psi chi_y``,
    ``B = s psi chi_x - c psi chi_y`` and ``C = chi_z + g``:
    ``F_f = m sqrt(chi_x^2 + chi_y^2 + C^2)``, ``theta_d = atan2(A, C)``,
    ``phi_d = atan2(B, sqrt(A^2 + C^2))``.

    Relation to the paper: eq (29) as converted reads
    ``theta_al = arctan((c psi chi_x - s psi chi_y)/(chi_z + g))``; for the
    R e3 of eq (2) the yaw rotation gives ``+ s psi chi_y`` (the two agree
    at psi = 0), so we read the minus as a sign typo, or a yaw measured the
    other way. The numerator of the paper's phi_al,
    ``c theta (s psi chi_x - c psi chi_y)/(chi_z + g)``, is exactly
    ``tan phi_d`` here; its extra denominator is taken as a conversion artefact.
    The atan2 forms are the same angles without the quadrant ambiguity.

    Parameters
    ----------
    chi_x, chi_y, chi_z : float
        Desired earth-frame acceleration [m/s^2], z up.
    psi_ref : float
        Yaw at which the thrust will be applied [rad].
    g, m : float
        Gravity [m/s^2] and mass [kg].
    max_tilt : float or None
        Largest tilt of the thrust from vertical [rad], in (0, pi/2). Above it
        the horizontal demand is scaled down along its own direction, keeping
        chi_z (altitude has priority). None: no limit.
    min_lift_frac : float
        Floor on ``chi_z + g`` as a fraction of g. Thrust cannot pull down, so a
        demand at or below free fall (chi_z + g <= 0) is raised to
        ``min_lift_frac * g`` to keep F_f > 0 and the attitude defined.

    Returns
    -------
    (F_f, phi_d, theta_d) : tuple of float
        Thrust [N] and the roll and pitch references [rad].
    """
    c = max(chi_z + g, min_lift_frac * g)
    hx, hy = chi_x, chi_y
    if max_tilt is not None:
        h = math.hypot(hx, hy)
        h_max = c * math.tan(max_tilt)
        if h > h_max:
            hx, hy = hx * (h_max / h), hy * (h_max / h)
    cp, sp = math.cos(psi_ref), math.sin(psi_ref)
    a = cp * hx + sp * hy  # demand along the heading
    b = sp * hx - cp * hy  # demand to the left of the heading, sign-flipped
    F_f = m * math.sqrt(hx * hx + hy * hy + c * c)
    theta_d = math.atan2(a, c)
    phi_d = math.atan2(b, math.hypot(a, c))
    return F_f, phi_d, theta_d


@dataclass(frozen=True)
class AircraftErrors:
    """An aircraft law's tracking errors at one sample (both laws report these): x_ae, y_ae, z_ae [m]
    (eq 16), psi_ae, phi_ae, theta_ae [rad] (eq 30), and the attitude references psi_ad (input) and
    phi_al, theta_al (eq 29) [rad]."""

    x_ae: float
    y_ae: float
    z_ae: float
    psi_ae: float
    phi_ae: float
    theta_ae: float
    psi_ad: float
    phi_al: float
    theta_al: float
