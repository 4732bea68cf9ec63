"""Running a campaign: the runs not done yet as tasks on Dask (``dask_engine``), a progress bar, and
the outputs when they are back: results.csv, the campaign's report and its figures."""

from __future__ import annotations

import math
import os
import shutil
import sys
import time
from pathlib import Path

from usvuav_msgs_py import params as P
from usvuav_sim.analysis.runs import read_metrics
from usvuav_sim.analysis.table1 import INDICES, UAV_KEYS, aggregate, write_results_csv
from usvuav_sim.campaign.plots import plot_figure, plot_tradeoff
from usvuav_sim.campaign.report import write_campaign_report
from usvuav_sim.campaign.spec import config_of, expand, grid_keys, load_campaign
from usvuav_sim.run.system import pid_domain_id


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
        line = (
            f"campaign [{'#' * fill}{'-' * (w - fill)}] {self.done}/{self.total} runs"
            f"{f' ({self.skipped} done before)' if self.skipped else ''} | {self._t(el)} elapsed"
            f" | ETA {self._t(eta) if self.done < self.total else '0m00s'}{' | ' + note if note else ''}"
        )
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
    return (run_dir / "metrics.json").is_file() and params.is_file() and params.read_text() == P.params_text(cfg)


def pending_tasks(camp: dict, specs: list, cfgs: list, out: Path, domain_base: int) -> tuple[list, list]:
    """The tasks (``dask_engine.run_remote``'s) of the runs of ``out`` not done (:func:`is_done`),
    and their run folders."""
    tasks, run_dirs = [], []
    for s, cfg in zip(specs, cfgs):
        d = out / s["name"]
        if is_done(d, cfg):
            continue
        block = {
            "name": camp["name"],
            "run": s["name"],
            "base": camp["base"],
            "scheme": s["scheme"],
            "seed": s["seed"],
            "grid": s["grid"],
        }
        tasks.append((block, cfg, camp["keep_bags"], camp["wall_limit_s"], domain_base))
        run_dirs.append(d)
    return tasks, run_dirs


def run_campaign(path, out=None, jobs=None, quiet=False, scheduler=None, security=None) -> dict:
    """Run (or resume) a campaign on Dask (``dask_engine``: a LocalCluster of ``jobs`` workers, or
    ``scheduler`` with ``security`` for a tls:// one, ``tls.security_of``); returns {out, runs, executed, skipped, aborted, results, report, plot}."""
    camp = load_campaign(path)
    specs = expand(camp)
    cfgs = [config_of(camp, s) for s in specs]  # every configuration validated before anything runs
    out = Path(out) if out else Path("runs") / "campaigns" / camp["name"]
    new = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(camp["path"], out / "campaign.yaml")
    jobs = max(1, int(jobs or os.cpu_count() or 1))
    tasks, run_dirs = pending_tasks(camp, specs, cfgs, out, _domain_base(jobs))
    skipped = len(specs) - len(tasks)
    bar = ProgressBar(len(specs), skipped, quiet)
    results = []
    if tasks:
        from usvuav_sim.campaign.dask_engine import SchedulerError, run_tasks

        def on_result(r):
            bar.step(f"{r['status']} {r['name']}" if r["status"] != "done" else "")

        try:
            results = run_tasks(tasks, run_dirs, min(jobs, len(tasks)), scheduler, on_result, quiet, security)
        except SchedulerError:  # refused before anything ran: leave no folder this call made
            bar.close()
            if new and [f.name for f in out.iterdir()] == ["campaign.yaml"]:
                shutil.rmtree(out)
            raise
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
    summary = {
        "out": str(out),
        "runs": len(specs),
        "executed": len(results),
        "skipped": skipped,
        "aborted": sum(r["status"] != "done" for r in results),
        "failed": sum(r["status"] == "failed" for r in results),
        "results": str(csv_path),
        "report": str(report),
        "plot": str(plot) if plot else None,
    }
    if not quiet:
        if summary["failed"]:
            print(
                f"campaign: {summary['failed']} run(s) failed (their workers died, or their environment failed): "
                "run the campaign again to run them",
                file=sys.stderr,
            )
        print(
            f"campaign: {summary['executed']} run(s) executed, {skipped} already done, {summary['aborted']} aborted; "
            f"{csv_path}, {report}" + (f", {plot}" if plot else ""),
            file=sys.stderr,
        )
    return summary


def collect_rows(camp: dict, specs: list, cfgs: list, out: Path) -> list:
    """One results.csv row per run done with its current configuration (``is_done``), in campaign
    order: a stale run whose re-run failed is left out, not reported as current."""
    keys = grid_keys(camp)
    rows = []
    for s, cfg in zip(specs, cfgs):
        d = out / s["name"]
        if not is_done(d, cfg):
            continue
        m = read_metrics(d / "metrics.json")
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
