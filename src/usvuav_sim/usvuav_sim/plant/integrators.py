"""Fixed-step integrators shared by the plant models (pure numpy, no ROS).

:func:`rk4_step` and :func:`integrate_zoh` work on any array derivative. The plant
models (``Ship.step``, ``Quadrotor.step``) run the same classical RK4 written out on
floats (numpy's per-call overhead dominates on 6 and 12 elements), with the period
split by :func:`zoh_substeps`, so both paths take the same steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

Derivative = Callable[[np.ndarray], np.ndarray]


def zoh_substeps(period: float, h_max: float) -> tuple[int, float]:
    """``(n, h)``: the ``ceil(period / h_max)`` equal steps of length ``h = period / n`` that
    split one control period, so the internal step never exceeds ``h_max`` and always divides it."""
    n = max(1, int(math.ceil(period / h_max - 1e-9)))
    return n, period / n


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
    n, h = zoh_substeps(period, h_max)
    for _ in range(n):
        x = rk4_step(f, x, h)
    return x
