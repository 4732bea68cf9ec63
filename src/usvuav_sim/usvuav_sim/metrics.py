"""Performance indexes of eq (60) and the run summary (pure numpy).

MAE = mean |e|, MCI = mean |tau|, MVC = mean |tau(k+1) - tau(k)|, each at the
control sample, on the signal the plant received. Transmissions = number of
changes of the delivered value (a first non-zero value counts as one).
"""
from __future__ import annotations

import math

import numpy as np


def mae(e) -> float:
    e = np.asarray(e, float)
    return float(np.mean(np.abs(e))) if e.size else math.nan


def mci(tau) -> float:
    return mae(tau)


def mvc(tau) -> float:
    tau = np.asarray(tau, float)
    return float(np.mean(np.abs(np.diff(tau)))) if tau.size > 1 else 0.0


def transmissions(tau) -> int:
    tau = np.asarray(tau, float)
    if tau.size == 0:
        return 0
    return int(np.count_nonzero(np.diff(np.concatenate([[0.0], tau]))))


def wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def usv_errors(ship_xy_psi: np.ndarray, lvs_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """z_se (eq 16) and psi_e = psi_s - psi_sd (eq 30) per sample."""
    d = lvs_xy[:, :2] - ship_xy_psi[:, :2]
    z_se = np.hypot(d[:, 0], d[:, 1])
    psi_sd = np.arctan2(d[:, 1], d[:, 0])
    return z_se, wrap(ship_xy_psi[:, 2] - psi_sd)


def usv_metrics(ship: np.ndarray, lvs: np.ndarray, cmd: np.ndarray, end_point, completion_radius: float,
                guidance_finished: bool, lost_commands: int) -> dict:
    """The `usv` block of metrics.json. ship: [x, y, psi] per step; lvs: [x, y, psi];
    cmd: delivered [tau_u, tau_r] per step."""
    z_se, psi_e = usv_errors(ship, lvs)
    end_dist = float(math.hypot(ship[-1, 0] - end_point[0], ship[-1, 1] - end_point[1])) if len(ship) else math.inf
    n = len(cmd)
    tx_u, tx_r = transmissions(cmd[:, 0]), transmissions(cmd[:, 1])
    return {
        "mae_z_se_m": mae(z_se),
        "mae_psi_e_deg": math.degrees(mae(psi_e)),
        "mci_tau_u": mci(cmd[:, 0]), "mci_tau_r": mci(cmd[:, 1]),
        "mvc_tau_u": mvc(cmd[:, 0]), "mvc_tau_r": mvc(cmd[:, 1]),
        "transmissions_tau_u": tx_u, "transmissions_tau_r": tx_r,
        "transmission_fraction_tau_u": tx_u / n if n else 0.0,
        "transmission_fraction_tau_r": tx_r / n if n else 0.0,
        "lost_commands": int(lost_commands),
        "end_distance_m": end_dist,
        "path_completed": bool(guidance_finished and end_dist <= completion_radius),
    }
