"""Block ``free_run``: the scenario's free run (run.sh --free-run, one process per node) over its first
``sim_s`` seconds at each rate R of ``rates``, from the fastest down: per R the deadline misses of every
node (metrics.json's ``timing``), the plant's pace misses and the wall time it dropped, the command
latency at the vehicles; the highest R that missed no deadline, and the latency distribution at R = 1."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import yaml

from usvuav_sim.bench.common import env, py
from usvuav_sim.bench.proc import run_tree

RATES = (32.0, 16.0, 8.0, 4.0, 2.0, 1.0)


def _scenario_file(scenario: str, sim_s: float, work: Path) -> Path:
    """The scenario with plant.max_steps cut to ``sim_s`` seconds, as a file in ``work``."""
    from usvuav_msgs_py.params import load_config, scenario_path

    dt = load_config(scenario)["plant"]["control_period_s"]
    data = yaml.safe_load(scenario_path(scenario).read_text()) or {}
    plant = data.setdefault("plant", {}).setdefault("ros__parameters", {})
    plant["max_steps"] = int(round(sim_s / dt))
    out = work / f"free_run_{Path(scenario).stem}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _rate_row(m: dict, rate: float, wall_s: float) -> dict:
    t = m.get("timing", {})
    nodes = {n: v.get("deadline_misses", 0) for n, v in t.items() if "deadline_misses" in v}
    plant = t.get("plant", {})
    row = {
        "rate": rate,
        "sim_time_s": m.get("sim_time_s"),
        "wall_s": round(wall_s, 2),
        # sim time over the wall time from the clock's start to its end (start-up and shutdown left out)
        "achieved_rate": round(m["sim_time_s"] / plant["run_wall_s"], 2) if plant.get("run_wall_s") else None,
        "deadline_misses": nodes,
        "misses_total": sum(nodes.values()),
        "dropped_wall_s": plant.get("dropped_wall_s"),
        "aborted": m.get("aborted", True),
    }
    for v in ("usv", "uav"):
        if f"{v}_latency_ms" in plant:
            row[f"{v}_latency_ms"] = plant[f"{v}_latency_ms"]
    row["compute_max_ms"] = {n: v["compute_ms"]["max"] for n, v in t.items() if "compute_ms" in v}
    return row


def measure_free_run(scenario: str, seed, domain: int, work: Path, sim_s: float, rates=RATES) -> dict:
    """The block (module docstring); each run through the launcher with --free-run --rate R."""
    from usvuav_sim.run import launcher

    scen = _scenario_file(scenario, sim_s, work)
    rows = []
    for rate in rates:
        run_dir = work / f"free_run_r{rate:g}"
        cmd = py(launcher.__name__) + ["--scenario", str(scen), "--out", str(run_dir), "--quiet"]
        cmd += ["--free-run", "--rate", f"{rate:g}"] + (["--seed", str(seed)] if seed is not None else [])
        with open(work / f"free_run_r{rate:g}.out", "w") as out:
            r = run_tree(cmd, env(domain), 120 + 3 * sim_s / rate, stdout=out, stderr=subprocess.STDOUT)
        mf = run_dir / "metrics.json"
        m = json.loads(mf.read_text()) if mf.is_file() else {}
        rows.append({**_rate_row(m, rate, r["wall_s"]), "other_load_cores": r["other_load_cores"]})
    clean = [row["rate"] for row in rows if row["misses_total"] == 0 and not row["aborted"]]
    return {
        "scenario": scenario,
        "sim_s": sim_s,
        "how": "python -m usvuav_sim.run.launcher --free-run --rate R (what scripts/run.sh --free-run execs), "
        "one process per node, recording on; deadline misses and latencies from metrics.json's timing",
        "rates": rows,
        "highest_rate_without_misses": max(clean) if clean else None,
    }
