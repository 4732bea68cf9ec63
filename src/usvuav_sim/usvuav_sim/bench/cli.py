"""``python -m usvuav_sim.bench`` (what scripts/bench.sh execs): the command line, the blocks in
their order, bench.json and the table. The blocks: :mod:`usvuav_sim.bench`."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from usvuav_sim.bench.campaign import measure_campaign
from usvuav_sim.bench.cores import cores_work_by_node, measure_cores
from usvuav_sim.bench.floor_graph_block import measure_floor_graph
from usvuav_sim.bench.free_run import RATES, measure_free_run
from usvuav_sim.bench.full_system import measure_full_system, paired_full_system
from usvuav_sim.bench.machine import machine_info, versions
from usvuav_sim.bench.ring import measure_floor
from usvuav_sim.bench.single_process import measure_single_process, metrics_equal
from usvuav_sim.bench.stats import ratio_intervals, ratios
from usvuav_sim.bench.table import print_table

# the blocks, in the order they are measured
BLOCKS = ("floor", "floor_graph", "full_system", "viz", "single_process", "cores", "campaign", "free_run")


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="bench.sh", description="Benchmark the closed loop against the ROS floor (numbers only, no pass/fail)."
    )
    ap.add_argument("--out", type=Path, default=Path("bench.json"), help="where to write the results (bench.json)")
    ap.add_argument(
        "--quick",
        action="store_true",
        help="short scenario (ship_short), a short floor and floor graph, a 4-run campaign: ~70 s",
    )
    ap.add_argument(
        "--scenario",
        help="scenario of full_system, single_process and cores (default mission, with --quick ship_short)",
    )
    ap.add_argument("--seed", type=int, help="seed of the runs (default: the scenario's)")
    ap.add_argument("--only", default=",".join(BLOCKS), help="comma-separated subset of " + ", ".join(BLOCKS))
    ap.add_argument("--floor-steps", type=int, help="ring round trips timed (default 3000, --quick 1000)")
    ap.add_argument("--floor-repeats", type=int, help="ring runs (default 3, --quick 1)")
    ap.add_argument(
        "--graph-repeats",
        type=int,
        help="floor-graph runs, each followed by a full-system run of as "
        "many steps when full_system is measured too (default 5, --quick 1)",
    )
    ap.add_argument("--campaign-runs", type=int, help="runs of the campaign block (default 20, --quick 4)")
    ap.add_argument(
        "--campaign-repeats",
        type=int,
        help="times the campaign block's pair (1, then 2 workers) is measured (default 5, --quick 1)",
    )
    ap.add_argument("--keep", type=Path, help="keep the runs (bags, logs) in this folder")
    ap.add_argument(
        "--profile",
        type=Path,
        help="run single_process and cores under cProfile, .prof files here (their numbers are then not comparable)",
    )
    return ap


@dataclass(frozen=True)
class _Plan:
    """What this bench run measures and how: the command line with its defaults filled in."""

    only: frozenset
    scenario: str
    seed: int | None
    quick: bool
    floor_steps: int
    floor_repeats: int
    graph_repeats: int
    campaign_runs: int
    campaign_repeats: int
    domains: dict  # block -> ROS domain id
    profile: Path | None


def _plan(ap: argparse.ArgumentParser, args) -> _Plan:
    """The run's plan from ``args``; an unknown block in ``--only`` is refused."""
    from usvuav_sim.run.system import default_domain_id

    only = {s.strip() for s in args.only.split(",") if s.strip()}
    unknown = only - set(BLOCKS)
    if unknown:
        ap.error(f"--only: unknown {sorted(unknown)}")
    base = default_domain_id(7)
    domains = {
        k: (base + i) % 233
        for i, k in enumerate(
            ("floor", "floor_ip", "full_system", "single_process", "floor_graph", "campaign", "viz", "free_run")
        )
    }
    return _Plan(
        only=frozenset(only),
        scenario=args.scenario or ("ship_short" if args.quick else "mission"),
        seed=args.seed,
        quick=args.quick,
        floor_steps=args.floor_steps or (1000 if args.quick else 3000),
        floor_repeats=args.floor_repeats or (1 if args.quick else 3),
        graph_repeats=args.graph_repeats or (1 if args.quick else 5),
        campaign_runs=args.campaign_runs or (4 if args.quick else 20),
        campaign_repeats=args.campaign_repeats or (1 if args.quick else 5),
        domains=domains,
        profile=args.profile,
    )


def _settings(p: _Plan) -> dict:
    """bench.json's ``settings``."""
    return {
        "scenario": p.scenario,
        "seed": p.seed,
        "quick": p.quick,
        "floor_steps": p.floor_steps,
        "floor_repeats": p.floor_repeats,
        "graph_repeats": p.graph_repeats,
        "campaign_runs": p.campaign_runs,
        "campaign_repeats": p.campaign_repeats,
        "ros_domain_ids": p.domains,
        "profiled": bool(p.profile),
        "discovery_range": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"),
    }


def _work_dir(ap: argparse.ArgumentParser, keep: Path | None, graph_repeats: int) -> tuple:
    """(the folder the runs go to, the TemporaryDirectory to clean up or None): ``--keep``'s, which
    must not hold a run already, or a temporary one."""
    if keep:
        keep.mkdir(parents=True, exist_ok=True)
        for d in ("full_system", "viz", "single_process", *(f"pair{i}" for i in range(graph_repeats))):
            if (keep / d).exists():
                ap.error(f"--keep: {keep / d} exists")
        return keep, None
    tmp = tempfile.TemporaryDirectory(prefix="usvuav-bench-")
    return Path(tmp.name), tmp


def _say(what: str) -> None:
    """A progress line on stderr."""
    print(f"bench: {what}", file=sys.stderr, flush=True)


def _floor(p: _Plan, work: Path) -> dict:
    _say(f"floor ({p.floor_repeats} x {p.floor_steps} ring round trips)")
    return measure_floor(p.domains["floor"], p.floor_steps, 200, p.floor_repeats, work)


def _floor_graph(p: _Plan, work: Path) -> dict:
    then = ", each followed by the full system for as many" if "full_system" in p.only else ""
    _say(
        f"floor graph of {p.scenario} ({p.graph_repeats} x {p.floor_steps} steps{then}; before each, the "
        "graph with the cores' arithmetic and as the bare nodes)"
    )
    # with the full system asked too, each floor-graph run is followed by a full-system run of as
    # many steps (the pairs whose median is full_system_over_floor_graph)
    pair = (
        paired_full_system(p.scenario, p.seed, p.domains["full_system"], p.floor_steps + 200, work)
        if "full_system" in p.only
        else None
    )
    # and, before that, by the floor graph with the cores' arithmetic in its nodes (their us a step
    # measured now), and with it and the messages' I/O
    cores_us = measure_cores(p.scenario, p.seed, work, 300, None).get("us_per_step")
    return measure_floor_graph(
        p.scenario,
        p.seed,
        p.domains["floor_graph"],
        p.floor_steps,
        200,
        p.graph_repeats,
        work,
        pair,
        with_cores=cores_work_by_node(cores_us) if cores_us else None,
    )


def _full_system(p: _Plan, work: Path) -> dict:
    _say(f"full system, scenario {p.scenario}")
    return measure_full_system(p.scenario, p.seed, p.domains["full_system"], work, 900)


def _viz(p: _Plan, work: Path) -> dict:
    _say(f"full system with --viz and a viewer reading, scenario {p.scenario}")
    return measure_full_system(p.scenario, p.seed, p.domains["viz"], work, 900, viz=True)


def _single_process(p: _Plan, work: Path) -> dict:
    _say(f"single process, scenario {p.scenario}")
    return measure_single_process(
        p.scenario,
        p.seed,
        p.domains["single_process"],
        work,
        900,
        p.profile / "single_process.prof" if p.profile else None,
    )


def _cores(p: _Plan, work: Path) -> dict:
    _say(f"cores, scenario {p.scenario}")
    return measure_cores(p.scenario, p.seed, work, 900, p.profile / "cores.prof" if p.profile else None)


def _free_run(p: _Plan, work: Path) -> dict:
    sim_s, rates = (10.0, (8.0, 1.0)) if p.quick else (120.0, RATES)
    _say(f"free run of {p.scenario}'s first {sim_s:g} s at R = {', '.join(f'{r:g}' for r in rates)}")
    return measure_free_run(p.scenario, p.seed, p.domains["free_run"], work, sim_s, rates)


def _campaign(p: _Plan, work: Path) -> dict:
    _say(f"campaign of {p.campaign_runs} ship_short runs on 1, then 2 workers, {p.campaign_repeats} times")
    return measure_campaign(
        "ship_short",
        p.campaign_runs,
        100 if p.quick else None,
        200 if p.quick else 1000,
        p.domains["campaign"],
        work,
        p.campaign_repeats,
    )


# each block's measurement, by its name in BLOCKS
_MEASURE = {
    "floor": _floor,
    "floor_graph": _floor_graph,
    "full_system": _full_system,
    "viz": _viz,
    "single_process": _single_process,
    "cores": _cores,
    "campaign": _campaign,
    "free_run": _free_run,
}


def _measure(p: _Plan, work: Path, results: dict) -> None:
    """The blocks asked, in BLOCKS' order, into ``results``; then what compares them."""
    for name in BLOCKS:
        if name in p.only:
            results[name] = _MEASURE[name](p, work)
    eq = metrics_equal(work)
    if eq is not None:
        results["metrics_identical"] = eq
    results["ratios"] = ratios(results)
    results["ratio_intervals"] = ratio_intervals(results)


def main(argv=None) -> None:
    """Measure the blocks asked, write bench.json (``--out``), print the table."""
    ap = _parser()
    args = ap.parse_args(argv)
    plan = _plan(ap, args)
    if args.profile:
        args.profile.mkdir(parents=True, exist_ok=True)
    t_bench = time.monotonic()
    results = {"machine": machine_info(), "versions": versions(), "settings": _settings(plan)}
    work, tmp = _work_dir(ap, args.keep, plan.graph_repeats)
    try:
        _measure(plan, work, results)
    finally:
        results["bench_wall_s"] = round(time.monotonic() - t_bench, 1)
        if tmp is not None:
            tmp.cleanup()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2, default=str) + "\n")
    print()
    print_table(results)
    print(f"\nbench: {results['bench_wall_s']} s; results in {args.out}")
