"""Rotations between the map frame and a body frame (ZYX Euler: yaw psi, pitch theta, roll phi),
pure math (REP-103: body x forward, y left, z up; map x east, y north, z up)."""

from __future__ import annotations

import math


def euler_to_quaternion(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of R = Rz(psi) Ry(theta) Rx(phi)."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def quaternion_to_euler(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """(phi, theta, psi) of a unit quaternion, ZYX convention."""
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    theta = math.asin(s)
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def rotation(phi: float, theta: float, psi: float) -> tuple:
    """R mapping body-frame vectors to the map frame, as three rows."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return (
        (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
        (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
        (-st, ct * sf, ct * cf),
    )


def body_to_map(phi: float, theta: float, psi: float, v) -> tuple[float, float, float]:
    """R v: a body-frame vector in the map frame."""
    a, b, c = v
    return tuple(r0 * a + r1 * b + r2 * c for r0, r1, r2 in rotation(phi, theta, psi))


def map_to_body(phi: float, theta: float, psi: float, v) -> tuple[float, float, float]:
    """R^T v: a map-frame vector in the body frame."""
    a, b, c = v
    r = rotation(phi, theta, psi)
    return tuple(r[0][i] * a + r[1][i] * b + r[2][i] * c for i in range(3))


def euler_rates_to_body_rates(phi, theta, dphi, dtheta, dpsi) -> tuple[float, float, float]:
    """Body angular velocity (p, q, r) from Euler-angle rates."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    return (dphi - dpsi * st, dtheta * cf + dpsi * sf * ct, -dtheta * sf + dpsi * cf * ct)


def body_rates_to_euler_rates(phi, theta, p, q, r) -> tuple[float, float, float]:
    """Euler-angle rates from the body angular velocity (singular at theta = +-90 deg)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return (p + (q * sf + r * cf) * tt, q * cf - r * sf, (q * sf + r * cf) / ct)
