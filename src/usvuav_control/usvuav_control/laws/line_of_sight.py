"""The line of sight from the ship to its virtual leader, the LVS (Section 3.1, eq 16-17, 30, 32):
the guidance geometry every ship law here steers by, so that two laws differ in their control, not in
what they follow.

- z_se = |p_sl - p_s| (eq 16) and psi_sd = atan2(y_sl - y_s, x_sl - x_s), the line-of-sight angle,
  with psi_se = psi_s - psi_sd (eq 30);
- omega: the LVS's speed along the line of sight plus the ship's sway contribution (eq 17's
  z_se_dot = omega - u cos(psi_se); our reading of the garbled omega);
- psi_sd_dot: the rate of the line of sight from the relative velocity.
The sway velocity enters both through a low-pass (wave filtering, docs/equations.md): at short range
the line of sight turns the sway's wave-frequency jitter into yaw-rate demands.
"""

from __future__ import annotations

import math

from usvuav_guidance.lvs import desired_heading, wrap_angle


class SwayFilter:
    """v through a first-order low-pass of time constant ``tau`` [s] (0: none), exact for v held over dt
    (the sway's wave filter; the LOS-PID low-passes its rate reference with it too)."""

    def __init__(self, tau: float):
        self.tau = float(tau)
        self.reset()

    def reset(self) -> None:
        self.v_f = None  # the low-passed sway velocity [m/s]
        self._dt, self._gain = None, 1.0

    def __call__(self, v: float, dt: float) -> float:
        if self.v_f is None or self.tau <= 0.0:
            self.v_f = v
            return v
        if dt != self._dt:
            self._dt, self._gain = dt, 1.0 - math.exp(-dt / self.tau)
        self.v_f += (v - self.v_f) * self._gain
        return self.v_f


def line_of_sight(x: float, y: float, psi: float, u: float, v_f: float, ref) -> tuple:
    """(dx, dy, z_se, psi_sd, psi_se, omega, psi_sd_dot) of the ship at (x, y, psi) with surge u and
    filtered sway v_f [m/s] behind the LVS ``ref`` (x, y, psi, u of ``LvsState``): SI, radians."""
    cos, sin = math.cos, math.sin
    dx, dy = ref.x - x, ref.y - y
    z_se = math.hypot(dx, dy)  # eq (16): z_se = sqrt(x_se^2 + y_se^2)
    psi_sd = desired_heading(ref.x, ref.y, x, y)
    psi_se = wrap_angle(psi - psi_sd)  # eq (30)
    omega = ref.u * cos(ref.psi - psi_sd) + v_f * sin(psi_se)  # eq (17)
    # psi_sd_dot: rate of the line-of-sight angle from the relative velocity
    c_psi, s_psi = cos(psi), sin(psi)
    vx_s = u * c_psi - v_f * s_psi
    vy_s = u * s_psi + v_f * c_psi
    dvx = ref.u * cos(ref.psi) - vx_s
    dvy = ref.u * sin(ref.psi) - vy_s
    psi_sd_dot = (dx * dvy - dy * dvx) / max(z_se * z_se, 1e-6)
    return dx, dy, z_se, psi_sd, psi_se, omega, psi_sd_dot
