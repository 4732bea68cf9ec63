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


def transmissions(tau, before: float = 0.0) -> int:
    """Changes of the delivered value; ``before`` is the value held before the first sample (0 at the
    start of a run, the last value before it for a part of one)."""
    tau = np.asarray(tau, float)
    if tau.size == 0:
        return 0
    return int(np.count_nonzero(np.diff(np.concatenate([[before], tau]))))


def wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def flip_backs(tau, window: int = 10, before: float | None = None) -> int:
    """Changes of the delivered value undone within ``window`` samples: a change at k (q_k != q_(k-1))
    counts when q returns to q_(k-1) at some k < j <= k + window (a quantizer flip-flopping
    between two levels around a steady command). ``before``: the value held before the first
    sample (a part of a run), so a change at its first sample counts too."""
    q = np.asarray(tau, float)
    if before is not None and q.size:
        return flip_backs(np.concatenate([[before], q]), window)
    n = 0
    for k in np.flatnonzero(np.diff(q)) + 1:
        if np.any(q[k + 1 : k + 1 + window] == q[k - 1]):
            n += 1
    return n


def saturated_steps(raw, limit: float) -> int:
    """Samples at which a controller output sits at its actuator limit (the controller clips to it)."""
    raw = np.asarray(raw, float)
    return int(np.count_nonzero(np.abs(raw) >= limit * (1.0 - 1e-12)))


def usv_errors(ship_xy_psi: np.ndarray, lvs_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """z_se (eq 16) and psi_e = psi_s - psi_sd (eq 30, against the line of sight) per sample."""
    d = lvs_xy[:, :2] - ship_xy_psi[:, :2]
    z_se = np.hypot(d[:, 0], d[:, 1])
    psi_sd = np.arctan2(d[:, 1], d[:, 0])
    return z_se, wrap(ship_xy_psi[:, 2] - psi_sd)


USV_CHANNELS = ("tau_u", "tau_r")


def usv_table1(
    ship: np.ndarray, lvs: np.ndarray, cmd: np.ndarray, before=(0.0, 0.0), raw=None, limits=None, surge=None
) -> dict:
    """The eq (60) indexes of Table 1, the link's traffic and (given raw, limits, surge) the
    actuator and reversal checks over the samples given; ``before``: the delivered [tau_u, tau_r]
    held before the first sample (0 at the start of a run).

    psi_e is against the line of sight psi_sd (eq 30, what the heading loop regulates);
    psi_e_lvs against the LVS heading psi_sl (eq 17's psi_se = psi_s - psi_sl)."""
    z_se, psi_e = usv_errors(ship, lvs)
    n = len(cmd)
    out = {
        "mae_z_se_m": mae(z_se),
        "mae_psi_e_deg": math.degrees(mae(psi_e)),
        "mae_psi_e_lvs_deg": math.degrees(mae(wrap(ship[:, 2] - lvs[:, 2]))),
    }
    for i, ch in enumerate(USV_CHANNELS):
        tx = transmissions(cmd[:, i], before[i])
        out[f"mci_{ch}"] = mci(cmd[:, i])
        out[f"mvc_{ch}"] = mvc(cmd[:, i])
        out[f"transmissions_{ch}"] = tx
        out[f"transmission_fraction_{ch}"] = tx / n if n else 0.0
        out[f"flip_backs_{ch}"] = flip_backs(cmd[:, i], before=before[i])
    if raw is not None and limits is not None:
        out["saturated_steps"] = {
            ch: saturated_steps(raw[:, i], lim) for i, (ch, lim) in enumerate(zip(USV_CHANNELS, limits))
        }
        out["max_abs_raw"] = {
            ch: float(np.max(np.abs(raw[:, i]))) if len(raw) else 0.0 for i, ch in enumerate(USV_CHANNELS)
        }
    if surge is not None:
        out["min_surge_mps"] = float(np.min(surge)) if len(surge) else math.nan
    return out


def usv_metrics(
    ship: np.ndarray,
    lvs: np.ndarray,
    cmd: np.ndarray,
    end_point,
    completion_radius: float,
    guidance_finished: bool,
    lost_commands: int,
    *,
    t=None,
    t_settle: float = 0.0,
    raw=None,
    limits=None,
    surge=None,
) -> dict:
    """The `usv` block of metrics.json. ship: [x, y, psi] per step; lvs: [x, y, psi];
    cmd: delivered [tau_u, tau_r] per step; t: the steps' times [s] (for the ``settled`` block,
    t >= t_settle, with the same keys as the whole run's indexes); raw: the controller's
    [tau_u, tau_r] (with ``limits`` (tau_u_max, tau_r_max): ``saturated_steps``, ``max_abs_raw``);
    surge: u per step [m/s] (``min_surge_mps``: a reversal shows below 0)."""
    end_dist = float(math.hypot(ship[-1, 0] - end_point[0], ship[-1, 1] - end_point[1])) if len(ship) else math.inf
    out = usv_table1(ship, lvs, cmd, raw=raw, limits=limits, surge=surge)
    if t is not None:
        keep = np.asarray(t, float) >= t_settle
        k0 = int(np.argmax(keep)) if keep.any() else len(keep)
        before = tuple(cmd[k0 - 1]) if 0 < k0 <= len(cmd) else (0.0, 0.0)
        out["settled"] = dict(
            usv_table1(
                ship[keep],
                lvs[keep],
                cmd[keep],
                before,
                raw[keep] if raw is not None else None,
                limits,
                surge[keep] if surge is not None else None,
            ),
            t_settle_s=float(t_settle),
            steps=int(np.count_nonzero(keep)),
        )
    out.update(
        {
            "lost_commands": int(lost_commands),
            "end_distance_m": end_dist,
            "path_completed": bool(guidance_finished and end_dist <= completion_radius),
        }
    )
    return out


def adaptation_block(samples: dict, steps: int) -> dict:
    """Per channel and estimate: the fraction of the controller's samples at which its projection
    was active, and the estimate's first, last, lowest and highest value.

    ``samples``: {channel: {estimate: (values over time, at-bound count at the end)}}."""
    out = {}
    for ch, ests in samples.items():
        out[ch] = {}
        for name, (values, at_bound) in ests.items():
            v = np.asarray(values, float)
            out[ch][name] = {
                "at_bound_fraction": at_bound / steps if steps else 0.0,
                "initial": float(v[0]) if v.size else math.nan,
                "final": float(v[-1]) if v.size else math.nan,
                "min": float(v.min()) if v.size else math.nan,
                "max": float(v.max()) if v.size else math.nan,
            }
    return out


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


def uav_metrics(
    uav: np.ndarray, lva: np.ndarray, psi_ref: np.ndarray, cmd: np.ndarray, usv_xy_end, phase_times: dict
) -> dict:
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
        if len(uav)
        else math.nan,
        "phase_times_s": dict(phase_times),
    }
    n = len(cmd)
    for i, ch in enumerate(UAV_CHANNELS):
        out[f"mci_{ch}"] = mci(cmd[:, i])
        out[f"mvc_{ch}"] = mvc(cmd[:, i])
        out[f"transmissions_{ch}"] = transmissions(cmd[:, i])
        out[f"transmission_fraction_{ch}"] = out[f"transmissions_{ch}"] / n if n else 0.0
        out[f"flip_backs_{ch}"] = flip_backs(cmd[:, i])
    return out
