"""Blocks ``full_system`` and ``viz``: the launcher (what scripts/run.sh execs) with every node in a
process of its own, timed by the plant's log lines; ``viz`` with ``--viz`` and a Foxglove viewer
reading. And the floor graph's pairs' full system, capped at as many steps as the floor graph.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from usvuav_sim.bench.common import cpu_ms_per_step_total, env, plant_log, py, run_block, window_block
from usvuav_sim.bench.proc import run_tree


def measure_full_system(scenario: str, seed, domain: int, work: Path, timeout: float, viz: bool = False) -> dict:
    """The full system as run.sh runs it; ``viz``: with ``--viz`` and a Foxglove viewer
    (`usvuav_sim.viz.viewer`) subscribed to every topic and reading throughout."""
    name = "viz" if viz else "full_system"
    run_dir = work / name
    from usvuav_sim.run import launcher

    cmd = py(launcher.__name__) + ["--scenario", scenario, "--out", str(run_dir), "--quiet"]
    cmd += ["--seed", str(seed)] if seed is not None else []
    viewer = None
    if viz:
        from usvuav_sim.viz.bridge import check_viz_address
        from usvuav_sim.viz.viewer import watch_in_thread

        port = check_viz_address("127.0.0.1", 0)
        cmd += ["--viz", "--viz-port", str(port)]
        viewer = watch_in_thread(port, timeout_s=timeout)
    with open(work / f"{name}.out", "w") as out:
        r = run_tree(cmd, env(domain), timeout, stdout=out, stderr=subprocess.STDOUT)
    m = json.loads((run_dir / "metrics.json").read_text()) if (run_dir / "metrics.json").is_file() else {}
    t_start, t_end, plant_steps = (
        plant_log(run_dir / "logs" / "plant.log") if (run_dir / "logs" / "plant.log").is_file() else (None, None, None)
    )
    lockstep = t_end - t_start if t_start is not None and t_end is not None else None
    steps = plant_steps or m.get("steps", 0)
    procs = r["sampler"].summary(steps)
    block = {
        "scenario": scenario,
        "how": "python -m usvuav_sim.run.launcher (what scripts/run.sh execs), one process "
        "per node, recording on; lock-step part from the plant log's start and end lines",
        **run_block(m, steps, lockstep, run_dir, procs, plant_steps),
        "run_sh_wall_s": round(r["wall_s"], 2),
        "returncode": r["returncode"],
        "other_load_cores": r["other_load_cores"],
    }
    if lockstep:
        w = block["lockstep_cpu"] = window_block(r["sampler"], t_start, t_end, steps)
        block["other_load_cores"] = w.get("other_load_cores")
        nodes = {k: v for k, v in w.get("processes", {}).items() if k != "launcher"}
        block["busiest_process"] = max(nodes, key=lambda k: nodes[k]["cpu_s"]) if nodes else None
    if viewer is not None:
        thread, seen = viewer
        thread.join(30.0)
        got = sum(seen["counts"].values())
        block["viewer"] = {
            "how": "a Foxglove WebSocket client (usvuav_sim.viz.viewer) subscribed to every "
            "advertised topic, reading from before step 0 to the end",
            "topics_subscribed": seen["subscribed"],
            "messages_received": got,
            "time_messages": seen["times"],
            "error": seen["error"],
            "per_topic": seen["counts"],
        }
    return block


def capped_scenario_file(scenario: str, max_steps: int, work: Path) -> Path:
    """A copy of the scenario's file with ``plant.max_steps`` set: the full system of the floor
    graph's pairs, run for as many steps as the floor graph."""
    import yaml

    from usvuav_msgs_py.params import read_yaml_mapping, scenario_path

    data = read_yaml_mapping(scenario_path(scenario), "scenario")
    plant = data.setdefault("plant", {}).setdefault("ros__parameters", {})
    plant["max_steps"] = max_steps
    out = work / f"{Path(scenario).stem}_capped.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def paired_full_system(scenario: str, seed, domain: int, max_steps: int, work: Path):
    """The callable ``measure_floor_graph`` runs after each of its repeats: the full system (as
    ``measure_full_system``) for ``max_steps`` steps; its steps/s and CPU ms a step."""
    capped = capped_scenario_file(scenario, max_steps, work)

    def run(rep: int) -> dict:
        d = work / f"pair{rep}"
        d.mkdir(parents=True, exist_ok=True)
        b = measure_full_system(str(capped), seed, domain, d, 300)
        return {
            "steps": b.get("steps"),
            "steps_per_s": b.get("steps_per_s"),
            "returncode": b.get("returncode"),
            "cpu_ms_per_step": cpu_ms_per_step_total(b.get("lockstep_cpu", {}).get("processes", {})),
        }

    return run
