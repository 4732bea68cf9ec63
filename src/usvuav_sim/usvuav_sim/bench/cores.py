"""Block ``cores``: the ROS-free closed loop (:mod:`usvuav_sim.run.closed_loop`) in a plain Python
loop, timed per part, and the node of the full system that computes each part.

``python -m usvuav_sim.bench.cores --scenario NAME`` runs it and prints one JSON line (no rclpy
imported: the line says so); :func:`measure_cores` starts it, sampled, in the bench's process.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from usvuav_sim.bench.common import py, run_json
from usvuav_sim.bench.proc import CORES


def run_cores(cfg: dict, wall_limit_s: float = 600.0) -> dict:
    """The ROS-free closed loop (:mod:`usvuav_sim.run.closed_loop`), timed per part, not recorded."""
    from usvuav_sim.run.closed_loop import ClosedLoop

    t_build = time.perf_counter()
    loop = ClosedLoop(cfg)
    t_build = time.perf_counter() - t_build
    parts = {}
    t0 = time.perf_counter()
    steps = loop.run(record=False, wall_limit_s=wall_limit_s, parts=parts)
    wall = time.perf_counter() - t0
    k = steps - 1
    if loop.uav is None:
        del parts["uav_controller"], parts["uav_model"]
    return {
        "steps": steps,
        "sim_time_s": k * loop.dt,
        "lockstep_s": wall,
        "steps_per_s": steps / wall,
        "sim_time_factor": k * loop.dt / wall,
        "finished": loop.finished,
        "build_s": t_build,
        "us_per_step": {n: round(1e6 * v / steps, 1) for n, v in parts.items()},
        "rclpy_imported": "rclpy" in sys.modules,
    }


def measure_cores(scenario: str, seed, work: Path, timeout: float, profile_to: Path | None) -> dict:
    """The cores of ``scenario`` in a process of their own (under cProfile if ``profile_to``)."""
    cmd = py(CORES, profile_to) + ["--scenario", scenario]
    cmd += ["--seed", str(seed)] if seed is not None else []
    res = run_json(cmd, 0, work / "cores.json", timeout)
    block = {
        "scenario": scenario,
        "how": "guidance LVS (+LVA), both controllers, quantizers, ship and quadrotor "
        "models, waves and wind called in a plain Python loop (no rclpy, no messages)",
        **res["json"],
        "processes": res["processes"],
        "returncode": res["returncode"],
        "other_load_cores": res["other_load_cores"],
    }
    block["peak_rss_mb"] = next(iter(res["processes"].values()), {}).get("peak_rss_mb")
    if profile_to is not None:
        block["profiled"] = str(profile_to)
    return block


# which node of the full system computes each part of the cores (closed_loop.PARTS)
NODE_OF_PART = {
    "environment": "plant",
    "ship_model": "plant",
    "uav_model": "plant",
    "guidance": "guidance",
    "usv_controller": "usv_controller",
    "uav_controller": "uav_controller",
    "quantizers": "quantizer_channel",
}


def cores_work_by_node(us_per_step: dict) -> dict:
    """The ``cores`` block's microseconds a step, per node of the full system that computes them (0.1 us);
    a part no node is known to compute is an error, not a microsecond lost."""
    unknown = set(us_per_step) - set(NODE_OF_PART)
    if unknown:
        raise ValueError(f"cores parts without a node: {sorted(unknown)}")
    out = dict.fromkeys((*dict.fromkeys(NODE_OF_PART.values()), "recorder"), 0.0)
    for part, v in us_per_step.items():
        out[NODE_OF_PART[part]] += float(v or 0.0)
    return {k: round(v, 1) for k, v in out.items()}


def main(argv=None) -> None:
    """``--scenario NAME``: its cores timed, one JSON line (what :func:`measure_cores` starts)."""
    import argparse

    from usvuav_sim.run.system import load_system_config

    ap = argparse.ArgumentParser(prog="python -m usvuav_sim.bench.cores")
    ap.add_argument("--scenario", required=True, help="scenario name or file")
    ap.add_argument("--seed", type=int, help="seed of the run (default: the scenario's)")
    args = ap.parse_args(argv)
    cfg = load_system_config(args.scenario, {"/**": {"seed": args.seed}} if args.seed is not None else None)
    print(json.dumps(run_cores(cfg)), flush=True)


if __name__ == "__main__":
    main()
