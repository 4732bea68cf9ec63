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


UAV_CHANNELS = ("f_f", "tau_phi", "tau_theta", "tau_psi")


def tilt_deg(phi, theta) -> np.ndarray:
    """Angle between the body z axis and the vertical [deg]."""
    return np.degrees(np.arccos(np.clip(np.cos(phi) * np.cos(theta), -1.0, 1.0)))


def phase_start_times(samples) -> dict:
    """{phase: time it began} from (t, phase) samples in time order; a phase entered a
    second time is recorded as "<phase>_again" (the accompany after the rendezvous)."""
    out, prev = {}, None
    for t, ph in samples:
        if ph != prev:
            key = ph if ph not in out else f"{ph}_again"
            out.setdefault(key, float(t))
            prev = ph
    return out


def uav_metrics(uav: np.ndarray, lva: np.ndarray, psi_ref: np.ndarray, cmd: np.ndarray,
                usv_xy_end, phase_times: dict) -> dict:
    """The `uav` block of metrics.json.

    uav: [x, y, z, phi, theta, psi] per step; lva: [x, y, z, psi_al]; psi_ref: the heading
    reference the controller used; cmd: delivered [F_f, tau_phi, tau_theta, tau_psi]."""
    out = {
        "mae_x_ae_m": mae(uav[:, 0] - lva[:, 0]),
        "mae_y_ae_m": mae(uav[:, 1] - lva[:, 1]),
        "mae_z_ae_m": mae(uav[:, 2] - lva[:, 2]),
        "mae_psi_ae_deg": math.degrees(mae(wrap(uav[:, 5] - psi_ref))),
        "max_tilt_deg": float(np.max(tilt_deg(uav[:, 3], uav[:, 4]))) if len(uav) else math.nan,
        "rendezvous_distance_m": float(math.hypot(uav[-1, 0] - usv_xy_end[0], uav[-1, 1] - usv_xy_end[1]))
        if len(uav) else math.nan,
        "phase_times_s": dict(phase_times),
    }
    n = len(cmd)
    for i, ch in enumerate(UAV_CHANNELS):
        out[f"mci_{ch}"] = mci(cmd[:, i])
        out[f"mvc_{ch}"] = mvc(cmd[:, i])
        out[f"transmissions_{ch}"] = transmissions(cmd[:, i])
        out[f"transmission_fraction_{ch}"] = out[f"transmissions_{ch}"] / n if n else 0.0
    return out
