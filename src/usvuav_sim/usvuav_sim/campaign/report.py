"""A campaign's report (campaign_report.md): per scheme and grid point the mean ± 95 % interval of the
indexes across seeds, the drone's where it flies, the Pareto front, and for a campaign of schemes x
seeds Table 1 with its intervals, the claims and the baseline question judged on them."""

from __future__ import annotations

import math
from pathlib import Path

from usvuav_msgs_py import params as P
from usvuav_sim.analysis import tables as TB
from usvuav_sim.analysis.metric_table import key_label
from usvuav_sim.analysis.table1 import intervals_from_aggregate, pareto_front
from usvuav_sim.campaign.spec import _fmt, grid_keys


def _pm(st) -> str:
    m, hw, n = st
    if n == 0:
        return "–"
    if not math.isfinite(hw):
        return f"{m:.4g}"
    return f"{m:.4g} ± {hw:.2g}"


def _short(key: str) -> str:
    return key.split(".", 1)[1]


def _swept(camp: dict, scheme) -> list:
    axes = camp["grid"] + camp["scheme_grids"].get(scheme, [])
    return [k for keys, _ in axes for k in keys]


def _axis_heads(camp: dict, scheme) -> list:
    """The first key of each grid axis (keys swept together share one value: one label for them)."""
    return [keys[0] for keys, _ in camp["grid"] + camp["scheme_grids"].get(scheme, [])]


# the drone's columns of the report, where its runs have them
UAV_HEADS = (
    "uav.transmission_fraction_tau_phi",
    "uav.transmission_fraction_tau_theta",
    "uav.transmission_fraction_f_f",
    "uav.transmission_fraction_tau_psi",
    "uav.mae_x_ae_m",
    "uav.mae_y_ae_m",
    "uav.mae_z_ae_m",
    "uav.max_tilt_deg",
    "uav.rendezvous_distance_m",
)

_NAN_STAT = (math.nan, math.nan, 0)


def _grid_table(swept: list, group: list, heads, label: dict) -> list:
    """Markdown lines of one scheme's table: a row per grid point, its swept values, n and the
    mean ± half-width of each of ``heads`` (nan where its runs lack the index), then a blank line."""
    lines = [
        "| " + " | ".join([*swept, "n", *[label[h] for h in heads]]) + " |",
        "|" + "---|" * (len(swept) + 1 + len(heads)),
    ]
    for a in group:
        lines.append(
            "| "
            + " | ".join(
                [*[_fmt(a.get(k, "")) for k in swept], str(a["n"]), *[_pm(a["stats"].get(h, _NAN_STAT)) for h in heads]]
            )
            + " |"
        )
    return lines + [""]


def _table1_lines(camp: dict, rows: list, agg: list, n_ab: int) -> list[str]:
    """Table 1 across seeds beside the paper's, the ratios, and the claims judged on the intervals."""
    from usvuav_sim.analysis.report import claims_section

    ci = intervals_from_aggregate(agg, "results.csv", camp["name"], P.scenario_name(camp["base"]), n_ab, rows)
    lines = [
        "## Table 1: mean across seeds beside the paper's",
        "",
        ci.text(),
        "The paper's numbers are its Table 1 (one run of the Section 5.2 comparison), for its three schemes. "
        "The same table beside a single run: `usvuav-report RUN_DIR... --campaign <this folder>`.",
        "",
    ]
    lines += ["### Over the whole run", ""] + TB.table1_lines({}, ci) + [""]
    lines += ["### Over the settled part (t >= t_settle_s)", ""] + TB.table1_lines({}, ci, "settled.") + [""]
    if "proposed" in ci.stats:
        lines += ["### Ratios to the proposed scheme (settled part, means)", ""] + TB.ratio_lines({}, ci) + [""]
    return lines + ["#" + h if h.startswith("## ") else h for h in claims_section({}, ci)]


def write_campaign_report(camp: dict, rows: list, agg: list, path: Path) -> Path:
    lines = [f"# Campaign `{camp['name']}`", ""]
    if camp["description"]:
        lines += [camp["description"], ""]
    n_ab = sum(1 for r in rows if r["aborted"])
    lines += [
        f"Base scenario `{P.scenario_name(camp['base'])}`, schemes {', '.join(str(s) for s in camp['schemes'])}, "
        f"seeds {camp['seeds'][0]}..{camp['seeds'][-1]} ({len(camp['seeds'])}); {len(rows)} runs with results"
        f" ({n_ab} aborted, left out of the statistics)." + (f" Fixed: {camp['set']}." if camp["set"] else ""),
        "",
        "Each cell: mean ± half-width of the 95 % interval across seeds (t distribution, "
        "t_{0.975,n-1} s/sqrt(n)); path completed: fraction of the runs; \"settled\": t >= t_settle_s "
        "(metrics.json's settled block). Per-run values: `results.csv`.",
        "",
    ]
    heads = (
        "settled.mae_z_se_m",
        "settled.mae_psi_e_deg",
        "settled.mae_psi_e_lvs_deg",
        "settled.mvc_tau_u",
        "settled.mvc_tau_r",
        "settled.transmission_fraction_tau_u",
        "settled.transmission_fraction_tau_r",
        "mae_z_se_m",
        "mae_psi_e_deg",
        "path_completed",
    )
    label = {k: key_label(k) for k in heads}
    if not grid_keys(camp) and any(camp["schemes"]):  # schemes x seeds: Table 1, the claims on its intervals
        lines += _table1_lines(camp, rows, agg, n_ab)
    for scheme in camp["schemes"]:
        sw = _swept(camp, scheme)
        g = [a for a in agg if a["scheme"] == (scheme or a["scheme"])]
        lines += [f"## {scheme or 'base'}", ""] + _grid_table(sw, g, heads, label)
        uav = [h for h in UAV_HEADS if any(h in a["stats"] for a in g)]
        if uav:  # the drone flies: its links and tracking
            lines += [f"### {scheme or 'base'}: the drone", ""] + _grid_table(
                sw, g, uav, {h: key_label(h) for h in uav}
            )
    lines += [
        "## Pareto front",
        "",
        "Non-dominated (scheme, grid point)s: no other has both fewer transmissions "
        "(tau_u + tau_r, mean) and a lower mean error.",
        "",
    ]
    for err in ("settled.mae_z_se_m", "settled.mae_psi_e_deg"):
        pts = [(a["stats"]["transmissions_total"][0], a["stats"][err][0]) for a in agg]
        front = sorted(pareto_front(pts), key=lambda i: pts[i][0])
        items = [
            f"{agg[i]['scheme']} "
            + ", ".join(f"{_short(k)}={_fmt(agg[i].get(k))}" for k in _swept(camp, agg[i]['scheme']))
            + f" ({pts[i][0]:.0f} transmissions, {pts[i][1]:.3g})"
            for i in front
        ]
        lines.append(f"- transmissions vs {label[err]}: " + ("; ".join(items) if items else "–"))
    lines += [
        "",
        "Figure: `tradeoff.png`."
        + (
            f" The campaign's own figure: `{camp['figure']['file']}` "
            f"({camp['figure']['x']} against {', '.join(camp['figure']['y'])})."
            if camp["figure"]
            else ""
        ),
        "",
    ]
    path.write_text("\n".join(lines))
    return path
