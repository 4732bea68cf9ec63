"""The table ``bench.sh`` prints from bench.json's results, and the details of each block below it."""

from __future__ import annotations

# what the issues ask of each ratio (printed beside it; nothing is asserted)
RATIO_TARGETS = {
    "full_system_over_floor": ">= 0.6, issue 7",
    "full_system_over_floor_graph": ">= 0.8, issue 15",
    "floor_graph_with_cores_over_floor_graph": "the ceiling of full_system_over_floor_graph",
    "bare_nodes_over_floor_graph": "nodes that only compute, decode, encode and record",
    "full_system_over_bare_nodes": "the price of the rest of our code",
    "single_process_over_full_system": ">= 3, issue 7",
    "cores_over_full_system": ">= 5, issue 7",
    "viz_over_full_system": ">= 0.9, issue 16",
}


def _f(x, fmt="{:.0f}"):
    """A number as the table shows it, "-" for None."""
    return "-" if x is None else fmt.format(x)


def _rss(procs: dict) -> str:
    """Peak RSS of a block's processes [MB]: the largest / their sum, the one if only one."""
    if not procs:
        return "-"
    v = [p["peak_rss_mb"] for p in procs.values()]
    return f"{max(v):.0f} / {sum(v):.0f}" if len(v) > 1 else f"{v[0]:.0f}"


def print_table(r: dict) -> None:
    """The results ``r`` (bench.json) on stdout: one row per block, then what each measured beside the
    rows (CPU per process, the floor graph's counts and pairs, the campaign, the ratios)."""
    _print_rows(_rows(r))
    print_details(r)


def print_details(r: dict) -> None:
    """What each block measured beside its row (the part of :func:`print_table` below the rows)."""
    fs, fg = r.get("full_system"), r.get("floor_graph")
    if fs and fs.get("lockstep_cpu", {}).get("processes"):
        _print_full_system_cpu(fs)
    if fg and fg.get("graph"):
        _print_floor_graph(fg, fs)
    if fg and fg.get("pair_ratios"):
        _print_pairs(fg)
    cp = r.get("campaign")
    if cp and cp.get("two_over_one"):
        _print_campaign(cp)
    if r.get("free_run", {}).get("rates"):
        _print_free_run(r["free_run"])
    _print_notes(r)
    if r.get("ratios"):
        _print_ratios(r)


def _rows(r: dict) -> list:
    """The table's header and one row per block measured (cells as text)."""
    rows = [
        (
            "measurement",
            "scenario",
            "steps",
            "steps/s",
            "x real time",
            "lock-step s",
            "wall s",
            "peak RSS MB max/sum (whole | lock-step)",
            "bag MB/sim min",
            "other load",
        )
    ]
    fl = r.get("floor")
    if fl:
        rows.append(
            (
                "floor (3-process ring)",
                "-",
                _f(fl["steps"]),
                _f(fl["steps_per_s"]) + f" ({_f(fl['steps_per_s_min'])}-{_f(fl['steps_per_s_max'])})",
                "-",
                "-",
                "-",
                _rss(fl["processes"]),
                "-",
                _f(fl["other_load_cores"], "{:.2f}"),
            )
        )
        op = fl["one_process"]
        rows.append(
            (
                "floor, ring in 1 process",
                "-",
                _f(fl["steps"]),
                _f(op["steps_per_s"]),
                "-",
                "-",
                "-",
                _f(op["peak_rss_mb"]),
                "-",
                _f(op.get("other_load_cores"), "{:.2f}"),
            )
        )
    fg = r.get("floor_graph")
    if fg and fg.get("steps_per_s"):
        rows.append(
            (
                f"floor graph ({len(fg['graph']['rules'])} processes)",
                fg["scenario"],
                _f(fg["steps"]),
                _f(fg["steps_per_s"]) + f" ({_f(fg['steps_per_s_min'])}-{_f(fg['steps_per_s_max'])})",
                "-",
                "-",
                "-",
                _rss(fg["processes"]),
                "-",
                _f(fg.get("other_load_cores_timed"), "{:.2f}"),
            )
        )
    for key, name in (
        ("full_system", "full system, 1 process/node"),
        ("viz", "full system + --viz + viewer"),
        ("single_process", "single process"),
    ):
        b = r.get(key)
        if b:
            rows.append(
                (
                    name,
                    b["scenario"],
                    _f(b["steps"]),
                    _f(b["steps_per_s"]),
                    _f(b["sim_time_factor"], "{:.1f}"),
                    _f(b["lockstep_s"], "{:.1f}"),
                    _f(b["wall_time_s"], "{:.1f}"),
                    _rss(b["processes"]) + " | " + _rss(b.get("lockstep_cpu", {}).get("processes", {})),
                    _f(b["bag_mb_per_sim_min"], "{:.2f}"),
                    _f(b.get("other_load_cores"), "{:.2f}"),
                )
            )
    c = r.get("cores")
    if c:
        rows.append(
            (
                "cores, plain Python",
                c["scenario"],
                _f(c.get("steps")),
                _f(c.get("steps_per_s")),
                _f(c.get("sim_time_factor"), "{:.1f}"),
                _f(c.get("lockstep_s"), "{:.1f}"),
                "-",
                _f(c.get("peak_rss_mb")),
                "-",
                _f(c.get("other_load_cores"), "{:.2f}"),
            )
        )
    return rows


def _print_rows(rows: list) -> None:
    """The rows in columns, the header underlined."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    print("(other load: cores kept busy by processes outside the measurement meanwhile)")
    for j, row in enumerate(rows):
        print("  ".join(cell.ljust(w) if i < 2 else cell.rjust(w) for i, (cell, w) in enumerate(zip(row, widths))))
        if j == 0:
            print("  ".join("-" * w for w in widths))


def _print_full_system_cpu(fs: dict) -> None:
    """The full system's CPU and RSS per process over its lock-step part."""
    w = fs["lockstep_cpu"]
    print(
        f"\nfull system, CPU per process during the lock-step part ({w['cores_busy']:.2f} cores busy; "
        "main = the Python thread, the rest is Fast DDS threads):"
    )
    for name, p in sorted(w["processes"].items(), key=lambda kv: -kv[1]["cpu_s"]):
        whole = fs["processes"].get(name, {})
        print(
            f"  {name:18s} {p['cpu_ms_per_step']:6.3f} ms/step ({p['cpu_s']:5.1f} s, main thread "
            f"{p['main_thread_cpu_s']:5.1f} s), RSS {p['peak_rss_mb']:6.1f} MB in the lock-step, "
            f"peak {whole.get('peak_rss_mb', 0):6.1f} MB"
        )


def _print_floor_graph(fg: dict, fs: dict | None) -> None:
    """The floor graph's publications and deliveries a step; its CPU per process beside the full system's."""
    t = fg["graph"]["totals"]
    m = fg["runs"][0] if fg.get("runs") else {}
    print(
        f"\nfloor graph: per step {t['publications_per_step']} publications and {t['deliveries_per_step']} "
        f"deliveries (every-step topics, traced from the real nodes; measured "
        f"{_f(m.get('publications_per_step'), '{:g}')} and {_f(m.get('deliveries_per_step'), '{:g}')}), "
        f"{t['bytes_per_step']} bytes; /diagnostics {t['periodic_publications_per_step']} per step; every "
        f"message delivered: {fg.get('all_done')}"
    )
    if fs and fs.get("lockstep_cpu", {}).get("processes") and fg.get("lockstep_cpu", {}).get("processes"):
        print("  CPU ms per step, full system | floor graph (the difference: our code in that process):")
        full, floor = fs["lockstep_cpu"]["processes"], fg["lockstep_cpu"]["processes"]
        for name in fg["graph"]["rules"]:
            a, b = full.get(name, {}).get("cpu_ms_per_step"), floor.get("graph_" + name, {}).get("cpu_ms_per_step")
            if a is not None and b is not None:
                print(f"  {name:18s} {a:6.3f} | {b:6.3f}  ({a - b:+.3f})")
        a, b = fs["lockstep_cpu"]["cores_busy"], fg["lockstep_cpu"]["cores_busy"]
        print(f"  cores busy         {a:6.2f} | {b:6.2f}")


def _print_pairs(fg: dict) -> None:
    """Each repeat of the floor graph: its variants and its paired full system, steps/s and CPU ms a step."""
    print(
        f"\nfloor graph and full system in pairs ({fg['steps']} + {fg['warmup_steps']} steps each, the full system "
        "right after the floor graph; before them the floor graph with the cores' arithmetic and as the bare "
        "nodes: the arithmetic and the messages' I/O), steps/s and CPU ms a step:"
    )
    n = len(fg["runs"])
    tops = zip(fg.get("with_cores_ratios") or [None] * n, fg.get("bare_nodes_ratios") or [None] * n)
    for run, ratio, (top, top_io) in zip(fg["runs"], fg["pair_ratios"], tops):
        f, w, wi = run.get("paired_full_system") or {}, run.get("with_cores") or {}, run.get("bare_nodes") or {}
        print(
            f"  floor graph {_f(run.get('steps_per_s')):>5} ({_f(run.get('cpu_ms_per_step'), '{:.2f}')} ms), "
            + (
                f"with the cores {_f(w.get('steps_per_s')):>5} ({_f(w.get('cpu_ms_per_step'), '{:.2f}')} ms): "
                f"{_f(top, '{:.2f}')}, "
                if w
                else ""
            )
            + (
                f"bare nodes {_f(wi.get('steps_per_s')):>5} ({_f(wi.get('cpu_ms_per_step'), '{:.2f}')} ms): "
                f"{_f(top_io, '{:.2f}')}, "
                if wi
                else ""
            )
            + f"full system {_f(f.get('steps_per_s')):>5} ({_f(f.get('cpu_ms_per_step'), '{:.2f}')} ms): "
            f"{_f(ratio, '{:.2f}')}"
        )


def _print_campaign(cp: dict) -> None:
    """The campaign block: runs per minute with 1 and 2 workers, the scheduler's cost, the estimate."""
    one, two = cp["by_workers"]["1"], cp["by_workers"]["2"]
    print(
        f"\ncampaign ({cp['runs']} runs of {cp['scenario']}, {_f(one.get('steps_per_run'))} steps each): "
        f"{cp['runs_per_min_1_worker']:.1f} runs/min with 1 worker, {cp['runs_per_min_2_workers']:.1f} with 2 "
        f"(x {cp['two_over_one']:.2f}, the median of the pairs' "
        f"{', '.join(f'{x:.2f}' for x in cp['two_over_one_pairs'] if x is not None)}; "
        "issue 15 asks >= 1.7); other load "
        f"{_f(one.get('other_load_cores'), '{:.2f}')} and {_f(two.get('other_load_cores'), '{:.2f}')}; "
        f"cluster start {one['cluster_start_s']:.2f} / {two['cluster_start_s']:.2f} s; the idle cluster and "
        f"client keep {_f(one.get('idle_cores'), '{:.2f}')} / {_f(two.get('idle_cores'), '{:.2f}')} cores busy"
    )
    print(
        f"  scheduler per task: {cp['task_overhead_ms']:.2f} ms ({two['overhead']['tasks']} no-op tasks in "
        "flight), "
        f"{cp['task_round_trip_ms']:.2f} ms one at a time"
    )
    e = cp["estimate_10000_runs"]
    print(
        f"  estimate: {e['runs']} runs on {e['hosts']} x {e['cores_per_host']} workers: {e['waves']} waves x "
        f"{e['run_s']:.2f} s = {e['compute_s'] / 60:.1f} min (scheduler busy {e['scheduler_busy_s']:.0f} s, "
        f"{100 * e['scheduler_load']:.1f} % of it)"
    )


def _lat(row: dict, v: str) -> str:
    d = row.get(f"{v}_latency_ms")
    return "-" if not d else f"{d['p50']:.0f} / {d['p95']:.0f} / {d['p99']:.0f} / {d['max']:.0f}"


def _print_free_run(fr: dict) -> None:
    """The free run per rate: misses per node, the plant's dropped time, the latencies."""
    print(f"\nFree run of {fr['scenario']}'s first {fr['sim_s']:g} s (run.sh --free-run --rate R):")
    rows = [
        (
            "R",
            "achieved",
            "deadline misses (per node)",
            "dropped wall [s]",
            "ship cmd latency p50/p95/p99/max [ms]",
            "drone cmd latency [ms]",
            "other load",
        )
    ]
    for row in fr["rates"]:
        misses = ", ".join(f"{n} {k}" for n, k in row["deadline_misses"].items() if k) or "none"
        rows.append(
            (
                f"{row['rate']:g}",
                _f(row.get("achieved_rate"), "{:.2f}"),
                misses if not row.get("aborted") else "aborted",
                _f(row.get("dropped_wall_s"), "{:.2f}"),
                _lat(row, "usv"),
                _lat(row, "uav"),
                _f(row.get("other_load_cores"), "{:.2f}"),
            )
        )
    _print_rows(rows)
    best = fr.get("highest_rate_without_misses")
    print(f"highest R without a deadline missed: {_f(best, '{:g}')} (a plant step: 50 ms of sim time)")


def _print_notes(r: dict) -> None:
    """What the rows leave out: the single process's CPU, the cores' parts, a bag cut short, what the
    viewer got, whether the single process's metrics are the full system's."""
    c = r.get("cores")
    sp = r.get("single_process")
    if sp and sp.get("lockstep_cpu", {}).get("processes"):
        p = next(iter(sp["lockstep_cpu"]["processes"].values()))
        print(
            f"\nsingle process, lock-step part: {p['cpu_ms_per_step']:.3f} ms CPU/step, main thread "
            f"{p['main_thread_cpu_s']:.1f} of {p['cpu_s']:.1f} s, {sp['lockstep_cpu']['cores_busy']:.2f} cores busy"
        )
    if c and c.get("us_per_step"):
        print("\ncores, us per step: " + ", ".join(f"{k} {v:.0f}" for k, v in c["us_per_step"].items()))
    for key in ("full_system", "single_process"):
        b = r.get(key)
        if b and not b.get("bag_complete", True):
            print(
                f"\n{key}: the bag holds {b['bag_steps']} of the {b['steps']} steps the plant ran "
                "(the recorder lost the end of the run)"
            )
    v = r.get("viz", {}).get("viewer")
    if v:
        print(
            f"\nviz: the viewer got {v['messages_received']} messages on {v['topics_subscribed']} topics "
            f"and {v['time_messages']} time updates" + (f"; error: {v['error']}" if v["error"] else "")
        )
    if "metrics_identical" in r:
        print(f"\nsingle-process metrics identical to the full system's: {r['metrics_identical']}")


def _print_ratios(r: dict) -> None:
    """The ratios, what the issues ask of each, and the intervals of those that are medians."""
    fg = r.get("floor_graph")
    paired = any(x is not None for x in (fg or {}).get("pair_ratios", []))
    how = {
        "full_system_over_floor_graph": "; the median of the pairs" if paired else "; the two blocks",
        "full_system_over_floor_graph_blocks": "the two blocks",
    }
    print(
        "\nratios (asked): "
        + ", ".join(
            f"{k} {v:.2f} ({RATIO_TARGETS.get(k, '')}{how.get(k, '')})".replace("()", "(-)")
            for k, v in r["ratios"].items()
        )
    )
    iv = r.get("ratio_intervals") or {}
    if iv:
        print(
            "  distribution-free intervals of those medians (over the repeats): "
            + "; ".join(f"{k} {lo:.2f} to {hi:.2f} ({100 * c:.1f} %)" for k, (lo, hi, c) in iv.items())
        )
