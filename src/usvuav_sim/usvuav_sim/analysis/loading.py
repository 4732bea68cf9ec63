"""A run folder (or a bare bag folder) read into an ``analysis.runs.Run`` for the report and its
figures: the bag through ``runs.read_run_data`` (the one reader), the numbers from metrics.json when it
is there, else from the bag with the launcher's own code (``runs.compute_metrics``, when params.yaml is
there) or, for a bare bag, with ``metrics.usv_table1`` on the same samples (eq (60) has one
implementation)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from usvuav_control.heading import heading_references
from usvuav_msgs_py import params as P
from usvuav_msgs_py import schemes as SCH
from usvuav_sim.analysis import metrics as M
from usvuav_sim.analysis.runs import Run, RunData, cfg_get, compute_metrics, read_metrics, read_run_data
from usvuav_sim.analysis.tables import fmt, num
from usvuav_sim.bag import reader as bagio

# the indexes metrics.json and the bag are checked against each other on (eq 60, the traffic)
CHECKED = (
    "mae_z_se_m",
    "mae_psi_e_deg",
    "mci_tau_u",
    "mci_tau_r",
    "mvc_tau_u",
    "mvc_tau_r",
    "transmissions_tau_u",
    "transmissions_tau_r",
)


def read_params(path: Path) -> dict | None:
    """{node: {param: value}} of a run's params.yaml (the merged config the nodes got)."""
    if not path.is_file():
        return None
    data = yaml.safe_load(path.read_text()) or {}
    return {n: P.flatten((b.get("ros__parameters") if isinstance(b, dict) else None) or {}) for n, b in data.items()}


def _is_bag(path: Path) -> bool:
    return (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))


def scheme_of(metrics: dict, cfg: dict | None) -> str | None:
    """The run's scheme: metrics.json's, else the known scheme its params.yaml is (schemes.scheme_of);
    None for a bare bag."""
    s = metrics.get("scheme")
    if s:
        return str(s)
    if not cfg:
        return None
    # a params.yaml from before the laws were named ran the paper's laws, the only ones there were
    cfg = {**cfg, **{n: {"law": "adaptive_fuzzy_dsc", **cfg.get(n, {})} for n in ("usv_controller", "uav_controller")}}
    try:
        return SCH.scheme_of(cfg)
    except (KeyError, TypeError):  # a params.yaml of another version
        return None


def _fill_arrays(run: Run, d: RunData) -> None:
    """The figures' arrays: the steps with the ship's pose, its reference and the delivered command
    (a bag from elsewhere may lack the twists or the raw commands), the raw commands as they came."""
    t, run.ship, run.lvs, run.cmd = d.aligned("pose", "ref", "cmd")
    run.t, run.lvs_all = t / 1e9, d.series["ref"][1]
    run.z_se, run.psi_e = M.usv_errors(run.ship, run.lvs) if len(t) else (np.zeros(0), np.zeros(0))
    t_raw, run.cmd_raw = d.series["raw"]
    run.t_raw = t_raw / 1e9
    if d.has("uav_pose"):
        t_a, uav, lva, cmd = d.aligned("uav_pose", "uav_ref", "uav_cmd")
        lva = lva[:, [0, 1, 2, 5]] if len(t_a) else np.zeros((0, 4))
        los = cfg_get(run.cfg, "uav_controller", "psi_los_distance_m")
        if los is None:
            run.notes.append("psi_ae taken against the LVA heading psi_al (no psi_los_distance_m in params.yaml)")
        t_r, raw = d.series["uav_raw"]
        run.uav = {
            "t": t_a / 1e9,
            "uav": uav,
            "lva": lva,
            "lva_all": d.series["uav_ref"][1],
            "psi_ref": heading_references(lva, uav[:, :2], los) if len(t_a) else np.zeros(0),
            "cmd": cmd,
            "t_raw": t_r / 1e9,
            "cmd_raw": raw,
            "phases": [(t / 1e9, v["phase"]) for t, v in d.status if "phase" in v],
        }


def _partial_metrics(run: Run, d: RunData) -> dict:
    """What a bare bag gives: eq (60) on the aligned samples, no path completion."""
    out: dict = {"steps": len(run.t), "sim_time_s": float(run.t[-1]) if len(run.t) else 0.0}
    if len(run.t):
        plant = bagio.diagnostics(d.diag, "plant")
        out["usv"] = dict(
            M.usv_table1(run.ship, run.lvs, run.cmd),
            lost_commands=int(plant[-1][1].get("lost_commands", 0)) if plant else 0,
        )
    u = run.uav
    if u is not None and len(u["t"]):
        end = run.ship[-1, :2] if len(run.ship) else (math.nan, math.nan)
        out["uav"] = M.uav_metrics(u["uav"], u["lva"], u["psi_ref"], u["cmd"], end, M.phase_start_times(u["phases"]))
    return out


def _check_consistency(run: Run) -> None:
    """metrics.json against the bag: a note when they disagree (another version wrote it, or a bug)."""
    if run.metrics_source != "metrics.json" or not run.usv or not len(run.t):
        return
    again = M.usv_table1(run.ship, run.lvs, run.cmd)
    bad = [
        k
        for k in CHECKED
        if k in run.usv
        and num(run.usv[k]) is not None
        and not math.isclose(num(run.usv[k]), again[k], rel_tol=1e-6, abs_tol=1e-9)
    ]
    if bad:
        run.notes.append(
            "metrics.json and the bag disagree on "
            + ", ".join(f"{k} ({fmt(run.usv[k])} vs {fmt(again[k])} from the bag)" for k in bad)
        )


def load_run(path) -> Run:
    """Read a run folder (bag/, metrics.json, params.yaml) or a bare bag folder into a Run."""
    path = Path(path)
    if (path / "bag").is_dir():
        run_dir, bag = path, path / "bag"
    elif _is_bag(path):
        run_dir, bag = None, path
    else:
        raise FileNotFoundError(f"{path}: neither a run folder (with bag/) nor a rosbag2 folder")
    run = Run(path=path)
    if run_dir is not None:
        mfile = run_dir / "metrics.json"
        if mfile.is_file():
            run.metrics, run.metrics_source = read_metrics(mfile), "metrics.json"
        run.cfg = read_params(run_dir / "params.yaml")
    d = read_run_data(bag)
    if d is not None:
        _fill_arrays(run, d)
    if not run.metrics.get("usv") and run_dir is not None and run.cfg is not None:
        try:  # the launcher's own computation
            computed = compute_metrics(run_dir, run.cfg)
            run.metrics = {**computed, **{k: v for k, v in run.metrics.items() if k not in computed}}
            run.metrics_source = "computed from the bag (analysis.runs.compute_metrics)"
        except Exception as e:  # params.yaml from another version: fall back to what the bag gives
            run.notes.append(f"compute_metrics failed ({type(e).__name__}: {e}); partial metrics")
    if not run.metrics.get("usv") and d is not None:
        run.metrics = {**_partial_metrics(run, d), **run.metrics}
        run.metrics_source = run.metrics_source or "computed from the bag (partial: no params.yaml)"
    run.metrics.setdefault("steps", len(run.t))
    run.metrics.setdefault("sim_time_s", float(run.t[-1]) if len(run.t) else 0.0)
    run.scheme = scheme_of(run.metrics, run.cfg)
    _check_consistency(run)
    return run
