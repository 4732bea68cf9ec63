"""The ship's tracking errors every ship law is judged by, whatever errors the law itself uses:
z_se (eq 16), psi_se against the line of sight to the LVS (eq 30) and psi_s - psi_sl (eq 17)."""

from __future__ import annotations

import math

from usvuav_guidance.lvs import desired_heading, wrap_angle


def ship_errors(x: float, y: float, psi: float, x_sl: float, y_sl: float, psi_sl: float) -> tuple[float, float, float]:
    """(z_se [m], psi_se [rad], psi_e [rad]) of the ship at (x, y, psi) behind the LVS at (x_sl, y_sl, psi_sl):
    the /usv/errors message (metrics.json's are computed from the bag with ``analysis.metrics``)."""
    z_se = math.hypot(x_sl - x, y_sl - y)  # eq (16)
    psi_se = wrap_angle(psi - desired_heading(x_sl, y_sl, x, y))  # eq (30)
    return z_se, psi_se, math.remainder(psi - psi_sl, math.tau)  # eq (17): psi_s - psi_sl
