"""A run's metrics.json from its bag: the one place that reads a run back (the launcher, the
single-process mode, campaigns and the report all call it) and the one that writes metrics.json."""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from usvuav_control.heading import heading_references
from usvuav_sim.analysis.metrics import (UAV_CHANNELS, USV_CHANNELS, adaptation_block, phase_start_times,
                                         saturated_steps, uav_metrics, usv_metrics)
from usvuav_sim.bag import reader as bagio


@dataclass
class Run:
    """One run: its metrics and the arrays the figures need (times in s, SI units, angles in rad)."""
    path: Path
    label: str = ""
    scheme: str | None = None
    metrics: dict = field(default_factory=dict)
    metrics_source: str = ""
    cfg: dict | None = None
    notes: list = field(default_factory=list)
    # ship, on the steps that have pose, reference and delivered command (as the launcher aligns)
    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ship: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    lvs: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    cmd: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    z_se: np.ndarray = field(default_factory=lambda: np.zeros(0))
    psi_e: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lvs_all: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    t_raw: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cmd_raw: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    uav: dict | None = None  # t, uav, lva, psi_ref, cmd, t_raw, cmd_raw, phases

    @property
    def usv(self) -> dict:
        return self.metrics.get("usv", {})


def align(t_key: np.ndarray, *t_others: np.ndarray) -> tuple[list, list]:
    """Indexes of the stamps of ``t_key`` found in every ``t_others``, and the matching indexes in
    each of them (the one alignment of a run's samples by stamp)."""
    maps = [dict(zip(t.tolist(), range(len(t)))) for t in t_others]
    keys = t_key.tolist()
    steps = [i for i, t in enumerate(keys) if all(t in m for m in maps)]
    return steps, [[m[keys[i]] for i in steps] for m in maps]


def align_by_stamp(*series):
    """Rows of each (stamps, array) series at the stamps all of them have, in the first's order."""
    steps, others = align(series[0][0], *(t for t, _ in series[1:]))
    out = [series[0][1][steps]]
    for (_, a), ix in zip(series[1:], others):
        out.append(a[ix].reshape(len(steps), *a.shape[1:]))
    return out


def compute_metrics(run_dir: Path, cfg: dict) -> dict:
    """metrics.json content from the run's bag."""
    from usvuav_msgs_py import topics as T

    data = bagio.read_bag(run_dir / "bag", decoded=True)
    ns = cfg.get("_namespace", "")
    data = {k[len(ns):] if ns and k.startswith(ns + "/") else k: v for k, v in data.items()}
    if T.resolve(T.USV_POSE) not in data:
        return {"steps": 0, "sim_time_s": 0.0}
    t_pose, ship = bagio.poses(data[T.resolve(T.USV_POSE)])
    t_tw, twist = bagio.twists(data.get(T.resolve(T.USV_TWIST), []))
    t_ref, lvs = bagio.poses(data.get(T.resolve(T.USV_REF_POSE), []))
    t_cmd, cmd = bagio.wrenches(data.get(T.resolve(T.USV_CMD), []))
    t_raw, raw = bagio.wrenches(data.get(T.resolve(T.USV_CMD_RAW), []))
    # align on the steps that have the ship state, its reference and the delivered and raw commands
    t_k, ship_k, tw_k, lvs_k, cmd_k, raw_k = align_by_stamp(
        (t_pose, t_pose), (t_pose, ship), (t_tw, twist), (t_ref, lvs), (t_cmd, cmd), (t_raw, raw))
    plant_diag = bagio.diagnostics(data.get(T.resolve(T.DIAGNOSTICS), []), "plant")
    status = bagio.diagnostics(data.get(T.resolve(T.GUIDANCE_STATUS), []), "guidance")
    last_plant = plant_diag[-1][1] if plant_diag else {}
    finished = any(v.get("finished") == "True" for t, v in status if t <= (t_pose[-1] if len(t_pose) else 0))
    g, c = cfg["guidance"], cfg["usv_controller"]
    end = (g["usv.waypoints_x"][-1], g["usv.waypoints_y"][-1]) if g["usv.mode"] == "waypoints" else \
        tuple(lvs[-1, :2]) if len(lvs) else (math.nan, math.nan)
    usv = usv_metrics(ship_k, lvs_k, cmd_k, end, cfg["plant"]["usv.completion_radius_m"], finished,
                      int(last_plant.get("lost_commands", 0)), t=t_k / 1e9, t_settle=cfg["plant"]["t_settle_s"],
                      raw=raw_k, limits=(c["tau_u_max"], c["tau_r_max"]), surge=tw_k[:, 0])
    diag = data.get(T.resolve(T.DIAGNOSTICS), [])
    usv["adaptation"] = controller_adaptation(diag, "usv_controller")
    link = bagio.diagnostics(diag, "quantizer_channel")
    last_link = link[-1][1] if link else {}
    usv["link"] = link_block(last_link, USV_CHANNELS, cfg["quantizer_channel"], "usv")
    out = {"steps": len(t_pose), "sim_time_s": float(t_pose[-1]) / 1e9 if len(t_pose) else 0.0, "usv": usv,
           "rejected_messages": hygiene_block(diag)}
    if last_plant.get("stalled"):  # the plant's stall watchdog stopped the run (exit code 5)
        out.update(aborted=True, reason=f"stalled: {last_plant['stalled']}")
    if cfg["plant"]["uav_enabled"] and T.resolve(T.UAV_POSE) in data:
        out["uav"] = uav_block(data, cfg, ship_k, status)
    return out


def controller_adaptation(diag_msgs, node: str) -> dict:
    """metrics.json's ``adaptation`` block of a controller from its law's states on /diagnostics:
    every ``<channel>.<state>`` value with its ``.at_bound`` count, and ``samples``, in the order the
    law publishes them (``usvuav_control.interfaces``: the fuzzy laws' hat-lambda, hat-Gamma and
    W^T phi, a PID's integrators)."""
    series = [v for _, v in bagio.diagnostics(diag_msgs, node) if "samples" in v]
    if not series:
        return {}
    last = series[-1]
    steps = int(float(last["samples"]))
    samples: dict = {}
    for key in last:
        if key.count(".") == 1 and f"{key}.at_bound" in last:
            ch, name = key.split(".")
            samples.setdefault(ch, {})[name] = ([float(v[key]) for v in series if key in v],
                                                int(float(last[f"{key}.at_bound"])))
    return adaptation_block(samples, steps)


def hygiene_block(diag_msgs) -> dict:
    """Messages each node dropped (non-finite, stale or far-future stamp, wrong frame), from the
    last counts it published on /diagnostics."""
    from usvuav_msgs_py.hygiene import Hygiene

    out = {}
    for node in ("plant", "guidance", "usv_controller", "uav_controller", "quantizer_channel"):
        d = bagio.diagnostics(diag_msgs, node)
        if d:
            out[node] = {k: int(d[-1][1].get(k, 0)) for k in Hygiene.KINDS}
    return out


def link_block(diag: dict, channels, qcfg: dict, vehicle: str) -> dict:
    """Per channel: commands delivered, dropped and late through the link, from its last
    statistics on /diagnostics; plus the outage windows configured."""
    out = {ch: {k: int(diag.get(f"{k}_{ch}", 0)) for k in ("delivered", "dropped", "late", "outage_steps")}
           for ch in channels}
    out["outages_s"] = [list(w) for w in zip(qcfg[f"{vehicle}.faults.outage_start_s"],
                                             qcfg[f"{vehicle}.faults.outage_end_s"])]
    out["loss_probability"] = qcfg[f"{vehicle}.faults.loss_probability"]
    return out


def uav_block(data: dict, cfg: dict, ship_k: np.ndarray, status) -> dict:
    from usvuav_msgs_py import topics as T

    t_a, uav = bagio.poses3d(data[T.resolve(T.UAV_POSE)])
    t_l, lva = bagio.poses3d(data.get(T.resolve(T.UAV_REF_POSE), []))
    t_c, cmd = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD), []))
    t_r, raw = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD_RAW), []))
    uav_k, lva_k, cmd_k, raw_k = align_by_stamp((t_a, uav), (t_l, lva), (t_c, cmd), (t_r, raw))
    lva_k = lva_k[:, [0, 1, 2, 5]]
    los = cfg["uav_controller"]["psi_los_distance_m"]
    psi_ref = heading_references(lva_k, uav_k[:, :2], los)
    phase_times = phase_start_times([(t / 1e9, v["phase"]) for t, v in status if "phase" in v])
    out = uav_metrics(uav_k, lva_k, psi_ref, cmd_k, ship_k[-1, :2] if len(ship_k) else (math.nan, math.nan),
                      phase_times)
    link = bagio.diagnostics(data.get(T.resolve(T.DIAGNOSTICS), []), "quantizer_channel")
    out["link"] = link_block(link[-1][1] if link else {}, UAV_CHANNELS, cfg["quantizer_channel"], "uav")
    c = cfg["uav_controller"]
    out["saturated_steps"] = {"f_f": int(np.count_nonzero((raw_k[:, 0] >= c["F_max"] * (1 - 1e-12))
                                                          | (raw_k[:, 0] <= c["F_min"]))),
                              **{ch: saturated_steps(raw_k[:, i], c[f"{ch}_max"])
                                 for i, ch in enumerate(UAV_CHANNELS[1:], start=1)}}
    out["adaptation"] = controller_adaptation(data.get(T.resolve(T.DIAGNOSTICS), []), "uav_controller")
    return out


def cfg_get(cfg: dict | None, node: str, key: str, default=None):
    """One parameter of a run's configuration ({node: {key: value}}), ``default`` when it is absent."""
    return (cfg or {}).get(node, {}).get(key, default)


def json_default(o):
    """json.dumps ``default`` for numpy scalars."""
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def write_metrics(run_dir: Path, metrics: dict) -> Path:
    """Write ``run_dir/metrics.json`` atomically (a reader never sees half a file)."""
    path = Path(run_dir) / "metrics.json"
    tmp = path.with_name(f".metrics.json.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(metrics, indent=2, default=json_default) + "\n")
    os.replace(tmp, path)
    return path


def run_fields(scenario: str, cfg: dict, scheme: str | None = None, **fields) -> dict:
    """The fields every metrics.json starts with: scenario, scheme (``scheme``, the one the run was
    started with, else the known scheme the configuration is: ``schemes.scheme_of``), seed, the
    laws and links the run used (their registered names), then ``fields``."""
    from usvuav_msgs_py.schemes import scheme_of

    return {"scenario": scenario, "scheme": scheme or scheme_of(cfg), "seed": cfg["plant"]["seed"],
            **implementations(cfg), **fields}


def implementations(cfg: dict) -> dict:
    """{"laws": {vehicle: law}, "links": {channel: link}} of the vehicles that take part."""
    uav = cfg["plant"]["uav_enabled"]
    q = cfg["quantizer_channel"]
    laws = {"usv": cfg["usv_controller"]["law"], **({"uav": cfg["uav_controller"]["law"]} if uav else {})}
    return {"laws": laws, "links": {ch: q[f"{ch}.mode"] for ch in USV_CHANNELS + (UAV_CHANNELS if uav else ())}}


def finish_metrics(run_dir: Path, cfg: dict, metrics: dict) -> dict:
    """``metrics`` (the run's own fields: scenario, scheme, seed, aborted, reason, ...) completed with
    what the bag gives (:func:`compute_metrics`) and written; a bag that cannot be read aborts it."""
    try:
        metrics.update(compute_metrics(run_dir, cfg))
    except Exception as e:  # a bag that cannot be read is itself a result to report
        metrics["aborted"] = True
        metrics["reason"] = (metrics["reason"] + "; " if metrics.get("reason") else "") + f"bag unreadable: {e}"
    write_metrics(run_dir, metrics)
    return metrics
