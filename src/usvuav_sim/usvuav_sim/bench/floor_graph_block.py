"""Block ``floor_graph``: the real nodes' topic graph traced (:mod:`usvuav_sim.bench.floor_graph`),
then run ``repeats`` times by one forwarding process per node; before each run the graph with the
cores' arithmetic and as the bare nodes, after it the paired full system (see :mod:`usvuav_sim.bench`).
"""

from __future__ import annotations

import json
import statistics
import subprocess
from dataclasses import dataclass
from pathlib import Path

from usvuav_sim.bench.common import cpu_ms_per_step_total, env, py, run_json, window_block
from usvuav_sim.bench.proc import FLOOR_GRAPH, sampled_wait
from usvuav_sim.bench.stats import full_system_over_bare_nodes, pair_ratios, variant_ratios


@dataclass(frozen=True)
class _GraphRuns:
    """Runs of one traced graph (``floor_graph.topic_graph``, saved as ``graph_file``): one process per
    node on ROS domain ``domain``, ``warmup + steps + 1`` lock-step steps, their output in ``work``."""

    graph: dict
    graph_file: Path
    domain: int
    steps: int
    warmup: int
    work: Path

    @property
    def total(self) -> int:
        return self.steps + self.warmup + 1  # (the plant times steps warmup .. total - 1)

    def _start(self, tag: str, us: dict, io: bool) -> tuple:
        """Every node's process started: ({node: its output file}, [processes])."""
        outs, ps = {}, []
        for name in self.graph["nodes"]:
            outs[name] = self.work / f"graph{tag}_{name}.json"
            with open(outs[name], "w") as f:
                ps.append(
                    subprocess.Popen(
                        py(FLOOR_GRAPH)
                        + [
                            "--node",
                            name,
                            "--graph",
                            str(self.graph_file),
                            "--steps",
                            str(self.total),
                            "--warmup",
                            str(self.warmup),
                            "--work-us",
                            str(us.get(name, 0.0)),
                        ]
                        + (["--io", "--bag-dir", str(self.work / f"bag{tag}")] if io else []),
                        env=env(self.domain),
                        stdout=f,
                        start_new_session=True,
                    )
                )
        return outs, ps

    def run(self, tag: str, us: dict, io: bool = False) -> tuple:
        """One run of the graph, node -> ``us`` CPU microseconds a step, ``io`` (``floor_graph --io``):
        (run, window, processes, other load)."""
        from usvuav_sim.bench import floor_graph as FG

        outs, ps = self._start(tag, us, io)
        s = sampled_wait(ps, 150)
        res = []
        for name, f in outs.items():
            lines = f.read_text().strip().splitlines()
            res.append(
                json.loads(lines[-1]) if lines else {"node": name, "done": False, "published": {}, "delivered": {}}
            )
        owner = next(r for r in res if r["node"] == self.graph["clock_owner"])
        run = {
            "steps_per_s": owner.get("steps_per_s"),
            "all_done": all(r["done"] for r in res),
            **FG.delivered_per_step([r for r in res if r["published"] or r["delivered"]], self.graph, self.total),
        }
        window = window_block(s, owner["t0"], owner["t1"], self.steps) if owner.get("t1") else {}
        if window.get("processes"):
            run["cpu_ms_per_step"] = cpu_ms_per_step_total(window["processes"])
        return run, window, s.summary(self.total), s.window(s.timeline[0][0], s.timeline[-1][0]).get("other_load_cores")

    def variant(self, tag: str, us: dict, io: bool) -> dict:
        """A variant's run (the cores' arithmetic ``us``; ``io``: the bare nodes), as its repeat keeps it."""
        r, win = self.run(tag, us, io)[:2]
        return {
            **{k: r.get(k) for k in ("steps_per_s", "all_done", "cpu_ms_per_step")},
            # per process: all threads and the Python thread alone, ms a step
            "processes": {
                n: {
                    "cpu_ms_per_step": p["cpu_ms_per_step"],
                    "main_ms_per_step": round(1000 * p["main_thread_cpu_s"] / self.steps, 3)
                    if p.get("main_thread_cpu_s") is not None
                    else None,
                }
                for n, p in (win.get("processes") or {}).items()
            },
        }


def _trace(scenario: str, seed, domain: int, work: Path) -> tuple:
    """The real nodes of ``scenario`` traced (``floor_graph --trace``): (graph, its file, the block so
    far); the graph is {} when the trace failed."""
    cmd = py(FLOOR_GRAPH) + ["--trace", scenario] + (["--seed", str(seed)] if seed is not None else [])
    graph_file = work / "graph.json"
    tr = run_json(cmd, domain, graph_file, 120)
    block = {
        "how": "the topic graph of the real nodes traced in a short run (bench/floor_graph.py), then one "
        "process per node with the same publishers, raw subscriptions and QoS, publishing real messages' "
        "bytes in lock-step (deliveries counted per topic), no models, no control, no bag",
        "scenario": scenario,
        "trace_returncode": tr["returncode"],
    }
    return tr["json"], graph_file, block


def _bare_nodes_error(graph: dict) -> str | None:
    """Why the bare nodes cannot replay the graph (what ``--io`` cannot encode or decode), None if they can:
    checked once, here."""
    from usvuav_sim.bench import floor_graph as FG

    try:
        for g in graph["nodes"].values():
            FG.io_encoders(g)
    except ValueError as e:
        return str(e)
    return None


def _repeat(runs: _GraphRuns, rep: int, with_cores: dict | None, bare_error: str | None, pair) -> tuple:
    """Repeat ``rep``: first the variants (the graph with the cores' arithmetic in its nodes, and the bare
    nodes: that and the messages' I/O; their order alternates), then the floor graph, then its pair.
    Returns the floor graph's (run, window, processes, other load), the variants and the pair in its run."""
    order = ("with_cores", "bare_nodes") if rep % 2 == 0 else ("bare_nodes", "with_cores")
    variants = {
        key: runs.variant(f"{rep}_{key}", with_cores, key == "bare_nodes")
        for key in (order if with_cores else ())
        if not (key == "bare_nodes" and bare_error)
    }
    run, window, summary, load = runs.run(str(rep), {})
    run.update(variants)
    if pair is not None:
        run["paired_full_system"] = pair(rep)
    return run, window, summary, load


def _summary(
    graph: dict, runs: list, windows: list, procs: list, other: list, steps: int, warmup: int, repeats: int
) -> dict:
    """The block's numbers over the repeats: the median run's CPU window and processes."""
    rates = [r["steps_per_s"] for r in runs if r["steps_per_s"]]
    med = sorted(range(len(runs)), key=lambda i: runs[i]["steps_per_s"] or 0)[len(runs) // 2]
    return {
        "graph": {
            "totals": graph["totals"],
            "rules": {n: f"{g['rule']} (lead {g['lead']})" for n, g in graph["nodes"].items()},
            "topics": graph["topics"],
        },
        "steps_per_s": statistics.median(rates) if rates else None,
        "steps_per_s_min": min(rates) if rates else None,
        "steps_per_s_max": max(rates) if rates else None,
        "repeats": repeats,
        "steps": steps,
        "warmup_steps": warmup,
        "runs": runs,
        "all_done": all(r["all_done"] for r in runs),
        "lockstep_cpu": windows[med],
        "processes": procs[med],
        "other_load_cores": max((o for o in other if o is not None), default=None),
        "other_load_cores_timed": windows[med].get("other_load_cores"),
    }


def measure_floor_graph(
    scenario: str,
    seed,
    domain: int,
    steps: int,
    warmup: int,
    repeats: int,
    work: Path,
    pair=None,
    with_cores: dict | None = None,
) -> dict:
    """The real nodes' topic graph traced (``floor_graph.topic_graph``), then run ``repeats`` times by
    six forwarding processes for ``warmup + steps`` lock-step steps (the last ``steps`` timed).

    ``pair`` (``full_system.paired_full_system``): run after each repeat, right after it, so that each floor-graph
    run has a full-system run beside it in time. This VM's speed moves by a quarter within seconds and
    by half within minutes (the same full-system run gave 390 to 829 steps/s within an hour), so a
    ratio of two measurements minutes apart says little; ``pair_ratios`` and their median say more.

    ``with_cores`` (node -> CPU us a step, ``cores.cores_work_by_node``): before each repeat, the graph runs
    once with each node spending that much (``floor_graph.burn_cpu``), so the repeat and its pair stay
    adjacent: ``with_cores_ratios`` say what the cores' arithmetic alone costs the floor graph, the
    ceiling of ``full_system_over_floor_graph``. With it, the graph also runs as the bare nodes
    (``floor_graph --io``: that arithmetic and every message decoded, encoded, recorded as our nodes
    do): ``bare_nodes_ratios``, and ``full_system_over_bare_nodes`` with a pair. The two variants
    alternate in order from repeat to repeat."""
    graph, graph_file, block = _trace(scenario, seed, domain, work)
    if not graph:
        return block
    graph_runs = _GraphRuns(graph, graph_file, domain, steps, warmup, work)
    bare_error = _bare_nodes_error(graph) if with_cores else None
    runs, procs, other, windows = [], [], [], []
    for rep in range(repeats):
        run, window, summary, load = _repeat(graph_runs, rep, with_cores, bare_error, pair)
        runs.append(run)
        windows.append(window)
        procs.append(summary)
        other.append(load)
    block.update(_summary(graph, runs, windows, procs, other, steps, warmup, repeats))
    if pair is not None:
        block["pair_ratios"] = pair_ratios(runs)
    if with_cores:
        block["with_cores_us_per_step"] = with_cores
        block["with_cores_ratios"] = variant_ratios(runs, "with_cores")
        block["bare_nodes_ratios"] = variant_ratios(runs, "bare_nodes")
        if bare_error:
            block["bare_nodes_error"] = bare_error
        if pair is not None:
            block["full_system_over_bare_nodes"] = full_system_over_bare_nodes(runs)
    return block
