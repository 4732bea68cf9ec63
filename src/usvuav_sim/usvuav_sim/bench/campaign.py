"""Block ``campaign``: one small campaign on a LocalCluster of N workers (the engine campaigns use,
``dask_engine``), and the scheduler's cost per task on that same cluster.

``python -m usvuav_sim.bench.campaign --workers N --runs R --out DIR`` (what bench.sh starts for 1
and then 2 workers, that pair five times in turn: :func:`measure_campaign`) prints one JSON line:

- ``cluster_start_s``: LocalCluster and Client up, every worker connected;
- ``idle_t0``, ``idle_t1``: then, from 1 s on, IDLE_S seconds of nothing (unix times), in which bench.sh's
  sampler measures what the idle cluster and client cost (``idle_cores``: their polling, which on
  a 2-core machine comes out of the runs' share);
- ``overhead``: no-op tasks on the idle cluster: ``ms_per_task`` with ``tasks`` of them in flight
  at once (``client.map``: the scheduler's, the workers' and the client's work per task when they
  are pipelined) and ``round_trip_ms`` one at a time (``submit(...).result()``: submission to
  result, what a worker waits between two runs);
- ``runs_wall_s``: the R runs (single-process mode, as a campaign runs them), from their
  submission to the last result written, and ``runs_per_min`` from it.

:func:`estimate` (pure) scales those numbers to a campaign on many hosts.
"""

from __future__ import annotations

import json
import math
import statistics
import time
from pathlib import Path

from usvuav_sim.bench.common import env, py
from usvuav_sim.bench.proc import CAMPAIGN, run_tree
from usvuav_sim.bench.stats import median_index

IDLE_S = 3.0  # the idle window after the cluster's start [s]


def _noop(i):
    return None


def campaign_yaml(scenario: str, runs: int, max_steps: int | None) -> str:
    """The bench's campaign: ``runs`` seeds of ``scenario`` (no grid, the scenario's scheme)."""
    fixed = f"set: {{plant.max_steps: {max_steps}}}\n" if max_steps else ""
    return f"name: bench\nbase: {scenario}\nseeds: {{from: 1, to: {runs}}}\nwall_limit_s: 300\n{fixed}"


def task_overhead(client, tasks: int) -> dict:
    """The scheduler's cost per task, from no-op tasks (see the module docstring)."""
    client.gather(client.map(_noop, range(20), pure=False))  # warm: the function known, the workers in use
    t0 = time.perf_counter()
    client.gather(client.map(_noop, range(tasks), pure=False))
    many = (time.perf_counter() - t0) / tasks
    one_at_a_time = max(20, tasks // 20)
    t0 = time.perf_counter()
    for i in range(one_at_a_time):
        client.submit(_noop, i, pure=False).result()
    one = (time.perf_counter() - t0) / one_at_a_time
    return {
        "tasks": tasks,
        "ms_per_task": round(1000 * many, 3),
        "round_trip_tasks": one_at_a_time,
        "round_trip_ms": round(1000 * one, 3),
    }


def campaign_part(
    workers: int, runs: int, scenario: str, out: Path, overhead_tasks: int, max_steps: int | None, domain_base: int
) -> dict:
    """The campaign of :func:`campaign_yaml` on a LocalCluster of ``workers`` (see the module docstring)."""
    from usvuav_sim.campaign import engine, spec
    from usvuav_sim.campaign.dask_engine import dask_client, run_on

    out.mkdir(parents=True, exist_ok=True)
    f = out / "campaign.yaml"
    f.write_text(campaign_yaml(scenario, runs, max_steps))
    camp = spec.load_campaign(f)
    specs = spec.expand(camp)
    tasks, run_dirs = engine.pending_tasks(camp, specs, [spec.config_of(camp, s) for s in specs], out, domain_base)
    t0 = time.perf_counter()
    with dask_client(workers) as client:
        client.wait_for_workers(workers, timeout=60)
        cluster_start = time.perf_counter() - t0
        time.sleep(1.0)  # (the workers' own start-up settles)
        idle_t0 = time.time()
        time.sleep(IDLE_S)
        idle_t1 = time.time()
        overhead = task_overhead(client, overhead_tasks)
        t_runs, unix0 = time.perf_counter(), time.time()
        results = run_on(client, tasks, run_dirs, lambda r: None)
        runs_wall, unix1 = time.perf_counter() - t_runs, time.time()
    steps = [json.loads((d / "metrics.json").read_text())["steps"] for d in run_dirs if (d / "metrics.json").is_file()]
    return {
        "workers": workers,
        "runs": len(tasks),
        "done": sum(r["status"] == "done" for r in results),
        "aborted": sum(r["status"] == "aborted" for r in results),
        "failed": sum(r["status"] == "failed" for r in results),
        "steps_per_run": statistics.mean(steps) if steps else None,
        "cluster_start_s": round(cluster_start, 3),
        "idle_t0": idle_t0,
        "idle_t1": idle_t1,
        "overhead": overhead,
        "runs_wall_s": round(runs_wall, 3),
        "runs_per_min": round(60 * len(tasks) / runs_wall, 2),
        "task_wall_s_mean": round(statistics.mean(r["wall_s"] for r in results if "wall_s" in r), 3)
        if any("wall_s" in r for r in results)
        else None,
        "t0": unix0,
        "t1": unix1,
    }


def estimate(
    runs_per_min_per_core: float, ms_per_task: float, runs: int = 10_000, hosts: int = 10, cores: int = 8
) -> dict:
    """Wall time of ``runs`` runs on ``hosts`` x ``cores`` single-threaded workers, one per core.

    The runs: ``runs / (hosts cores)`` waves (rounded up) of one run per worker, each as long as a
    run on a core of a busy host (``60 / runs_per_min_per_core`` s). The scheduler handles a task
    in ``ms_per_task`` (its work per task, one task after another on its one event loop): it keeps
    up while that is shorter than the time between two results, ``run_s / workers``; else it is the
    bottleneck and the campaign takes ``runs ms_per_task``.
    """
    workers = hosts * cores
    run_s = 60.0 / runs_per_min_per_core
    waves = math.ceil(runs / workers)
    compute_s = waves * run_s
    scheduler_s = runs * ms_per_task / 1000
    return {
        "runs": runs,
        "hosts": hosts,
        "cores_per_host": cores,
        "workers": workers,
        "run_s": round(run_s, 3),
        "waves": waves,
        "compute_s": round(compute_s, 1),
        "scheduler_busy_s": round(scheduler_s, 1),
        "scheduler_load": round(scheduler_s / compute_s, 3),
        "wall_s": round(max(compute_s, scheduler_s), 1),
    }


def measure_campaign(
    scenario: str, runs: int, max_steps: int | None, overhead_tasks: int, domain_base: int, work: Path, repeats: int = 5
) -> dict:
    """The same small campaign on a LocalCluster of 1 and of 2 workers (:func:`campaign_part`), each in
    a process of its own, sampled; runs per minute, their ratio, the per-task overhead, and the
    10,000-run estimate from them (:func:`estimate`).

    The pair (1 worker, then 2) is measured ``repeats`` times in turn: this VM's speed changes from
    one minute to the next (one worker ran 51 to 100 runs a minute within an hour, and single
    pairs' ratios went from 0.75 to 3.02 on one day), so one pair says little. ``two_over_one`` is
    the median of the pairs' ratios (``two_over_one_pairs`` each), ``by_workers`` the pair that
    gave it."""
    block = {
        "how": f"{runs} single-process runs of {scenario} (seeds 1..{runs}) as one campaign on a LocalCluster "
        "of N single-threaded workers (campaign/dask_engine.py, as campaign.sh); runs per minute from their "
        "submission to the last result written; per-task overhead from no-op tasks on the same cluster; "
        f"1 then 2 workers, {repeats} times in turn, the median pair's ratio",
        "scenario": scenario,
        "runs": runs,
        "max_steps": max_steps,
        "repeats": repeats,
        "by_workers": {},
    }
    pairs = []
    for rep in range(repeats):
        pair = {}
        for n in (1, 2):
            out = work / f"campaign_{rep}_{n}"
            cmd = py(CAMPAIGN) + [
                "--workers",
                str(n),
                "--runs",
                str(runs),
                "--out",
                str(out),
                "--scenario",
                scenario,
                "--overhead-tasks",
                str(overhead_tasks),
                "--domain-base",
                str(domain_base),
            ]
            cmd += ["--max-steps", str(max_steps)] if max_steps else []
            with open(work / f"campaign_{rep}_{n}.json", "w") as f:
                r = run_tree(cmd, env(domain_base), 600, stdout=f)
            lines = (work / f"campaign_{rep}_{n}.json").read_text().strip().splitlines()
            part = json.loads(lines[-1]) if lines and r["returncode"] == 0 else {"returncode": r["returncode"]}
            if "t1" in part:
                w = r["sampler"].window(part["t0"], part["t1"])
                part.update(cores_busy=w.get("cores_busy"), other_load_cores=w.get("other_load_cores"))
                part["idle_cores"] = r["sampler"].window(part["idle_t0"], part["idle_t1"]).get("cores_busy")
            pair[str(n)] = part
        one, two = (pair[k].get("runs_per_min") for k in ("1", "2"))
        pairs.append((round(two / one, 3) if one and two else None, pair))
    block["two_over_one_pairs"] = [p[0] for p in pairs]
    i = median_index(block["two_over_one_pairs"])
    if i is not None:
        ratio, pair = pairs[i]
        block["by_workers"] = pair
        one, two = pair["1"]["runs_per_min"], pair["2"]["runs_per_min"]
        over = pair["2"]["overhead"]
        block.update(
            runs_per_min_1_worker=one,
            runs_per_min_2_workers=two,
            two_over_one=ratio,
            task_overhead_ms=over["ms_per_task"],
            task_round_trip_ms=over["round_trip_ms"],
            # one run per core of a busy host: the 2-worker rate per worker
            estimate_10000_runs=estimate(two / 2, over["ms_per_task"]),
        )
    else:
        block["by_workers"] = pairs[-1][1] if pairs else {}
    block["other_load_cores"] = max(
        (p.get("other_load_cores") or 0 for _, pair in pairs for p in pair.values()), default=None
    )
    return block


def main(argv=None) -> None:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m usvuav_sim.bench.campaign")
    ap.add_argument("--workers", type=int, required=True)
    ap.add_argument("--runs", type=int, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--scenario", default="ship_short")
    ap.add_argument("--max-steps", type=int, help="cap every run at this many steps")
    ap.add_argument("--overhead-tasks", type=int, default=1000)
    ap.add_argument(
        "--domain-base", type=int, default=1, help="first ROS domain the workers try (dask_engine.claim_domain)"
    )
    args = ap.parse_args(argv)
    print(
        json.dumps(
            campaign_part(
                args.workers, args.runs, args.scenario, args.out, args.overhead_tasks, args.max_steps, args.domain_base
            )
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
