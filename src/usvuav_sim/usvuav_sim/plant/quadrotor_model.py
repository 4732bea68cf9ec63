"""The UAV of eq (1)-(3): a 6-DOF quadrotor, read as the standard model (reference sheet section 2).

State ``x = [x, y, z, phi, theta, psi, xdot, ydot, zdot, phi_dot, theta_dot, psi_dot]``
in SI units (m, rad, m/s, rad/s). Positions and translational velocities are in
the earth-fixed frame (``map``, z up); the last three entries are the Euler-angle
rates, as eq (1) writes them (d phi/dt = r_aphi, ...), not body rates.
Inputs: total thrust ``F_f`` [N] along body z, and the moments ``tau_phi``,
``tau_theta``, ``tau_psi`` [N m]. Euler angles are ZYX (yaw, then pitch, then
roll), so R e3 = [c psi s theta c phi + s psi s phi, s psi s theta c phi - c psi s phi,
c theta c phi].

Sign conventions (z up, right-handed): theta > 0 tilts the thrust toward +x
(nose down toward +x when psi = 0); phi > 0 tilts it toward -y.

Disturbance ``d_w = [F_x, F_y, F_z, tau_x, tau_y, tau_z]``: forces [N] in the
earth frame (divided by m inside) and moments [N m] about the roll, pitch and yaw
axes (divided by I_xx, I_yy, I_zz inside), so it is a physical load like the
ship's d_w rather than the acceleration that eq (2) adds directly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from usvuav_sim.plant.integrators import zoh_substeps

# named slices of the state vector; P, Q, R hold the Euler-angle rates of eq (1)
X, Y, Z, PHI, THETA, PSI, VX, VY, VZ, P, Q, R = range(12)
POS, ATT, VEL, RATE = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)


@dataclass(frozen=True)
class QuadrotorParams:
    """Quadrotor mass, inertia and drag (reference sheet section 2)."""

    m: float = 2.0  # mass [kg]
    g: float = 9.81  # gravitational acceleration [m/s^2]
    I_xx: float = 1.25  # roll inertia [kg m^2]
    I_yy: float = 1.25  # pitch inertia [kg m^2]
    I_zz: float = 2.5  # yaw inertia [kg m^2]
    k_dx: float = 0.01  # translational drag [N s/m]
    k_dy: float = 0.01
    k_dz: float = 0.01
    k_ax: float = 0.012  # rotational drag [N m s^2], times |w| w
    k_ay: float = 0.012
    k_az: float = 0.012
    d: float = 0.2  # arm length in the roll/pitch torque terms [m]
    ir_omega_r: float = 0.0  # rotor gyro term I_r omega_r [kg m^2/s]

    @staticmethod
    def from_config(cfg: dict) -> QuadrotorParams:
        keys = ("m", "g", "I_xx", "I_yy", "I_zz", "k_dx", "k_dy", "k_dz", "k_ax", "k_ay", "k_az", "d")
        vals = {k: float(cfg[k]) for k in keys}
        return QuadrotorParams(**vals, ir_omega_r=float(cfg.get("ir_omega_r", 0.0)))


def thrust_direction(phi: float, theta: float, psi: float) -> np.ndarray:
    """R(phi, theta, psi) e3, the body z axis in the earth frame (ZYX Euler), eq (2)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf])


def _quadrotor_constants(p: QuadrotorParams) -> tuple:
    """The parameter combinations of eq (2)-(3), computed once per parameter set."""
    return (
        p.m,
        p.g,
        p.k_dx,
        p.k_dy,
        p.k_dz,
        (p.I_yy - p.I_zz) / p.I_xx,
        p.ir_omega_r / p.I_xx,
        p.k_ax / p.I_xx,
        (p.I_zz - p.I_xx) / p.I_yy,
        p.ir_omega_r / p.I_yy,
        p.k_ay / p.I_yy,
        (p.I_xx - p.I_yy) / p.I_zz,
        p.k_az / p.I_zz,
        p.d,
        p.I_xx,
        p.I_yy,
        p.I_zz,
    )


def _quadrotor_rates(c: tuple, F_f: float, tau_phi: float, tau_theta: float, tau_psi: float, dw) -> Callable:
    """Right-hand side of eq (2)-(3) on floats for inputs and loads held over a period (the
    thrust direction written out as :func:`thrust_direction`; ``Quadrotor.step`` must stay
    bit-identical to ``integrate_zoh(quadrotor_derivative)``: tests/test_quadrotor.py):
    ``rates(phi, theta, psi, xdot, ydot, zdot, phi_dot, theta_dot, psi_dot)`` gives the six
    accelerations (x, y, z, then the Euler angles); eq (1)'s position and angle rates are
    the velocities themselves. ``c`` from :func:`_quadrotor_constants`, ``dw`` six floats."""
    m, g, k_dx, k_dy, k_dz, a_phi, b_phi, c_phi, a_the, b_the, c_the, a_psi, c_psi, d, I_xx, I_yy, I_zz = c
    f_m = F_f / m
    fx_m, fy_m, fz_m = dw[0] / m, dw[1] / m, dw[2] / m
    t_phi = (d * tau_phi + dw[3]) / I_xx  # eq (2): roll and pitch moments as d tau / I
    t_the = (d * tau_theta + dw[4]) / I_yy
    t_psi = (tau_psi + dw[5]) / I_zz  # yaw as tau / I_zz
    cos, sin = math.cos, math.sin

    def rates(phi, theta, psi, vx, vy, vz, wphi, wthe, wpsi):
        cf, sf = cos(phi), sin(phi)
        ct, st = cos(theta), sin(theta)
        cp, sp = cos(psi), sin(psi)
        # R e3 (thrust_direction) F_f / m - k_d v / m + F_w / m, eq (2), f_x..f_z of eq (3)
        return (
            (cp * st * cf + sp * sf) * f_m - k_dx * vx / m + fx_m,
            (sp * st * cf - cp * sf) * f_m - k_dy * vy / m + fy_m,
            ct * cf * f_m - k_dz * vz / m + fz_m - g,
            a_phi * wthe * wpsi - b_phi * wthe - c_phi * abs(wphi) * wphi + t_phi,  # f_phi, eq (3)
            a_the * wphi * wpsi + b_the * wphi - c_the * abs(wthe) * wthe + t_the,  # f_theta, eq (3)
            a_psi * wphi * wthe - c_psi * abs(wpsi) * wpsi + t_psi,
        )  # f_psi, eq (3) (k_az/I_zz, not /I_xx)

    return rates


def quadrotor_derivative(
    p: QuadrotorParams,
    x: np.ndarray,
    F_f: float,
    tau_phi: float,
    tau_theta: float,
    tau_psi: float,
    d_w: np.ndarray | None = None,
) -> np.ndarray:
    """Right-hand side of eq (1)-(3) for the quadrotor, with the torque labels fixed.

    Roll and pitch moments enter as d/I (eq 2), yaw as 1/I_zz, as the paper
    writes eq (2); the rotational drag is the dissipative k |w| w (eq 3 has k w^2).
    """
    dw = (0.0,) * 6 if d_w is None else [float(v) for v in np.asarray(d_w, dtype=float)]
    s = [float(v) for v in x]
    acc = _quadrotor_rates(_quadrotor_constants(p), float(F_f), float(tau_phi), float(tau_theta), float(tau_psi), dw)(
        *s[3:12]
    )
    return np.array([*s[6:12], *acc])  # eq (1): d/dt position = velocity, d/dt angles = Euler rates


def hover_thrust(p: QuadrotorParams) -> float:
    """Thrust that holds a level hover, F_f = m g [N]."""
    return p.m * p.g


def tilt_angle(phi: float, theta: float) -> float:
    """Angle between body z and earth z, arccos(cos phi cos theta) [rad]."""
    return float(np.arccos(np.clip(np.cos(phi) * np.cos(theta), -1.0, 1.0)))


def rotational_kinetic_energy(p: QuadrotorParams, x: np.ndarray) -> float:
    """E = (I_xx phi_dot^2 + I_yy theta_dot^2 + I_zz psi_dot^2)/2 [J] in the Euler-rate model.

    The coupling terms of eq (3) cancel in dE/dt, so E is constant without
    torques and drag, and non-increasing with drag only.
    """
    return 0.5 * (p.I_xx * x[P] ** 2 + p.I_yy * x[Q] ** 2 + p.I_zz * x[R] ** 2)


class Quadrotor:
    """Quadrotor plant: holds the state and advances it over one control period by RK4.

    ``x`` is a new float array after every :meth:`step`; inside, the RK4 of
    :func:`.integrators.rk4_step` runs on floats (the same stages and the same split of the
    period, :func:`.integrators.zoh_substeps`).
    """

    def __init__(self, params: QuadrotorParams, x0, internal_step_s: float):
        self.params = params
        self.x = np.asarray(x0, dtype=float).copy()
        self.internal_step_s = float(internal_step_s)
        self._c_for, self._c = None, None

    def step(
        self, F_f: float, tau_phi: float, tau_theta: float, tau_psi: float, period_s: float, d_w=None
    ) -> np.ndarray:
        if self._c_for is not self.params:
            self._c_for, self._c = self.params, _quadrotor_constants(self.params)
        dw = (0.0,) * 6 if d_w is None else [float(v) for v in d_w]
        f = _quadrotor_rates(self._c, float(F_f), float(tau_phi), float(tau_theta), float(tau_psi), dw)
        n, h = zoh_substeps(period_s, self.internal_step_s)
        hh, h6 = 0.5 * h, h / 6.0
        x, y, z, phi, the, psi, vx, vy, vz, wf, wt, wp = self.x.tolist()
        for _ in range(n):  # rk4_step, stage by stage; the position and angle stages are the velocities
            a0, a1, a2, a3, a4, a5 = f(phi, the, psi, vx, vy, vz, wf, wt, wp)
            vx2, vy2, vz2 = vx + hh * a0, vy + hh * a1, vz + hh * a2
            wf2, wt2, wp2 = wf + hh * a3, wt + hh * a4, wp + hh * a5
            b0, b1, b2, b3, b4, b5 = f(phi + hh * wf, the + hh * wt, psi + hh * wp, vx2, vy2, vz2, wf2, wt2, wp2)
            vx3, vy3, vz3 = vx + hh * b0, vy + hh * b1, vz + hh * b2
            wf3, wt3, wp3 = wf + hh * b3, wt + hh * b4, wp + hh * b5
            c0, c1, c2, c3, c4, c5 = f(phi + hh * wf2, the + hh * wt2, psi + hh * wp2, vx3, vy3, vz3, wf3, wt3, wp3)
            vx4, vy4, vz4 = vx + h * c0, vy + h * c1, vz + h * c2
            wf4, wt4, wp4 = wf + h * c3, wt + h * c4, wp + h * c5
            d0, d1, d2, d3, d4, d5 = f(phi + h * wf3, the + h * wt3, psi + h * wp3, vx4, vy4, vz4, wf4, wt4, wp4)
            x += h6 * (vx + 2.0 * vx2 + 2.0 * vx3 + vx4)
            y += h6 * (vy + 2.0 * vy2 + 2.0 * vy3 + vy4)
            z += h6 * (vz + 2.0 * vz2 + 2.0 * vz3 + vz4)
            phi += h6 * (wf + 2.0 * wf2 + 2.0 * wf3 + wf4)
            the += h6 * (wt + 2.0 * wt2 + 2.0 * wt3 + wt4)
            psi += h6 * (wp + 2.0 * wp2 + 2.0 * wp3 + wp4)
            vx += h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            vy += h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            vz += h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            wf += h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
            wt += h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
            wp += h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
        self.x = np.array((x, y, z, phi, the, psi, vx, vy, vz, wf, wt, wp))
        return self.x
