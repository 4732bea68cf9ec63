"""`usvuav-campaign` (behind scripts/campaign.sh): parameter sweeps over seeds, in parallel.

A campaign file (YAML, e.g. ``config/campaigns/rho_tradeoff.yaml``)::

    name: rho_tradeoff            # optional, default: the file's stem
    description: "..."            # optional
    base: comparison              # scenario name (config/scenarios) or YAML file (relative to this file)
    schemes: [proposed, static_trigger]   # optional; default: the base scenario's schemes, else none
    grid:                         # swept for every scheme: {config key: [values]}
      plant.env.waves.hs_m: [0.3, 1.0]
    scheme_grids:                 # optional, swept for one scheme only (product with `grid`)
      proposed:
        # several keys separated by commas take the same value together (one grid axis)
        "quantizer_channel.tau_u.rho, quantizer_channel.tau_r.rho": [0.5, 0.7, 0.9]
    set: {plant.max_steps: 500}   # optional fixed overrides of config keys
    seeds: [1, 2, 3]              # non-empty list of ints (or {from: 1, to: 10})
    keep_bags: false              # optional: keep each run's bag (default: deleted after the metrics)
    wall_limit_s: 3600            # optional: abort a run after this long

A config key is ``node.param`` as in ``params.SCHEMA`` (``quantizer_channel.tau_u.rho``,
``plant.env.waves.hs_m``, ...). Every combination scheme x grid point x seed is one run with
every node in one process (``single_process.run_single_process``), as a task on Dask
distributed (``run.dask_engine``: a LocalCluster of ``--jobs`` worker processes, or
``--scheduler``), each worker with its own ``ROS_DOMAIN_ID`` (a per-host lock) and
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. A run whose ``metrics.json`` exists beside the
params.yaml of the configuration it would run now is not run again (resume, ``is_done``).
Outputs in ``runs/campaigns/<name>/`` (or ``--out``): one folder per run with its metrics.json
(the campaign's scheme, seed and grid values under ``"campaign"``), ``results.csv`` (one row per
run), ``campaign_report.md`` (mean and 95 % interval per scheme and grid point across seeds;
for the Table 1 schemes x seeds without a grid, e.g. table1_seeds.yaml, also Table 1 in the
layout of the experiments report, ``report.table1_lines``) and
``tradeoff.png`` (transmissions against MAE z_se and MAE psi_e, Pareto front marked).

95 % intervals: mean +- t_{0.975, n-1} s / sqrt(n), the t quantile from scipy.stats
(``analysis.table1``).
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path

from usvuav_msgs_py import params as P
from usvuav_msgs_py.params import ConfigError
from usvuav_msgs_py.registry import did_you_mean
from usvuav_msgs_py.schema import SELECTORS
from usvuav_msgs_py.schemes import display, load_scheme

from usvuav_sim.run.system import load_system_config, pid_domain_id
from usvuav_sim.analysis.table1 import INDICES, UAV_INDICES, UAV_KEYS, aggregate, pareto_front, write_results_csv

TOP_KEYS = ("name", "description", "base", "schemes", "grid", "scheme_grids", "set", "seeds", "keep_bags",
            "wall_limit_s", "figure")
# ----------------------------------------------------------------------------- the file

def _split_key(key: str, src: str) -> tuple[str, str]:
    """'node.param' -> (node, param), checked against the node's known parameters (its own and those of
    every registered law or link it may select: ``params.known_params``)."""
    if not isinstance(key, str) or "." not in key:
        raise ConfigError(f"{src}: grid key {key!r} must be 'node.param'")
    node, param = key.split(".", 1)
    if node not in P.SCHEMA:
        raise ConfigError(f"{src}: unknown config key {key!r}: unknown node {node!r}"
                          f"{did_you_mean(node, P.SCHEMA)} (known: {', '.join(P.SCHEMA)})")
    if param not in P.known_params(node):
        raise ConfigError(f"{src}: unknown config key {key!r}: {node} has no parameter {param!r}"
                          f"{did_you_mean(param, P.known_params(node))}")
    return node, param


def _check(node: str, param: str, value, src: str):
    """One value of a grid or ``set`` against its parameter's Spec (a law's name: against the registry)."""
    P.check_value(node, param, value, P.known_params(node)[param], src)
    for sel in SELECTORS.get(node, ()):
        if sel.key == param:
            P.implementation(node, sel, value, src)


def _check_grid(grid, src: str) -> list:
    """{'k1, k2': [values]} -> [((k1, k2), [values])], every key and value checked."""
    if grid is None:
        return []
    if not isinstance(grid, dict):
        raise ConfigError(f"{src}: must be a mapping of config keys to lists of values")
    axes = []
    for axis, values in grid.items():
        keys = tuple(k.strip() for k in str(axis).split(","))
        for k in keys:
            node, param = _split_key(k, src)
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{src}: {axis}: needs a non-empty list of values")
            for v in values:
                _check(node, param, v, src)
        axes.append((keys, list(values)))
    return axes


def _check_figure(fig, src: str):
    """The optional ``figure`` block: {x: index, y: index or [indexes], paper: bool, file: name.png}."""
    if fig is None:
        return None
    if not isinstance(fig, dict) or not {"x", "y"} <= set(fig) or set(fig) - {"x", "y", "paper", "file"}:
        raise ConfigError(f"{src}: must be a mapping with x, y and optionally paper, file")
    ys = fig["y"] if isinstance(fig["y"], list) else [fig["y"]]
    for k in [fig["x"], *ys]:
        if k not in INDICES and k not in UAV_INDICES:
            raise ConfigError(f"{src}: {k!r} is not an index of results.csv (known: {', '.join(INDICES)}; "
                              f"with the drone on: {', '.join(UAV_INDICES)})")
    if not isinstance(fig.get("paper", False), bool):
        raise ConfigError(f"{src}: paper must be true or false")
    name = str(fig.get("file", "figure.png"))
    if "/" in name or not name.endswith(".png"):
        raise ConfigError(f"{src}: file {name!r} must be a .png name without folders")
    return {"x": fig["x"], "y": ys, "paper": bool(fig.get("paper", False)), "file": name}


def load_campaign(path) -> dict:
    """Read and validate a campaign file; raises ConfigError naming the bad key."""
    path = Path(path)
    data = P.read_yaml_mapping(path, "campaign")
    for k in data:
        if k not in TOP_KEYS:
            raise ConfigError(f"{path}: unknown key {k!r} (known: {', '.join(TOP_KEYS)})")
    if "base" not in data:
        raise ConfigError(f"{path}: missing key 'base' (the base scenario)")
    base = str(data["base"])
    bp = P.scenario_path(base)
    if bp.suffix in (".yaml", ".yml") and not bp.is_absolute() and not bp.is_file():
        bp = path.parent / bp
    if not bp.is_file():
        raise ConfigError(f"{path}: base: scenario file not found: {bp}")
    base = str(bp.resolve())
    schemes = data.get("schemes")
    if schemes is None:
        schemes = list(P.scenario_meta(base).get("schemes", [])) or [None]
    if not isinstance(schemes, list) or not schemes:
        raise ConfigError(f"{path}: schemes must be a non-empty list (or left out)")
    schemes = list(schemes)
    scheme_paths = {}
    for i, s in enumerate(schemes):
        if s is not None:
            sp = Path(str(s))
            if str(s).endswith((".yaml", ".yml")) and not sp.is_absolute() and not sp.is_file():
                s = str(path.parent / sp)  # a scheme file beside the campaign file
            sch = load_scheme(s)  # raises for an unknown scheme
            schemes[i] = sch.name
            scheme_paths[sch.name] = str(sch.path)
    grid = _check_grid(data.get("grid"), f"{path}: grid")
    sg = data.get("scheme_grids") or {}
    if not isinstance(sg, dict):
        raise ConfigError(f"{path}: scheme_grids must map scheme names to grids")
    scheme_grids = {}
    for s, g in sg.items():
        if s not in schemes:
            raise ConfigError(f"{path}: scheme_grids: scheme {s!r} is not in schemes ({schemes})")
        scheme_grids[s] = _check_grid(g, f"{path}: scheme_grids.{s}")
    fixed = data.get("set") or {}
    if not isinstance(fixed, dict):
        raise ConfigError(f"{path}: set must map config keys to values")
    for k, v in fixed.items():
        node, param = _split_key(k, f"{path}: set")
        _check(node, param, v, f"{path}: set")
    seeds = data.get("seeds")
    if isinstance(seeds, dict) and set(seeds) == {"from", "to"}:
        seeds = list(range(int(seeds["from"]), int(seeds["to"]) + 1))
    if not isinstance(seeds, list) or not seeds:
        raise ConfigError(f"{path}: seeds must be a non-empty list of integers")
    for s in seeds:
        P.check_value("plant", "seed", s, P.SHARED["seed"], f"{path}: seeds")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"{path}: seeds: duplicates in {seeds}")
    keep = data.get("keep_bags", False)
    if not isinstance(keep, bool):
        raise ConfigError(f"{path}: keep_bags must be true or false")
    wall = data.get("wall_limit_s", 3600.0)
    if isinstance(wall, bool) or not isinstance(wall, (int, float)) or not wall > 0:
        raise ConfigError(f"{path}: wall_limit_s must be a number > 0")
    figure = _check_figure(data.get("figure"), f"{path}: figure")
    name = str(data.get("name") or path.stem)
    if not name or "/" in name:
        raise ConfigError(f"{path}: name {name!r} must be a non-empty folder name")
    return {"name": name, "description": str(data.get("description", "")), "path": str(path), "base": base,
            "schemes": schemes, "scheme_paths": scheme_paths, "grid": grid, "scheme_grids": scheme_grids, "set": dict(fixed),
            "seeds": [int(s) for s in seeds], "keep_bags": keep, "wall_limit_s": float(wall), "figure": figure}


def grid_keys(campaign: dict) -> list:
    """Every config key any grid sweeps, in file order (the grid columns of results.csv)."""
    out = []
    for keys, _ in campaign["grid"] + [a for g in campaign["scheme_grids"].values() for a in g]:
        out += [k for k in keys if k not in out]
    return out


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def expand(campaign: dict) -> list:
    """Every run of the campaign: [{name, scheme, seed, grid: {key: value}, overrides}]."""
    runs = []
    for scheme in campaign["schemes"]:
        axes = campaign["grid"] + campaign["scheme_grids"].get(scheme, [])
        for point in itertools.product(*[vals for _, vals in axes]) if axes else [()]:
            grid = {k: v for (keys, _), v in zip(axes, point) for k in keys}
            for seed in campaign["seeds"]:
                ov: dict = {}
                for k, v in {**campaign["set"], **grid}.items():
                    node, param = k.split(".", 1)
                    ov.setdefault(node, {})[param] = v
                ov.setdefault("/**", {})["seed"] = seed
                label = "__".join([scheme or "base"] + [f"{'+'.join(k.split('.', 1)[1] for k in ks)}={_fmt(v)}" for (ks, _), v in
                                                       zip(axes, point)] + [f"seed{seed}"])
                runs.append({"name": label, "scheme": scheme, "seed": seed, "grid": grid, "overrides": ov})
    return runs


def config_of(campaign: dict, spec: dict) -> dict:
    extra = [campaign["scheme_paths"][spec["scheme"]]] if spec["scheme"] else []
    cfg = load_system_config(campaign["base"], spec["overrides"], extra)
    cfg["foxglove_bridge"]["enabled"] = False  # (a live viewer is run.sh --viz's: not one per campaign run)
    return cfg


# ----------------------------------------------------------------------------- running

class ProgressBar:
    """`[#####-----] 12/120 runs (3 skipped) | 1m05s elapsed | ETA 8m40s` on stderr."""

    def __init__(self, total: int, skipped: int, quiet: bool = False):
        self.total, self.skipped, self.done, self.quiet = total, skipped, skipped, quiet
        self.todo = total - skipped
        self.t0 = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.show()

    @staticmethod
    def _t(s: float) -> str:
        if not math.isfinite(s):
            return "?"
        s = int(round(s))
        return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"

    def step(self, note: str = "") -> None:
        self.done += 1
        self.show(note)

    def show(self, note: str = "") -> None:
        if self.quiet:
            return
        el = time.monotonic() - self.t0
        ran = self.done - self.skipped
        eta = el / ran * (self.total - self.done) if ran else math.nan
        w = 30
        fill = int(w * self.done / self.total) if self.total else w
        line = (f"campaign [{'#' * fill}{'-' * (w - fill)}] {self.done}/{self.total} runs"
                f"{f' ({self.skipped} done before)' if self.skipped else ''} | {self._t(el)} elapsed"
                f" | ETA {self._t(eta) if self.done < self.total else '0m00s'}{' | ' + note if note else ''}")
        if self.tty:
            print("\r" + line + "\033[K", end="", file=sys.stderr, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty and not self.quiet:
            print(file=sys.stderr)


def _domain_base(jobs: int) -> int:
    env = os.environ.get("USVUAV_CAMPAIGN_DOMAIN_BASE")
    if env:
        return int(env)
    return pid_domain_id(jobs)


def is_done(run_dir: Path, cfg: dict) -> bool:
    """A run is done when its folder has a metrics.json and the params.yaml of ``cfg``: a run made
    with other parameters (a default or a scenario edited since) is not."""
    params = run_dir / "params.yaml"
    return ((run_dir / "metrics.json").is_file() and params.is_file()
            and params.read_text() == P.params_text(cfg))


def pending_tasks(camp: dict, specs: list, cfgs: list, out: Path, domain_base: int) -> tuple[list, list]:
    """The tasks (``dask_engine.run_remote``'s) of the runs of ``out`` not done (:func:`is_done`),
    and their run folders."""
    tasks, run_dirs = [], []
    for s, cfg in zip(specs, cfgs):
        d = out / s["name"]
        if is_done(d, cfg):
            continue
        block = {"name": camp["name"], "run": s["name"], "base": camp["base"], "scheme": s["scheme"],
                 "seed": s["seed"], "grid": s["grid"]}
        tasks.append((block, cfg, camp["keep_bags"], camp["wall_limit_s"], domain_base))
        run_dirs.append(d)
    return tasks, run_dirs


def run_campaign(path, out=None, jobs=None, quiet=False, scheduler=None) -> dict:
    """Run (or resume) a campaign on Dask (``run.dask_engine``: a LocalCluster of ``jobs`` workers, or
    ``scheduler``); returns {out, runs, executed, skipped, aborted, results, report, plot}."""
    camp = load_campaign(path)
    specs = expand(camp)
    cfgs = [config_of(camp, s) for s in specs]  # every configuration validated before anything runs
    out = Path(out) if out else Path("runs") / "campaigns" / camp["name"]
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(camp["path"], out / "campaign.yaml")
    jobs = max(1, int(jobs or os.cpu_count() or 1))
    tasks, run_dirs = pending_tasks(camp, specs, cfgs, out, _domain_base(jobs))
    skipped = len(specs) - len(tasks)
    bar = ProgressBar(len(specs), skipped, quiet)
    results = []
    if tasks:
        from usvuav_sim.run.dask_engine import run_tasks

        def on_result(r):
            bar.step(f"{r['status']} {r['name']}" if r["status"] != "done" else "")

        try:
            results = run_tasks(tasks, run_dirs, min(jobs, len(tasks)), scheduler, on_result, quiet)
        except KeyboardInterrupt:
            bar.close()
            print("campaign: interrupted; run it again to resume", file=sys.stderr)
            raise
    bar.close()
    rows = collect_rows(camp, specs, cfgs, out)
    csv_path = write_results_csv(rows, grid_keys(camp), out / "results.csv")
    agg = aggregate(rows, grid_keys(camp))
    report = write_campaign_report(camp, rows, agg, out / "campaign_report.md")
    plot = None
    try:
        plot = plot_tradeoff(camp, agg, out / "tradeoff.png")
    except Exception as e:  # the table and the report stand without the figure; say why
        print(f"campaign: tradeoff.png not written: {e}", file=sys.stderr)
    if camp["figure"]:
        try:
            plot_figure(camp, agg, out / camp["figure"]["file"])
        except Exception as e:
            print(f"campaign: {camp['figure']['file']} not written: {e}", file=sys.stderr)
    summary = {"out": str(out), "runs": len(specs), "executed": len(results), "skipped": skipped,
               "aborted": sum(r["status"] != "done" for r in results),
               "failed": sum(r["status"] == "failed" for r in results), "results": str(csv_path),
               "report": str(report), "plot": str(plot) if plot else None}
    if not quiet:
        if summary["failed"]:
            print(f"campaign: {summary['failed']} run(s) failed (their workers died, or their environment failed): "
                  "run the campaign again to run them", file=sys.stderr)
        print(f"campaign: {summary['executed']} run(s) executed, {skipped} already done, {summary['aborted']} aborted; "
              f"{csv_path}, {report}" + (f", {plot}" if plot else ""), file=sys.stderr)
    return summary


# ----------------------------------------------------------------------------- outputs

def collect_rows(camp: dict, specs: list, cfgs: list, out: Path) -> list:
    """One results.csv row per run done with its current configuration (``is_done``), in campaign
    order: a stale run whose re-run failed is left out, not reported as current."""
    keys = grid_keys(camp)
    rows = []
    for s, cfg in zip(specs, cfgs):
        d = out / s["name"]
        if not is_done(d, cfg):
            continue
        m = json.loads((d / "metrics.json").read_text())
        u = m.get("usv", {})
        row = {"name": s["name"], "scheme": s["scheme"] or m.get("scheme", ""), "seed": s["seed"]}
        row.update({k: s["grid"].get(k, "") for k in keys})
        row.update({i: _index(u, i) for i in INDICES})
        if isinstance(m.get("uav"), dict):
            row.update({f"uav.{k}": _index(m["uav"], k) for k in UAV_KEYS})
        tu, tr = u.get("transmissions_tau_u"), u.get("transmissions_tau_r")
        row["transmissions_total"] = tu + tr if tu is not None and tr is not None else math.nan
        row["aborted"] = bool(m.get("aborted"))
        rows.append(row)
    return rows


def _index(block: dict, key: str):
    """``block[key]``, or block["settled"]["mae_z_se_m"] for "settled.mae_z_se_m" (nan when absent)."""
    v = block
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            return math.nan
        v = v[part]
    return v


def _pm(st) -> str:
    m, hw, n = st
    if n == 0:
        return "–"
    if not math.isfinite(hw):
        return f"{m:.4g}"
    return f"{m:.4g} ± {hw:.2g}"


def _short(key: str) -> str:
    return key.split(".", 1)[1]


def _swept(camp: dict, scheme) -> list:
    axes = camp["grid"] + camp["scheme_grids"].get(scheme, [])
    return [k for keys, _ in axes for k in keys]


def _axis_heads(camp: dict, scheme) -> list:
    """The first key of each grid axis (keys swept together share one value: one label for them)."""
    return [keys[0] for keys, _ in camp["grid"] + camp["scheme_grids"].get(scheme, [])]


# the drone's columns of the report, where its runs have them
UAV_HEADS = ("uav.transmission_fraction_tau_phi", "uav.transmission_fraction_tau_theta",
             "uav.transmission_fraction_f_f", "uav.transmission_fraction_tau_psi", "uav.mae_x_ae_m",
             "uav.mae_y_ae_m", "uav.mae_z_ae_m", "uav.max_tilt_deg", "uav.rendezvous_distance_m")
_NAN_STAT = (math.nan, math.nan, 0)


def _grid_table(swept: list, group: list, heads, label: dict) -> list:
    """Markdown lines of one scheme's table: a row per grid point, its swept values, n and the
    mean ± half-width of each of ``heads`` (nan where its runs lack the index), then a blank line."""
    lines = ["| " + " | ".join([*swept, "n", *[label[h] for h in heads]]) + " |",
             "|" + "---|" * (len(swept) + 1 + len(heads))]
    for a in group:
        lines.append("| " + " | ".join([*[_fmt(a.get(k, "")) for k in swept], str(a["n"]),
                                        *[_pm(a["stats"].get(h, _NAN_STAT)) for h in heads]]) + " |")
    return lines + [""]


def write_campaign_report(camp: dict, rows: list, agg: list, path: Path) -> Path:
    lines = [f"# Campaign `{camp['name']}`", ""]
    if camp["description"]:
        lines += [camp["description"], ""]
    n_ab = sum(1 for r in rows if r["aborted"])
    lines += [f"Base scenario `{P.scenario_name(camp['base'])}`, schemes {', '.join(str(s) for s in camp['schemes'])}, "
              f"seeds {camp['seeds'][0]}..{camp['seeds'][-1]} ({len(camp['seeds'])}); {len(rows)} runs with results"
              f" ({n_ab} aborted, left out of the statistics)." + (f" Fixed: {camp['set']}." if camp["set"] else ""), "",
              "Each cell: mean ± half-width of the 95 % interval across seeds (t distribution, "
              "t_{0.975,n-1} s/sqrt(n)); path completed: fraction of the runs; \"settled\": t >= t_settle_s "
              "(metrics.json's settled block). Per-run values: `results.csv`.", ""]
    heads = ("settled.mae_z_se_m", "settled.mae_psi_e_deg", "settled.mae_psi_e_lvs_deg", "settled.mvc_tau_u",
             "settled.mvc_tau_r", "settled.transmission_fraction_tau_u", "settled.transmission_fraction_tau_r",
             "mae_z_se_m", "mae_psi_e_deg", "path_completed")
    from usvuav_sim.analysis import report as R
    label = {k: R.key_label(k) for k in heads}
    if not grid_keys(camp) and any(camp["schemes"]):  # schemes x seeds: Table 1
        ci = R.intervals_from_aggregate(agg, "results.csv", camp["name"], P.scenario_name(camp["base"]), n_ab)
        lines += ["## Table 1: mean across seeds beside the paper's", "", ci.text(),
                  "The paper's numbers are its Table 1 (one run of the Section 5.2 comparison). The same table "
                  "beside a single run: `usvuav-report RUN_DIR... --campaign <this folder>`.", ""]
        lines += ["### Over the whole run", ""] + R.table1_lines({}, ci) + [""]
        lines += ["### Over the settled part (t >= t_settle_s)", ""] + R.table1_lines({}, ci, "settled.") + [""]
        lines += ["### Ratios to the proposed scheme (settled part, means)", ""] + R.ratio_lines({}, ci) + [""]
    for scheme in camp["schemes"]:
        sw = _swept(camp, scheme)
        g = [a for a in agg if a["scheme"] == (scheme or a["scheme"])]
        lines += [f"## {scheme or 'base'}", ""] + _grid_table(sw, g, heads, label)
        uav = [h for h in UAV_HEADS if any(h in a["stats"] for a in g)]
        if uav:  # the drone flies: its links and tracking
            lines += [f"### {scheme or 'base'}: the drone", ""] + _grid_table(sw, g, uav, {h: R.key_label(h) for h in uav})
    lines += ["## Pareto front", "", "Non-dominated (scheme, grid point)s: no other has both fewer transmissions "
              "(tau_u + tau_r, mean) and a lower mean error.", ""]
    for err in ("settled.mae_z_se_m", "settled.mae_psi_e_deg"):
        pts = [(a["stats"]["transmissions_total"][0], a["stats"][err][0]) for a in agg]
        front = sorted(pareto_front(pts), key=lambda i: pts[i][0])
        items = [f"{agg[i]['scheme']} " + ", ".join(f"{_short(k)}={_fmt(agg[i].get(k))}" for k in _swept(camp, agg[i]['scheme']))
                 + f" ({pts[i][0]:.0f} transmissions, {pts[i][1]:.3g})" for i in front]
        lines.append(f"- transmissions vs {label[err]}: " + ("; ".join(items) if items else "–"))
    lines += ["", "Figure: `tradeoff.png`." + (f" The campaign's own figure: `{camp['figure']['file']}` "
                                                f"({camp['figure']['x']} against {', '.join(camp['figure']['y'])})."
                                                if camp["figure"] else ""), ""]
    path.write_text("\n".join(lines))
    return path


def _style_axes(ax) -> None:
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.6)


def _save_figure(fig, camp: dict, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.suptitle(f"campaign {camp['name']}: mean ± 95 % interval across {len(camp['seeds'])} seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_tradeoff(camp: dict, agg: list, path: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, err, ylab in zip(axes, ("settled.mae_z_se_m", "settled.mae_psi_e_deg"),
                             ("MAE $z_{se}$, settled (m)", r"MAE $\psi_e$ vs $\psi_{sd}$, settled (deg)")):
        for scheme in camp["schemes"]:
            g = [a for a in agg if scheme is None or a["scheme"] == scheme]
            if not g:
                continue
            sw = _swept(camp, scheme)
            x = [a["stats"]["transmissions_total"][0] for a in g]
            xe = [a["stats"]["transmissions_total"][1] for a in g]
            y = [a["stats"][err][0] for a in g]
            ye = [a["stats"][err][1] for a in g]
            nan0 = lambda v: [0.0 if not math.isfinite(e) else e for e in v]  # noqa: E731
            ax.errorbar(x, y, xerr=nan0(xe), yerr=nan0(ye), marker="o", ms=4, capsize=3,
                        label=f"{scheme or 'base'}" + (f" ({' = '.join(_short(k) for k in sw)})" if sw else ""))
            if sw:
                for a, xi, yi in zip(g, x, y):
                    ax.annotate(_fmt(a.get(sw[0])), (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
        pts = [(a["stats"]["transmissions_total"][0], a["stats"][err][0]) for a in agg]
        front = sorted(pareto_front(pts), key=lambda i: pts[i][0])
        if front:
            ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "k--", lw=1, drawstyle="steps-post")
            ax.scatter([pts[i][0] for i in front], [pts[i][1] for i in front], s=90, facecolors="none",
                       edgecolors="k", label="Pareto front", zorder=5)
        ax.set_xlabel(r"transmissions $\tau_u + \tau_r$ (mean per run)")
        ax.set_ylabel(ylab)
        _style_axes(ax)
    return _save_figure(fig, camp, path)


def plot_figure(camp: dict, agg: list, path: Path) -> Path:
    """The campaign's own ``figure``: per grid point the mean ± 95 % interval of index y against
    index x (one panel per y), the points of each scheme joined in grid order, and with
    ``paper: true`` the paper's Table 1 point of each scheme where it has those indexes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from usvuav_sim.analysis import report as R

    spec = camp["figure"]
    fig, axes = plt.subplots(1, len(spec["y"]), figsize=(5.5 * len(spec["y"]), 4.5), squeeze=False)
    nan0 = lambda v: 0.0 if not math.isfinite(v) else v  # noqa: E731
    for ax, yk in zip(axes[0], spec["y"]):
        for scheme in camp["schemes"]:
            g = [a for a in agg if scheme is None or a["scheme"] == scheme]
            if not g:
                continue
            sw = _axis_heads(camp, scheme)
            x = [a["stats"].get(spec["x"], _NAN_STAT) for a in g]  # a uav index of a run without the drone: nan
            y = [a["stats"].get(yk, _NAN_STAT) for a in g]
            ax.errorbar([v[0] for v in x], [v[0] for v in y], xerr=[nan0(v[1]) for v in x], ls="none",
                        yerr=[nan0(v[1]) for v in y], marker="o", ms=4, capsize=3,
                        color=display(scheme).color if scheme else None,
                        label=f"{display(scheme).title if scheme else 'base'}"
                        + (f" ({', '.join(_short(k) for k in sw)})" if sw else ""))
            for a, xi, yi in zip(g, x, y):
                if sw:
                    ax.annotate(", ".join(_fmt(a.get(k)) for k in sw), (xi[0], yi[0]), textcoords="offset points",
                                xytext=(4, 4), fontsize=7)
        if spec["paper"]:
            base = lambda k: k.split(".", 1)[1] if k.startswith("settled.") else k  # noqa: E731
            for scheme in camp["schemes"]:
                pv = R.PAPER_TABLE1.get(display(scheme).paper, {}) if scheme else {}
                if base(spec["x"]) in pv and base(yk) in pv:
                    ax.plot(pv[base(spec["x"])], pv[base(yk)], marker="*", ms=14, ls="none",
                            color=display(scheme).color, markeredgecolor="k",
                            label=f"paper, Table 1: {display(scheme).short}")
        ax.set_xlabel(R.key_label(spec["x"]))
        ax.set_ylabel(R.key_label(yk))
        _style_axes(ax)
    return _save_figure(fig, camp, path)


# ----------------------------------------------------------------------------- command line

def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="campaign.sh", description="Run a usvuav campaign: a grid of parameters x "
                                 "schemes x seeds, in parallel, resumable.")
    ap.add_argument("file", type=Path, help="campaign YAML (e.g. config/campaigns/rho_tradeoff.yaml)")
    ap.add_argument("--out", type=Path, help="output folder (default runs/campaigns/<name>)")
    ap.add_argument("--jobs", type=int, help="worker processes of the local Dask cluster (default: the number of cores)")
    ap.add_argument("--scheduler", help="run on this Dask scheduler (tcp://HOST:PORT) instead of a local cluster")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--dry-run", action="store_true", help="validate and list the runs, run nothing")
    args = ap.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        ap.error("--jobs must be >= 1")
    try:
        if args.dry_run:
            camp = load_campaign(args.file)
            specs = expand(camp)
            for s in specs:
                config_of(camp, s)
                print(s["name"])
            print(f"campaign: {len(specs)} runs", file=sys.stderr)
            sys.exit(0)
        summary = run_campaign(args.file, args.out, args.jobs, args.quiet, args.scheduler)
    except ConfigError as e:
        print(f"campaign: configuration error: {e}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        sys.exit(130)
    sys.exit(1 if summary["aborted"] else 0)


if __name__ == "__main__":
    main()
