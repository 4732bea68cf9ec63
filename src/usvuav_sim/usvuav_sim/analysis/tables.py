"""The report's Markdown tables and the formatting of their numbers: Table 1 ours beside the paper's,
the ratios, the quantizer's cost per law, a run's metrics. Labels from ``metric_table``; schemes shown
as their files say (``usvuav_msgs_py.schemes.display``)."""

from __future__ import annotations

import math

import numpy as np

from usvuav_msgs_py.schemes import display, in_order
from usvuav_sim.analysis import metric_table as MT
from usvuav_sim.analysis.paper import COST_KEYS, PAPER_TABLE1, QUANTIZER_COST
from usvuav_sim.analysis.table1 import CampaignIntervals, as_number

# ----------------------------------------------------------------------------- numbers


def num(v):
    """A value as a float (table1.as_number), None when it is not a finite number."""
    x = as_number(v)
    return x if math.isfinite(x) else None


def fmt(v, unit: str = "") -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        s = str(int(v))
    else:
        x = num(v)
        if x is None:
            return "n/a"
        s = "inf" if math.isinf(x) else f"{x:.5g}"
    return f"{s} {unit}".rstrip()


def fmt_paper(v, unit: str = "") -> str:
    """A Table 1 number with the digits the paper prints (4.6514, 311.2944, 6.8081e+05)."""
    s = f"{v:.4e}" if abs(v) >= 1e4 else repr(float(v))
    return f"{s} {unit}".rstrip()


def fmt_ci(st: tuple, n_all: int) -> str:
    """A campaign cell: mean (5 significant digits) ± 95 % half-width rounded to 2 significant
    digits (6353 -> 6400), with n when fewer runs than the scheme's have a finite value."""
    m, hw, n = st
    if n == 0:
        return "n/a"
    if math.isfinite(hw) and hw != 0:
        hw = round(hw, 1 - math.floor(math.log10(abs(hw))))
    s = f"{m:.5g}" + (f" ± {hw:.5g}" if math.isfinite(hw) else "")
    return s + (f" (n = {n})" if n != n_all else "")


def fmt_metric(m: MT.Metric, v) -> str:
    """A metric's value with its unit, a fraction in per cent."""
    if m.percent and num(v) is not None:
        return f"{100 * num(v):.2f} %"
    return fmt(v, m.unit)


def md_table(header: list, rows: list) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def title(s) -> str:
    return display(s).title if s else "-"


def short(s) -> str:
    return display(s).short


def paper_of(s):
    """The column of the paper's Table 1 that scheme ``s`` is (its file's ``paper``), or None."""
    return display(s).paper if s else None


# ----------------------------------------------------------------------------- Table 1


def _tx(values: dict, s: str, ch: str, part: str = "") -> str:
    """'count (fraction %)' of channel ch's transmissions for scheme s (``part``: "" or "settled.")."""
    n = values.get(s, {}).get(f"{part}transmissions_{ch}")
    if n is None:
        return "-"
    f = num(values[s].get(f"{part}transmission_fraction_{ch}"))
    return f"{int(n)}" + (f" ({100 * f:.1f} %)" if f is not None else "")


def _table1_header(schemes: list, values: dict, intervals) -> list:
    header = ["Index", "Item"]
    for s in schemes:
        if values:
            header.append(f"{title(s)}: ours" + (" (run)" if intervals else ""))
        if intervals:
            header.append(f"{title(s)}: ours, mean ± hw (95 % t, {intervals.n.get(s, 0)} seeds)")
        if paper_of(s):
            header.append(f"{short(s)}: paper")
    return header


def table1_lines(values: dict, intervals: CampaignIntervals | None = None, part: str = "") -> list[str]:
    """Table 1 as Markdown: per scheme (those of ``values`` and ``intervals``, the paper's three first),
    our single run's value (``values``: {scheme: {key: value}}, e.g. report.table1(runs); left out
    when empty), the campaign's mean ± half-width (``intervals``; left out when None) and, for the
    paper's schemes, the paper's value; ``part``: "" the whole run, "settled." t >= t_settle."""
    schemes = in_order([*values, *(intervals.stats if intervals else [])])

    def cells(s, key, paper_cell):
        out = []
        if values:
            out.append(fmt(values[s].get(part + key)) if s in values else "-")
        if intervals:
            st = intervals.stats.get(s, {}).get(part + key)
            out.append(fmt_ci(st, intervals.n[s]) if st else "-")
        if paper_of(s):
            out.append(paper_cell(s))
        return out

    rows = [
        [idx, item]
        + [c for s in schemes for c in cells(s, key, lambda s, key=key: fmt_paper(PAPER_TABLE1[paper_of(s)][key]))]
        for idx, item, key, _ in MT.TABLE1_ROWS
    ]
    for ch in ("tau_u", "tau_r"):
        for kind, name in (("transmissions", "transmissions"), ("flip_backs", "flip-backs (undone within 10 steps)")):
            row = [name, ch]
            for s in schemes:
                c = cells(s, f"{kind}_{ch}", lambda s: "not reported")
                if values and kind == "transmissions":
                    c[0] = _tx(values, s, ch, part)
                row += c
            rows.append(row)
    return md_table(_table1_header(schemes, values, intervals), rows)


def ratio_lines(values: dict, intervals: CampaignIntervals | None = None, part: str = "settled.") -> list[str]:
    """Each scheme over the proposed one for each Table 1 index, ours (the campaign's means when
    ``intervals``, else the runs' ``values``), beside the paper's ratio for the paper's schemes: the
    paper's absolute MVC and MCI are not comparable with ours (docs/equations.md, "Table 1's MVC"),
    their ratios are."""

    def ours(s, key):
        if intervals is not None:
            st = intervals.stats.get(s, {}).get(part + key)
            return st[0] if st else None
        return num(values.get(s, {}).get(part + key))

    def ratio(a, b):
        return "n/a" if a is None or b is None or b == 0 else f"{a / b:.3g}"

    others = [s for s in in_order([*values, *(intervals.stats if intervals else [])]) if s != "proposed"]
    header = ["Index", "Item"]
    for o in others:
        header += [f"{short(o)} / proposed: ours"] + ([f"{short(o)} / proposed: paper"] if paper_of(o) else [])
    rows = []
    for idx, item, key, _ in MT.TABLE1_ROWS:
        p = ours("proposed", key)
        row = [idx, item]
        for o in others:
            row.append(ratio(ours(o, key), p))
            if paper_of(o):
                row.append(ratio(PAPER_TABLE1[paper_of(o)][key], PAPER_TABLE1["proposed"][key]))
        rows.append(row)
    return md_table(header, rows)


def quantizer_cost_lines(values: dict, intervals: CampaignIntervals | None = None, part: str = "settled.") -> list[str]:
    """What the hysteresis quantizer costs each law (``paper.QUANTIZER_COST``): the law behind the
    quantizer minus the same law sending every sample, per index; with ``intervals`` the mean of the
    per-seed differences ± its 95 % half-width (paired t, the seeds the same waves for both)."""
    rows = []
    for law, cont, quant in QUANTIZER_COST:
        have = intervals.stats if intervals is not None else values
        if cont not in have or quant not in have:
            continue
        for key in COST_KEYS:
            m = MT.metric(key)
            if intervals is not None:
                d = intervals.paired_difference(part + key, quant, cont)
                cell = "n/a" if d is None else fmt_ci(d, d[2])
            else:
                a, b = num(values[quant].get(part + key)), num(values[cont].get(part + key))
                cell = "n/a" if a is None or b is None else fmt(a - b)
            unit = "percentage points" if m.percent else m.unit
            if m.percent and cell not in ("n/a",):
                cell = _as_points(cell)
            rows.append([law, f"{short(quant)} - {short(cont)}", m.label, f"{cell} {unit}".rstrip()])
    if not rows:
        return []
    return md_table(["law", "difference", "index", "quantized minus continuous"], rows)


def _as_points(cell: str) -> str:
    """A difference of fractions, '0.0213 ± 0.0011', as percentage points '2.13 ± 0.11'."""
    parts = cell.split(" ")
    out = []
    for p in parts:
        x = num(p)
        out.append(f"{100 * x:.3g}" if x is not None else p)
    return " ".join(out)


# ----------------------------------------------------------------------------- one run


def adaptation_lines(block, vehicle: str) -> list[str]:
    """The adaptation block as a table: per channel and state, first, last, range, time at a bound."""
    if not block:
        return []
    rows = [
        [
            ch,
            name,
            fmt(e["initial"]),
            fmt(e["final"]),
            f"{fmt(e['min'])} .. {fmt(e['max'])}",
            f"{100 * e['at_bound_fraction']:.1f} %",
        ]
        for ch, ests in block.items()
        for name, e in ests.items()
    ]
    return [
        "",
        f"{vehicle} law's states (the fuzzy laws' lambda: hat-lambda, gamma: hat-Gamma, fls: W^T phi of "
        f"eq 22; a PID's integral terms):",
        "",
    ] + md_table(["channel", "state", "first", "last", "range", "at a bound"], rows)


def _value(block: dict, key: str):
    v = block
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            return None
        v = v[part]
    return v


def _label(m: MT.Metric) -> str:
    return m.label + (f" ({m.unit})" if m.unit and not m.percent else "")


def _cell(m: MT.Metric, v) -> str:
    """A metric's value in a table whose label says the unit (a fraction in per cent)."""
    return fmt_metric(m, v) if m.percent else fmt(v)


def usv_metrics_lines(u: dict) -> list[str]:
    """The ship's metrics table (whole run, and settled where metrics.json has it)."""
    st = u.get("settled") or {}
    rows = [
        [_label(m), _cell(m, _value(u, m.key))] + ([_cell(m, st[m.key]) if m.key in st else ""] if st else [])
        for m in MT.USV_METRICS
        if _value(u, m.key) is not None
    ]
    head = ["quantity", "whole run"] + ([f"settled (t >= {fmt(st.get('t_settle_s'), 's')})"] if st else [])
    lines = ["USV (eq 60 on the delivered command, 0.1 s samples):", ""] + md_table(head, rows)
    mx = u.get("max_abs_raw")
    if mx:
        lines += ["", "Largest raw command: " + ", ".join(f"{k} {fmt(v)}" for k, v in mx.items()) + "."]
    return lines + adaptation_lines(u.get("adaptation"), "USV")


def uav_metrics_lines(a: dict) -> list[str]:
    """The drone's metrics table, its law's states and its phases."""
    rows = [[_label(m), _cell(m, _value(a, m.key))] for m in MT.UAV_METRICS if _value(a, m.key) is not None]
    lines = ["", "UAV:", ""] + md_table(["quantity", "value"], rows)
    lines += adaptation_lines(a.get("adaptation"), "UAV")
    pt = a.get("phase_times_s") or {}
    if pt:
        lines += ["", "UAV phases (start time):", ""] + md_table(
            ["phase", "starts at (s)"], [[k, fmt(v)] for k, v in pt.items()]
        )
    return lines


def runs_table(runs: list) -> list[str]:
    """One row per run: its scheme, laws, scenario, seed, size and status."""
    rows = []
    for r in runs:
        m = r.metrics
        status = ("ABORTED: " + m.get("reason", "")) if m.get("aborted") else "ok"
        laws = ", ".join(f"{k} {v}" for k, v in (m.get("laws") or {}).items()) or "-"
        rows.append(
            [
                r.label,
                title(r.scheme),
                laws,
                m.get("scenario", "-"),
                m.get("seed", "-"),
                (r.cfg or {}).get("guidance", {}).get("usv.mode", "-"),
                m.get("steps", "-"),
                fmt(m.get("sim_time_s")),
                fmt(m.get("wall_time_s")),
                status,
                r.metrics_source,
                f"`{r.path}`",
            ]
        )
    return md_table(
        [
            "run",
            "scheme",
            "laws",
            "scenario",
            "seed",
            "guidance",
            "steps",
            "sim time (s)",
            "wall time (s)",
            "status",
            "numbers from",
            "folder",
        ],
        rows,
    )
