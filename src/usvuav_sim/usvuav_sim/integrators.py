"""Fixed-step integrators shared by the plant models (pure numpy, no ROS)."""
from __future__ import annotations

from typing import Callable

import numpy as np

Derivative = Callable[[np.ndarray], np.ndarray]


def rk4_step(f: Derivative, x: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge-Kutta 4 step of ``x' = f(x)`` with step ``h`` [s]."""
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def integrate_zoh(f: Derivative, x: np.ndarray, period: float, h_max: float) -> np.ndarray:
    """Integrate over one control ``period`` with the input held (zero-order hold).

    The period is split into ``ceil(period / h_max)`` equal RK4 steps so the
    internal step never exceeds ``h_max`` and always divides the period.
    """
    n = max(1, int(np.ceil(period / h_max - 1e-9)))
    h = period / n
    for _ in range(n):
        x = rk4_step(f, x, h)
    return x
