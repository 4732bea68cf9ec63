"""What the measurements share: a child's command and environment, its JSON line, the lock-step
window of a sampled run, the plant's log, and the block of a closed-loop run."""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path

from usvuav_sim.bench.proc import run_tree


def env(domain: int) -> dict:
    """A child's environment: this one on ROS domain ``domain``, unbuffered, localhost discovery
    unless set."""
    e = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    e.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return e


def py(module: str, profile_to: Path | None = None) -> list:
    """``python -m module``, under cProfile (its .prof file ``profile_to``) if given."""
    if profile_to is not None:
        return [sys.executable, "-m", "cProfile", "-o", str(profile_to), "-m", module]
    return [sys.executable, "-m", module]


def run_json(cmd, domain, out_path: Path, timeout) -> dict:
    """Run ``cmd`` sampled (``run_tree``), its stdout into ``out_path``: its last line (JSON, {} if it
    failed), its processes (the direct child's from wait4 where that is more), its exit code."""
    with open(out_path, "w") as out:
        r = run_tree(cmd, env(domain), timeout, stdout=out)
    lines = out_path.read_text().strip().splitlines()
    js = json.loads(lines[-1]) if lines and r["returncode"] == 0 else {}
    procs = r["sampler"].summary(js.get("steps"))
    ru = r["rusage"]
    if ru is not None and procs:  # the direct child: exact numbers from wait4
        first = next(iter(procs.values()))
        first["peak_rss_mb"] = round(max(first["peak_rss_mb"], ru.ru_maxrss / 1024), 1)
        first["cpu_s"] = round(max(first["cpu_s"], ru.ru_utime + ru.ru_stime), 2)
    return {
        "json": js,
        "processes": procs,
        "returncode": r["returncode"],
        "wall_s": r["wall_s"],
        "other_load_cores": r["other_load_cores"],
    }


_LOG_STAMP = re.compile(r"\[(\d+\.\d+)\] \[plant\]: (.*)")


def plant_log(log: Path) -> tuple[float | None, float | None, int | None]:
    """(start stamp, end stamp, steps) from the plant's "starting lock-step" and
    "run ends ... after N steps" log lines."""
    t_start = t_end = steps = None
    for line in log.read_text(errors="replace").splitlines():
        m = _LOG_STAMP.search(line)
        if not m:
            continue
        if "all nodes up, starting" in m.group(2):
            t_start = float(m.group(1))
        elif m.group(2).startswith("run ends"):
            t_end = float(m.group(1))
            n = re.search(r"after (\d+) steps", m.group(2))
            steps = int(n.group(1)) if n else None
    return t_start, t_end, steps


def bag_mb(run_dir: Path) -> float:
    """Size of the run's bag folder [MiB]."""
    return sum(f.stat().st_size for f in (run_dir / "bag").rglob("*") if f.is_file()) / 2**20


def run_block(
    m: dict, steps: int, lockstep: float | None, run_dir: Path, procs: dict, plant_steps: int | None = None
) -> dict:
    """steps: what the plant ran (its log), else what the bag holds; the bag's count beside it."""
    sim = m.get("sim_time_s", 0.0)
    bag = bag_mb(run_dir) if (run_dir / "bag").exists() else 0.0
    bag_steps = m.get("steps", 0)
    steps = plant_steps or steps
    return {
        "steps": steps,
        "bag_steps": bag_steps,
        "bag_complete": bag_steps == steps,
        "sim_time_s": sim,
        "lockstep_s": lockstep,
        "steps_per_s": steps / lockstep if lockstep else None,
        "sim_time_factor": sim / lockstep if lockstep else None,
        "wall_time_s": m.get("wall_time_s"),
        "startup_and_shutdown_s": m["wall_time_s"] - lockstep if lockstep and "wall_time_s" in m else None,
        "aborted": m.get("aborted"),
        "reason": m.get("reason"),
        "lost_commands": m.get("usv", {}).get("lost_commands"),
        "bag_mb": round(bag, 2),
        "bag_mb_per_sim_min": round(bag / (sim / 60), 3) if sim else None,
        "peak_rss_mb_max": max((p["peak_rss_mb"] for p in procs.values()), default=None),
        "peak_rss_mb_sum": round(sum(p["peak_rss_mb"] for p in procs.values()), 1),
        "cpu_s_sum": round(sum(p["cpu_s"] for p in procs.values()), 2),
        "processes": procs,
    }


def window_block(sampler, t_start: float, t_end: float, steps: int) -> dict:
    """The sampler's window t_start..t_end (unix times), with each process's CPU ms a step."""
    w = sampler.window(t_start, t_end)
    for p in w.get("processes", {}).values():
        p["cpu_ms_per_step"] = round(1000 * p["cpu_s"] / steps, 3) if steps else None
    w["note"] = (
        "CPU and largest sampled RSS of each process between the plant's start and end log lines "
        "(0.25 s sampling): the run itself, without the metrics computed after it"
    )
    return w


def cpu_ms_per_step_total(processes: dict) -> float | None:
    """The CPU ms a step of the processes of a lock-step window (``window_block``), added up without
    the launcher's (its progress line is not a node); None for an empty window."""
    if not processes:
        return None
    return round(sum(p["cpu_ms_per_step"] or 0 for k, p in processes.items() if k != "launcher"), 3)
