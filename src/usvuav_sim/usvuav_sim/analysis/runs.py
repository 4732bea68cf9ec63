"""A run read back from its bag (``read_run_data``: the one reader, every caller aligns the samples the
same way) and its metrics.json (``compute_metrics``, for the launcher, the single-process mode,
campaigns and the report; the one place that writes metrics.json)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from usvuav_control.heading import heading_references
from usvuav_sim.analysis.metrics import (
    UAV_CHANNELS,
    USV_CHANNELS,
    adaptation_block,
    phase_start_times,
    saturated_steps,
    uav_metrics,
    usv_metrics,
)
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


@dataclass
class RunData:
    """A run's bag read back: the one reader of a run (``compute_metrics`` and
    ``analysis.loading.load_run`` both start from it). Each series is (stamps [ns], values) as the
    bag has it, without copies of a message (the free run's start sends some again); :meth:`aligned`
    gives the rows of several at the stamps all of them have (the one alignment of a run's samples).
    SI units, angles in radians."""

    steps: int  # the ship states the plant published
    t_end_ns: int
    series: dict  # pose [x, y, psi], twist [u, v, r], ref [x_sl, y_sl, psi_sl], cmd, raw [tau_u, tau_r];
    # uav_pose [x, y, z, phi, theta, psi], uav_ref (the LVA's, same layout), uav_cmd, uav_raw [F_f, 3 moments]
    diag: list  # the /diagnostics messages, decoded
    status: list  # the guidance's (t, {key: value})

    def aligned(self, *names: str) -> list:
        """[stamps, values of each of ``names``] at the stamps every one of them has, in the first's order."""
        first = self.series[names[0]]
        return align_by_stamp((first[0], first[0]), *(self.series[n] for n in names))

    def has(self, name: str) -> bool:
        return len(self.series.get(name, ((), ()))[0]) > 0


_SERIES = (
    ("pose", "USV_POSE", "poses"),
    ("twist", "USV_TWIST", "twists"),
    ("ref", "USV_REF_POSE", "poses"),
    ("cmd", "USV_CMD", "wrenches"),
    ("raw", "USV_CMD_RAW", "wrenches"),
    ("uav_pose", "UAV_POSE", "poses3d"),
    ("uav_ref", "UAV_REF_POSE", "poses3d"),
    ("uav_cmd", "UAV_CMD", "uav_wrenches"),
    ("uav_raw", "UAV_CMD_RAW", "uav_wrenches"),
)


_last_read: tuple = (None, None)  # (key, RunData): the launcher's metrics and its report read one bag once


def _bag_key(bag: Path, namespace: str) -> tuple:
    """The bag's files as they are now (name, inode, size, mtime, ctime): a bag written again, or
    another copied over it, reads again."""
    stats = ((f.name, f.stat()) for f in Path(bag).iterdir() if f.is_file())
    files = sorted((n, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns) for n, st in stats)
    return str(Path(bag).resolve()), namespace, tuple(files)


def read_run_data(bag: Path, namespace: str = "") -> RunData | None:
    """The bag at ``bag`` read back (:class:`RunData`); None when it holds no ship pose. ``namespace``
    "" takes the one the bag's topics are under, if any (a run of ``run.sh --namespace NS``). The
    last bag read is kept, its arrays read-only: a second read of the same files is free."""
    global _last_read
    key = _bag_key(bag, namespace) if Path(bag).is_dir() else None
    if key is not None and _last_read[0] == key:
        return _last_read[1]
    d = _read_run_data(bag, namespace)
    _last_read = (key, d)
    return d


def _series_without_copies(stamps: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The series without the copies of a message already in it (same stamp, same values), read-only.
    A free run's plant sends its state of t = 0, and the guidance its first references, again until
    the first commands are in: copies, as many as that start took of wall time, which would weigh
    t = 0 in every mean over the steps. Anything else is kept as the bag has it."""
    if len(stamps) > 1 and np.any(np.diff(stamps) <= 0):
        seen: dict = {}
        keep = []
        for i, t in enumerate(stamps.tolist()):
            j = seen.setdefault(t, i)
            if j == i or not np.array_equal(values[i], values[j]):
                keep.append(i)
        stamps, values = stamps[keep], values[keep]
    stamps.setflags(write=False)
    values.setflags(write=False)
    return stamps, values


def _without_copies(status: list) -> list:
    """The guidance's (t, values) without a copy of an earlier one (its first references, sent again
    at the free run's start)."""
    out, seen = [], set()
    for t, v in status:
        key = (t, tuple(sorted(v.items())))
        if key not in seen:
            seen.add(key)
            out.append((t, v))
    return out


def _read_run_data(bag: Path, namespace: str) -> RunData | None:
    from usvuav_msgs_py import topics as T

    data = bagio.read_bag(bag, decoded=True)
    pose = T.resolve(T.USV_POSE)
    ns = namespace
    if not ns and pose not in data:
        under = [k[: -len(pose)] for k in data if k.endswith(pose)]
        ns = under[0] if len(under) == 1 else ""
    data = {k[len(ns) :] if ns and k.startswith(ns + "/") else k: v for k, v in data.items()}
    if pose not in data:
        return None
    series = {
        name: _series_without_copies(*getattr(bagio, reader)(data.get(T.resolve(getattr(T, topic)), [])))
        for name, topic, reader in _SERIES
    }
    t_pose = series["pose"][0]
    return RunData(
        steps=len(t_pose),
        t_end_ns=int(t_pose[-1]) if len(t_pose) else 0,
        series=series,
        diag=data.get(T.resolve(T.DIAGNOSTICS), []),
        status=_without_copies(bagio.diagnostics(data.get(T.resolve(T.GUIDANCE_STATUS), []), "guidance")),
    )


def compute_metrics(run_dir: Path, cfg: dict) -> dict:
    """metrics.json content from the run's bag."""
    d = read_run_data(Path(run_dir) / "bag", cfg.get("_namespace", ""))
    if d is None:
        return {"steps": 0, "sim_time_s": 0.0}
    plant_diag = bagio.diagnostics(d.diag, "plant")
    last_plant = plant_diag[-1][1] if plant_diag else {}
    finished = any(v.get("finished") == "True" for t, v in d.status if t <= d.t_end_ns)
    g, c = cfg["guidance"], cfg["usv_controller"]
    lvs_all = d.series["ref"][1]
    from usvuav_msgs_py.params import path_of

    end = path_of(g).end_point(g)  # the path's own end, else the LVS's last point
    if end is None:
        end = tuple(lvs_all[-1, :2]) if len(lvs_all) else (math.nan, math.nan)
    # the steps that have the ship state, its reference and the delivered and raw commands
    t_k, ship_k, tw_k, lvs_k, cmd_k, raw_k = d.aligned("pose", "twist", "ref", "cmd", "raw")
    join = join_block(d.status)
    if join["join_m"] > 0.0:  # a join leg to W_1: the metrics count from W_1 (the join leg is not the path)
        keep = t_k >= (join["w1_reached_ns"] if join["w1_reached_ns"] is not None else np.inf)
        t_k, ship_k, tw_k, lvs_k, cmd_k, raw_k = (a[keep] for a in (t_k, ship_k, tw_k, lvs_k, cmd_k, raw_k))
    usv = usv_metrics(
        ship_k,
        lvs_k,
        cmd_k,
        end,
        cfg["plant"]["usv.completion_radius_m"],
        finished,
        int(last_plant.get("lost_commands", 0)),
        t=t_k / 1e9,
        t_settle=cfg["plant"]["t_settle_s"],
        raw=raw_k,
        limits=(c["tau_u_max"], c["tau_r_max"]),
        surge=tw_k[:, 0],
    )
    passed = waypoints_passed(d.status)
    if passed is not None:
        usv["waypoints_passed_s"] = passed
        usv["join"] = {
            "join_m": join["join_m"],
            "w1_reached_s": (join["w1_reached_ns"] / 1e9 if join["w1_reached_ns"] is not None else None),
        }
    usv["adaptation"] = controller_adaptation(d.diag, "usv_controller")
    link = bagio.diagnostics(d.diag, "quantizer_channel")
    usv["link"] = link_block(link[-1][1] if link else {}, USV_CHANNELS, cfg["quantizer_channel"], "usv")
    out = {"steps": d.steps, "sim_time_s": d.t_end_ns / 1e9, "usv": usv, "rejected_messages": hygiene_block(d.diag)}
    out["safe_command"] = safe_command_block(last_plant)
    if cfg["plant"].get("free_run"):
        out["timing"] = timing_of_nodes(d.diag)
        out["failsafe"] = failsafe_block(d.diag, out["safe_command"])
    if last_plant.get("stalled"):  # the plant's stall watchdog stopped the run (exit code 5)
        out.update(aborted=True, reason=f"stalled: {last_plant['stalled']}")
    if cfg["plant"]["uav_enabled"] and d.has("uav_pose"):
        out["uav"] = uav_block(d, cfg, ship_k)
    return out


def safe_command_block(last_plant: dict) -> dict:
    """Per vehicle, its actuator interface's safe command (usvuav_sim.plant.command_policy), from the
    plant's last /diagnostics: engaged (times), safe_steps, longest_s, max_age_s; the drone's also per
    mode of its hold (hold, return: engaged, safe_steps, longest_s; return.closest_m)."""
    out: dict = {}
    for key, v in last_plant.items():
        if key.startswith("safe_command."):
            _, vehicle, name = key.split(".", 2)
            d = out.setdefault(vehicle, {})
            if "." in name:  # the drone's hold and return: {"hold": {...}, "return": {...}}
                mode, name = name.split(".", 1)
                d = d.setdefault(mode, {})
            d[name] = float(v) if name.endswith(("_s", "_m")) else int(float(v))
    return out


FREE_RUN_NODES = ("plant", "guidance", "usv_controller", "uav_controller", "quantizer_channel")


def timing_of_nodes(diag_msgs) -> dict:
    """metrics.json's ``timing`` (free run): per node, from the ``timing.*`` keys of its last /diagnostics
    (usvuav_msgs_py.free_run): ticks, deadline misses, compute time per period [ms] against the budget,
    the age of the state each command was computed from [ms]; the plant's command latency per vehicle
    (stamp to first application [ms]), its pace misses and the wall time it dropped; the link's compute
    time per command (``ticks``: the commands it passed)."""
    from usvuav_msgs_py.free_run import timing_block

    out = {}
    for node in FREE_RUN_NODES:
        d = [v for _, v in bagio.diagnostics(diag_msgs, node) if "timing.ticks" in v]
        if d:
            out[node] = timing_block(d[-1])
    return out


def failsafe_block(diag_msgs, safe_command: dict) -> dict:
    """metrics.json's ``failsafe`` (free run): each controller's stale-state failsafe (engaged, total_s,
    longest_s of wall time, reasons, commands sent on it) from its last /diagnostics, and each vehicle's
    safe command (engaged, safe_steps, longest_s of sim time)."""
    out = {}
    for node in ("usv_controller", "uav_controller"):
        d = [v for _, v in bagio.diagnostics(diag_msgs, node) if "failsafe.engaged" in v]
        if d:
            block: dict = {}
            for k, v in d[-1].items():
                if k.startswith("failsafe."):
                    name = k.split(".", 1)[1]
                    if name.startswith("reason."):
                        block.setdefault("reasons", {})[name.split(".", 1)[1]] = int(float(v))
                    elif name == "active":
                        block[name] = v == "True"
                    else:
                        block[name] = float(v) if name.endswith("_s") else int(float(v))
            out[node] = block
    out["vehicles"] = safe_command
    return out


def waypoints_passed(status) -> list | None:
    """[t [s] at which the LVS passed W_i, or None] for i = 1..n, from the guidance status's
    ``waypoint`` (the number passed); None for a reference without waypoints."""
    counts = [(t, int(float(v["waypoint"]))) for t, v in status if "waypoint" in v]
    if not counts:
        return None
    out: list = []
    for t, n in counts:
        while len(out) < n:
            out.append(t / 1e9)
    return out


def join_block(status) -> dict:
    """The join leg of a clean start away from W_1 (the status's ``join_m``; 0 without one) and when the
    LVS reached W_1 (the first status with its progress s >= 0) [ns]."""
    join_m = max((float(v["join_m"]) for _, v in status if "join_m" in v), default=0.0)
    reached = next((t for t, v in status if float(v.get("s_m", -1.0)) >= 0.0), None) if join_m > 0.0 else 0
    return {"join_m": join_m, "w1_reached_ns": reached}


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
            samples.setdefault(ch, {})[name] = (
                [float(v[key]) for v in series if key in v],
                int(float(last[f"{key}.at_bound"])),
            )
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
    """Per channel: every packet's fate through the link (delivered, dropped, stale_discarded, late)
    and the steps the actuator held its value (held_steps), from the link's last statistics on
    /diagnostics (usvuav_control.links.faults); plus the outage windows configured."""
    out = {
        ch: {
            k: int(diag.get(f"{k}_{ch}", 0))
            for k in ("delivered", "dropped", "stale_discarded", "late", "held_steps", "outage_steps")
        }
        for ch in channels
    }
    out["outages_s"] = [
        list(w) for w in zip(qcfg[f"{vehicle}.faults.outage_start_s"], qcfg[f"{vehicle}.faults.outage_end_s"])
    ]
    out["loss_probability"] = qcfg[f"{vehicle}.faults.loss_probability"]
    return out


def uav_block(d: RunData, cfg: dict, ship_k: np.ndarray) -> dict:
    """metrics.json's ``uav`` block from the run's drone samples (``ship_k``: the ship's aligned poses)."""
    _, uav_k, lva_k, cmd_k, raw_k = d.aligned("uav_pose", "uav_ref", "uav_cmd", "uav_raw")
    lva_k = lva_k[:, [0, 1, 2, 5]]
    psi_ref = heading_references(lva_k, uav_k[:, :2], cfg["uav_controller"]["psi_los_distance_m"])
    phase_times = phase_start_times([(t / 1e9, v["phase"]) for t, v in d.status if "phase" in v])
    out = uav_metrics(
        uav_k, lva_k, psi_ref, cmd_k, ship_k[-1, :2] if len(ship_k) else (math.nan, math.nan), phase_times
    )
    link = bagio.diagnostics(d.diag, "quantizer_channel")
    out["link"] = link_block(link[-1][1] if link else {}, UAV_CHANNELS, cfg["quantizer_channel"], "uav")
    c = cfg["uav_controller"]
    out["saturated_steps"] = {
        "f_f": int(np.count_nonzero((raw_k[:, 0] >= c["F_max"] * (1 - 1e-12)) | (raw_k[:, 0] <= c["F_min"]))),
        **{ch: saturated_steps(raw_k[:, i], c[f"{ch}_max"]) for i, ch in enumerate(UAV_CHANNELS[1:], start=1)},
    }
    out["adaptation"] = controller_adaptation(d.diag, "uav_controller")
    return out


def cfg_get(cfg: dict | None, node: str, key: str, default=None):
    """One parameter of a run's configuration ({node: {key: value}}), ``default`` when it is absent."""
    return (cfg or {}).get(node, {}).get(key, default)


def json_default(o):
    """json.dumps ``default`` for numpy scalars."""
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def _map_leaves(o, f):
    """``o`` (dicts and lists of leaves, as JSON holds) with ``f`` applied to every leaf."""
    if isinstance(o, dict):
        return {k: _map_leaves(v, f) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_map_leaves(v, f) for v in o]
    return f(o)


def _finite_or_none(v):
    return (float(v) if math.isfinite(v) else None) if isinstance(v, (float, np.floating)) else v


def strict_json(o):
    """``o`` with every non-finite number (NaN: a metric of a run aborted before it had a sample;
    inf) as None: metrics.json is strict JSON (null, not NaN, which jq and JSON.parse refuse)."""
    return _map_leaves(o, _finite_or_none)


def read_metrics(path) -> dict:
    """A run's metrics.json with every null NaN: a number the run had no sample for (``strict_json``)
    is NaN again, as the run computed it; a field that is None by design (``usv.join.w1_reached_s``
    before W_1, ``campaign.worker``) reads NaN too, which the tables show as n/a."""
    return _map_leaves(json.loads(Path(path).read_text()), lambda v: math.nan if v is None else v)


def write_metrics(run_dir: Path, metrics: dict) -> Path:
    """Write ``run_dir/metrics.json`` atomically (a reader never sees half a file), as strict JSON
    (``strict_json``; ``read_metrics`` reads it back)."""
    path = Path(run_dir) / "metrics.json"
    tmp = path.with_name(f".metrics.json.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(strict_json(metrics), indent=2, default=json_default, allow_nan=False) + "\n")
    os.replace(tmp, path)
    return path


def run_fields(scenario: str, cfg: dict, scheme: str | None = None, **fields) -> dict:
    """The fields every metrics.json starts with: scenario, scheme (``scheme``, the one the run was
    started with, else the known scheme the configuration is: ``schemes.scheme_of``), seed, the
    laws and links the run used (their registered names), then ``fields``."""
    from usvuav_msgs_py.schemes import scheme_of

    return {
        "scenario": scenario,
        "scheme": scheme or scheme_of(cfg),
        "seed": cfg["plant"]["seed"],
        **implementations(cfg),
        **fields,
    }


def implementations(cfg: dict) -> dict:
    """{"laws": {vehicle: law}, "links": {channel: link}} of the vehicles that take part."""
    uav = cfg["plant"]["uav_enabled"]
    q = cfg["quantizer_channel"]
    laws = {"usv": cfg["usv_controller"]["law"], **({"uav": cfg["uav_controller"]["law"]} if uav else {})}
    return {"laws": laws, "links": {ch: q[f"{ch}.mode"] for ch in USV_CHANNELS + (UAV_CHANNELS if uav else ())}}


def finish_metrics(run_dir: Path, cfg: dict, metrics: dict, reached_s: float | None = None) -> dict:
    """``metrics`` (the run's own fields: scenario, scheme, seed, aborted, reason, ...) completed with
    what the bag gives (:func:`compute_metrics`) and written; a bag that cannot be read aborts it. A bag
    its recorder did not close (killed) is first made whole (`bag.reindex`), its metrics those of what
    reached the disk; ``bag_reindexed`` says how much that was (and ``reached_s``, the sim time the run
    had reached, as its supervisor last saw it)."""
    from usvuav_sim.bag import reindex

    bag = Path(run_dir) / "bag"
    try:
        if bag.is_dir() and not reindex.is_whole(bag):
            r = reindex.reindex(bag)
            metrics["bag_reindexed"] = {
                "messages": r["messages"],
                "end_s": r["end_ns"] / 1e9,
                "unread_bytes": r["unread_bytes"],
            }
            if reached_s is not None:
                metrics["bag_reindexed"]["run_reached_s"] = reached_s
            metrics["aborted"] = True
    except Exception as e:  # (then reading it fails below, with its own reason)
        metrics["reason"] = (metrics["reason"] + "; " if metrics.get("reason") else "") + f"reindex failed: {e}"
    try:
        metrics.update(compute_metrics(run_dir, cfg))
    except Exception as e:  # a bag that cannot be read is itself a result to report
        metrics["aborted"] = True
        metrics["reason"] = (metrics["reason"] + "; " if metrics.get("reason") else "") + f"bag unreadable: {e}"
    write_metrics(run_dir, metrics)
    return metrics
