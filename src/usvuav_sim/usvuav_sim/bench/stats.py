"""Medians of the repeats, their distribution-free intervals, and the ratios bench.json reports
(pure: numbers in, numbers out)."""

from __future__ import annotations

import statistics


def median_index(values: list) -> int | None:
    """Index of the median of the values that are not None (the lower one of an even count), None if
    there is none."""
    known = sorted((v, i) for i, v in enumerate(values) if v is not None)
    return known[(len(known) - 1) // 2][1] if known else None


def median_interval(values: list, level: float = 0.95) -> tuple | None:
    """Distribution-free interval of the median of the values that are not None: (low, high,
    coverage), the order statistics x_(k) and x_(n+1-k) with the largest k whose coverage
    P(k <= B <= n - k), B ~ Binomial(n, 1/2), is at least ``level`` (the smallest and the largest
    value, with the coverage they give, when no k reaches it); None for no value."""
    from scipy.stats import binom

    xs = sorted(v for v in values if v is not None)
    n = len(xs)
    if n == 0:
        return None
    best = (xs[0], xs[-1], float(binom.cdf(n - 1, n, 0.5) - binom.cdf(0, n, 0.5)) if n > 1 else 0.0)
    for k in range(1, n // 2 + 1):
        cover = float(binom.cdf(n - k, n, 0.5) - binom.cdf(k - 1, n, 0.5))
        if cover < level:
            break
        best = (xs[k - 1], xs[n - k], cover)
    return best


def _graph_rate(r: dict | None):
    """steps/s of a floor-graph run (or variant) that delivered every every-step message, else None."""
    return (r or {}).get("steps_per_s") if (r or {}).get("all_done") else None


def _full_system_rate(f: dict | None):
    """steps/s of a paired full-system run that ended with code 0, else None."""
    return (f or {}).get("steps_per_s") if (f or {}).get("returncode") == 0 else None


def _ratio(a, b):
    """a / b to 0.001, None where either is missing (or 0)."""
    return round(a / b, 3) if a and b else None


def pair_ratios(runs: list) -> list:
    """full system / floor graph steps/s of each pair (None where either is missing or incomplete)."""
    return [_ratio(_full_system_rate(r.get("paired_full_system")), _graph_rate(r)) for r in runs]


def variant_ratios(runs: list, key: str) -> list:
    """A variant of the floor graph / the floor graph of the same repeat, steps/s (None where either
    is missing or did not deliver every message): ``key`` "with_cores" (the cores' arithmetic) or
    "bare_nodes" (the arithmetic and the messages' I/O)."""
    return [_ratio(_graph_rate(r.get(key)), _graph_rate(r)) for r in runs]


def full_system_over_bare_nodes(runs: list) -> list:
    """The pair's full system / the bare nodes of the same repeat (the floor graph with the cores'
    arithmetic and the messages' I/O), steps/s, None where missing: what the rest of our code costs."""
    return [_ratio(_full_system_rate(r.get("paired_full_system")), _graph_rate(r.get("bare_nodes"))) for r in runs]


# the repeat-by-repeat lists of the floor graph's block behind the ratios of the same names
_REPEAT_RATIOS = {
    "full_system_over_floor_graph": "pair_ratios",
    "floor_graph_with_cores_over_floor_graph": "with_cores_ratios",
    "bare_nodes_over_floor_graph": "bare_nodes_ratios",
    "full_system_over_bare_nodes": "full_system_over_bare_nodes",
}


def ratios(r: dict) -> dict:
    """The ratios issues 7 and 15 name, from the blocks measured in this run (numbers only).
    ``full_system_over_floor_graph`` is the median of the floor graph's pairs when it has them
    (``pair_ratios``), the ratio of the two blocks (kept as ``..._blocks``) otherwise;
    ``floor_graph_with_cores_over_floor_graph``, ``bare_nodes_over_floor_graph`` and
    ``full_system_over_bare_nodes`` the medians of the floor graph's ``with_cores_ratios``,
    ``bare_nodes_ratios`` and ``full_system_over_bare_nodes``."""
    sps = {
        k: r[k]["steps_per_s"]
        for k in ("floor", "floor_graph", "full_system", "single_process", "cores")
        if isinstance(r.get(k), dict) and r[k].get("steps_per_s")
    }
    fgb = r.get("floor_graph") or {}
    paired = [x for x in fgb.get("pair_ratios", []) if x is not None]
    out = {}
    # the pairs' ratio and its ceilings (the cores' arithmetic in the floor graph, and that with the
    # messages' decoding, encoding and recording: the bare nodes), each the lower middle one of an
    # even count (a repeat that was measured, as median_index picks)
    for name, key in _REPEAT_RATIOS.items():
        xs = [x for x in fgb.get(key, []) if x is not None]
        if xs:
            out[name] = statistics.median_low(xs)
    if "full_system" not in sps:
        return out
    full = sps["full_system"]
    if "floor" in sps:
        out["full_system_over_floor"] = full / sps["floor"]
    if "floor_graph" in sps:
        out["full_system_over_floor_graph_blocks" if paired else "full_system_over_floor_graph"] = (
            full / sps["floor_graph"]
        )
    if "single_process" in sps:
        out["single_process_over_full_system"] = sps["single_process"] / full
    if "cores" in sps:
        out["cores_over_full_system"] = sps["cores"] / full
    if isinstance(r.get("viz"), dict) and r["viz"].get("steps_per_s"):
        out["viz_over_full_system"] = r["viz"]["steps_per_s"] / full  # issue 16 asks >= 0.9
    return out


def ratio_intervals(r: dict) -> dict:
    """Per ratio taken as a median over the floor graph's repeats: [low, high, coverage] of its
    distribution-free 95 % interval (``median_interval``; with 5 repeats the smallest and the
    largest, 93.75 %: ``--graph-repeats`` 10 or more for 95 %)."""
    fg = r.get("floor_graph") or {}
    out = {}
    for name, key in _REPEAT_RATIOS.items():
        iv = median_interval(fg.get(key) or [])
        if iv is not None:
            out[name] = [round(iv[0], 3), round(iv[1], 3), round(iv[2], 4)]
    return out
