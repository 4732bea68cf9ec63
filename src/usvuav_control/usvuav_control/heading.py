"""psi_ad of eq (15): the UAV's heading reference, one rule for the controller node, the ROS-free
closed loop and the metrics (scalar and per-sample forms)."""

from __future__ import annotations

import math

import numpy as np

from usvuav_guidance.lvs import desired_heading


def heading_reference(x_al: float, y_al: float, psi_al: float, x_a: float, y_a: float, los_distance: float) -> float:
    """The line of sight from the UAV (x_a, y_a) to the LVA (eq 15) while the UAV is farther than
    ``los_distance`` from it; closer, the line of sight is ill-defined and the LVA's own heading
    psi_al is used [rad]."""
    if math.hypot(x_al - x_a, y_al - y_a) > los_distance:
        return desired_heading(x_al, y_al, x_a, y_a)
    return psi_al


def heading_references(lva: np.ndarray, uav_xy: np.ndarray, los_distance: float | None) -> np.ndarray:
    """:func:`heading_reference` per sample; ``lva``: rows [x_al, y_al, z_al, psi_al], ``uav_xy``:
    rows [x_a, y_a]. Without a distance the LVA heading is used throughout."""
    lva = np.asarray(lva, float)
    if los_distance is None:
        return lva[:, 3].copy()
    dx, dy = lva[:, 0] - uav_xy[:, 0], lva[:, 1] - uav_xy[:, 1]
    return np.where(np.hypot(dx, dy) > los_distance, np.arctan2(dy, dx), lva[:, 3])
