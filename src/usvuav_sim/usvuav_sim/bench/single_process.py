"""Block ``single_process``: the same run with every node in one process on one executor
(``python -m usvuav_sim.run.single_process``), timed by the same two plant log lines; and whether its
metrics are the full system's."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from usvuav_sim.bench.common import env, plant_log, py, run_block, window_block
from usvuav_sim.bench.proc import run_tree


def measure_single_process(
    scenario: str, seed, domain: int, work: Path, timeout: float, profile_to: Path | None
) -> dict:
    """The single-process run of ``scenario`` (under cProfile if ``profile_to``), sampled."""
    run_dir = work / "single_process"
    # not --quiet: the plant's start and end log lines (on stderr here) time the lock-step part
    from usvuav_sim.run import single_process

    cmd = py(single_process.__name__, profile_to) + ["--scenario", scenario, "--out", str(run_dir)]
    cmd += ["--seed", str(seed)] if seed is not None else []
    log = work / "single_process.out"
    with open(log, "w") as out:
        r = run_tree(cmd, env(domain), timeout, stdout=out, stderr=subprocess.STDOUT)
    m = json.loads((run_dir / "metrics.json").read_text()) if (run_dir / "metrics.json").is_file() else {}
    sp = m.get("single_process", {})
    t_start, t_end, plant_steps = plant_log(log)
    steps = plant_steps or sp.get("steps") or m.get("steps", 0)
    procs = r["sampler"].summary(steps)
    lockstep = t_end - t_start if t_start is not None and t_end is not None else sp.get("lockstep_s")
    ru = r["rusage"]
    if ru is not None and "single_process" in procs:
        procs["single_process"]["peak_rss_mb"] = round(
            max(procs["single_process"]["peak_rss_mb"], ru.ru_maxrss / 1024), 1
        )
        procs["single_process"]["cpu_s"] = round(max(procs["single_process"]["cpu_s"], ru.ru_utime + ru.ru_stime), 2)
    block = {
        "scenario": scenario,
        "how": "python -m usvuav_sim.run.single_process: every node in one process, one "
        "Context, one EventsExecutor, recording on; lock-step part from the plant's start and end log lines",
        **run_block(m, steps, lockstep, run_dir, procs, steps),
        "returncode": r["returncode"],
        "other_load_cores": r["other_load_cores"],
        "lockstep_s_reported_by_run": sp.get("lockstep_s"),
    }
    if t_start is not None and t_end is not None:
        block["lockstep_cpu"] = window_block(r["sampler"], t_start, t_end, steps)
        block["other_load_cores"] = block["lockstep_cpu"].get("other_load_cores")
    if profile_to is not None:
        block["profiled"] = str(profile_to)
    return block


def metrics_equal(work: Path) -> bool | None:
    """Whether the single process's metrics are the full system's (steps, sim time, the indexes of
    both vehicles); None unless both ran."""
    a, b = work / "full_system" / "metrics.json", work / "single_process" / "metrics.json"
    if not (a.is_file() and b.is_file()):
        return None
    ma, mb = json.loads(a.read_text()), json.loads(b.read_text())
    keys = ("steps", "sim_time_s", "usv", "uav")
    return all(ma.get(k) == mb.get(k) for k in keys)
