"""`usvuav-report RUN_DIR [RUN_DIR ...] [--out DIR] [--campaign DIR]`: a Markdown report with the
paper's figures (Figures 5-12) and Table 1 for one run or a set of comparison runs.

A RUN_DIR is a run folder (`bag/`, `metrics.json`, `params.yaml`) or a bare bag folder
(``analysis.loading.load_run`` says where the numbers come from). The figures are drawn from the bag.

With runs that carry a scheme (metrics.json `scheme`, else the known scheme params.yaml is) the
report holds Table 1 for every scheme of the runs, ours beside the paper's for the paper's three;
the claims of Section 5.2 checked against our numbers; and, where the LOS-PID baseline ran, the
baseline question (does the adaptive fuzzy DSC beat a tuned PID?) and what the quantizer costs each
law. With ``--campaign CAMPAIGN_DIR`` (a campaign of schemes x seeds, e.g.
``config/campaigns/table1_seeds.yaml``) the tables give the campaign's mean ± half-width of the 95 %
t interval across its seeds, and the claims are judged on those intervals.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvuav_msgs_py.schemes import PAPER_SCHEMES, in_order
from usvuav_sim.analysis import claims as CL
from usvuav_sim.analysis import tables as TB
from usvuav_sim.analysis.figures import (
    fig5_trajectories,
    fig6_errors,
    fig7_usv_inputs,
    fig8_uav_inputs,
    fig9_comparison_trajectories,
    fig10_comparison_errors,
    fig11_comparison_inputs,
    fig12_intervals,
    ordered,
)
from usvuav_sim.analysis.loading import load_run
from usvuav_sim.analysis.metric_table import TABLE1_ROWS
from usvuav_sim.analysis.paper import BASELINE_CLAIMS, PAPER_CLAIMS
from usvuav_sim.analysis.runs import Run, cfg_get
from usvuav_sim.analysis.table1 import CampaignIntervals, load_campaign_intervals

TX_KEYS = (
    "transmissions_tau_u",
    "transmissions_tau_r",
    "transmission_fraction_tau_u",
    "transmission_fraction_tau_r",
    "flip_backs_tau_u",
    "flip_backs_tau_r",
)
RUN_CAPTIONS = {
    "fig5b_": "Figure 5 (b): trajectories of the USV and the UAV in 3D",
    "fig5_": "Figure 5 (a): trajectories, top view (LVS reference dashed, waypoints marked)",
    "fig6_": "Figure 6: position and heading errors",
    "fig7_": "Figure 7: USV inputs before (blue, /usv/cmd_raw) and after (red, /usv/cmd) quantization",
    "fig8_": "Figure 8: UAV inputs before (blue, /uav/cmd_raw) and after (red, /uav/cmd) quantization",
}


def by_scheme(runs: list[Run]) -> tuple[dict, list[str]]:
    """{scheme: Run} (the first run of each scheme) and notes on runs left out."""
    out, notes = {}, []
    for r in runs:
        if r.scheme is None:
            continue
        if r.scheme in out:
            notes.append(
                f"{r.path}: a second {TB.title(r.scheme)} run, left out of Table 1 "
                f"(the table uses {out[r.scheme].path})"
            )
        else:
            out[r.scheme] = r
    return out, notes


def table1(runs: list[Run]) -> dict:
    """{scheme: {key: value}} of our runs for the rows of Table 1 and the traffic, over the whole
    run (``key``) and over the settled part (``settled.key``, metrics.json's settled block)."""
    sel, _ = by_scheme(runs)
    keys = [k for _, _, k, _ in TABLE1_ROWS] + list(TX_KEYS)
    return {
        s: {**{k: r.usv.get(k) for k in keys}, **{f"settled.{k}": (r.usv.get("settled") or {}).get(k) for k in keys}}
        for s, r in sel.items()
    }


def _label_runs(runs: list[Run]) -> None:
    schemes = [r.scheme for r in runs]
    for r in runs:
        base = r.path.name if r.path.name != "bag" else r.path.parent.name + "_bag"
        r.label = r.scheme if len(runs) > 1 and r.scheme and schemes.count(r.scheme) == 1 else base


# ----------------------------------------------------------------------------- sections


def _header_lines(runs: list[Run]) -> list[str]:
    lines = ["# usvuav report", ""]
    for r in runs:  # an aborted run says so first: what follows is what it recorded
        if r.metrics.get("aborted"):
            lines += [
                f"**ABORTED{f' ({r.label})' if len(runs) > 1 else ''}**: {r.metrics.get('reason') or 'no reason'}. "
                f"What follows is what was recorded until then ({r.metrics.get('steps', 0)} steps).",
                "",
            ]
    if len(runs) == 1:
        r, m = runs[0], runs[0].metrics
        laws = ", ".join(f"{k} {v}" for k, v in (m.get("laws") or {}).items()) or "n/a"
        return lines + [
            f"- scenario: {m.get('scenario', 'n/a')}",
            f"- seed: {m.get('seed', 'n/a')}",
            f"- steps: {m.get('steps', 'n/a')}",
            f"- sim time: {TB.fmt(m.get('sim_time_s'), 's')}",
            f"- scheme: {TB.title(r.scheme) if r.scheme else 'n/a'}",
            f"- laws: {laws}",
            f"- guidance: {cfg_get(r.cfg, 'guidance', 'usv.mode', 'n/a')}",
            f"- numbers from: {r.metrics_source}",
            f"- folder: `{r.path}`",
            "",
        ]
    return lines + ["## Runs", ""] + TB.runs_table(runs) + [""]


def _is_comparison(sel: dict) -> bool:
    """The runs are the Section 5.2 comparison (its eq (59) profile): Table 1 and its claims are about it,
    so a mission or a path of one's own has neither (unless a campaign is given)."""
    return {cfg_get(r.cfg, "guidance", "usv.mode") for r in sel.values()} == {"yaw_rate_profile"}


def _intervals_note(sel: dict, intervals: CampaignIntervals) -> str:
    text = intervals.text()
    seeds = {r.metrics.get("seed") for r in sel.values()}
    if len(seeds) == 1 and next(iter(seeds)) is not None:
        seed = next(iter(seeds))
        text += f" Our runs (seed {seed}) " + (
            "repeat one of these seeds." if str(seed) in map(str, intervals.seeds) else "are not one of these seeds."
        )
    scen = {r.metrics.get("scenario") for r in sel.values()}
    if intervals.scenario and scen != {intervals.scenario}:
        text += (
            f" Note: the campaign's base scenario is `{intervals.scenario}`, the runs' "
            f"{', '.join(f'`{x}`' for x in sorted(map(str, scen)))}."
        )
    return text


def _table1_section(sel: dict, values: dict, intervals, notes: list) -> list[str]:
    lines = [
        "## Table 1: ours beside the paper's",
        "",
        "The paper's numbers are its Table 1 (Section 5.2 comparison: yaw-rate profile eq (59), u_d = 6 m/s, "
        "wind and JONSWAP waves), for its three schemes. Ours are for the runs above; compare the rankings, "
        "and the magnitudes only where the runs reproduce that setting.",
        "",
    ]
    modes = {cfg_get(r.cfg, "guidance", "usv.mode") for r in sel.values()}
    if modes != {"yaw_rate_profile"}:
        lines += [
            f"Note: guidance mode of these runs: {', '.join(sorted(map(str, modes)))}, "
            "not the Section 5.2 yaw-rate profile.",
            "",
        ]
    if intervals is not None:
        lines += [_intervals_note(sel, intervals), ""]
    t_set = next((r.usv.get("settled", {}).get("t_settle_s") for r in sel.values() if r.usv.get("settled")), None)
    lines += ["### Over the whole run", ""] + TB.table1_lines(values, intervals) + [""]
    lines += (
        [f"### Over the settled part (t >= {TB.fmt(t_set, 's')}, after the start-up)", ""]
        + TB.table1_lines(values, intervals, "settled.")
        + [""]
    )
    if "proposed" in in_order([*values, *(intervals.stats if intervals else [])]):
        lines += (
            [
                "### Ratios to the proposed scheme, settled part"
                + (" (campaign means)" if intervals is not None else ""),
                "",
                "Ours beside the paper's: the ratios compare, the absolute MCI and MVC do not "
                "(docs/equations.md, \"Table 1's MVC\").",
                "",
            ]
            + TB.ratio_lines(values, intervals)
            + [""]
        )
    return lines + [f"- {n}" for n in notes] + ([""] if notes else [])


def _claim_lines(values: dict, intervals, table) -> list[str]:
    lines = []
    where = "ours" if intervals is not None else "these runs"
    for c in CL.claims(values, intervals, "settled." if intervals is not None else "", table):
        lines += [f"### ({c.letter}) {c.title}", "", f"- {where}: **{c.verdict}**: {c.ours}", f"- paper: {c.paper}", ""]
    return lines


def claims_section(values: dict, intervals) -> list[str]:
    """The paper's claims and, where the LOS-PID ran, the baseline question and the quantizer's cost,
    judged on the runs' ``values`` or on a campaign's ``intervals``."""
    have = set(values) | set(intervals.stats if intervals is not None else ())
    paper = have & set(PAPER_SCHEMES)
    lines = ["## Claims of Section 5.2, checked on our runs", ""]
    if "proposed" not in paper or len(paper) < 2:
        lines += [
            f"Not judged: the claims compare the proposed scheme with [41] and [42]; these runs have "
            f"{'; '.join(TB.title(s) for s in in_order(sorted(have))) or 'no scheme'} only.",
            "",
        ]
    else:
        if intervals is not None:
            lines += [
                f"Judged on the settled part by the 95 % intervals of campaign `{intervals.name}`: a "
                "comparison counts only where the two intervals are apart; a claim holds when every "
                "listed comparison goes its way, and cannot be judged where an interval overlap leaves "
                "one open.",
                "",
            ]
        else:
            lines += [
                "One run per scheme, over the whole run: a ranking, not a claim. A claim holds only where "
                "the 10-seed intervals hold it: `--campaign runs/campaigns/table1_seeds` (after "
                "`./scripts/campaign.sh config/campaigns/table1_seeds.yaml`) judges each by them, on the "
                "settled part.",
                "",
            ]
        lines += _claim_lines(values, intervals, PAPER_CLAIMS)
    if CL.schemes_of(BASELINE_CLAIMS) <= have:
        lines += [
            "## The baseline: does the adaptive fuzzy DSC beat a tuned PID?",
            "",
            "The LOS-PID (law `los_pid`, docs/equations.md \"Baselines\") follows the same line of sight to the "
            "same LVS, its gains placed on the nominal ship at the bandwidths of the paper's law; judged "
            "as the paper's claims are.",
            "",
        ]
        lines += _claim_lines(values, intervals, BASELINE_CLAIMS)
        cost = TB.quantizer_cost_lines(values, intervals)
        if cost:
            lines += (
                [
                    "### What the hysteresis quantizer costs each law",
                    "",
                    "Each law behind the quantizer minus the same law sending every sample, settled part"
                    + (
                        " (mean of the per-seed differences ± 95 % paired t half-width)."
                        if intervals is not None
                        else " (one run each: a difference, not an interval)."
                    ),
                    "",
                ]
                + cost
                + [""]
            )
    return lines


def _comparison_figures(sel: dict, out_dir: Path) -> list[str]:
    if len(ordered(sel)) < 2:
        return []
    lines = ["## Comparison figures", ""]
    for fn, cap in (
        (fig9_comparison_trajectories, "Figure 9: USV trajectories under the schemes"),
        (fig10_comparison_errors, "Figure 10: position and heading errors"),
        (fig11_comparison_inputs, "Figure 11: delivered control inputs"),
        (fig12_intervals, "Figure 12: intervals between transmissions, proposed and [41]"),
    ):
        if fn is fig12_intervals and not ({"proposed", "static_trigger"} & set(sel)):
            continue
        for p in fn(sel, out_dir):
            lines += [f"![{cap}]({p.name})", "", f"*{cap}* ([{p.name}]({p.name}))", ""]
    return lines


def _run_sections(runs: list[Run], out_dir: Path, per_run_figures: bool) -> list[str]:
    lines = []
    for r in runs:
        lines += [f"## Run {r.label}" if len(runs) > 1 else "## Metrics", ""]
        if len(runs) > 1:
            lines += [f"Folder `{r.path}`, numbers from {r.metrics_source}.", ""]
        u, a = r.usv, r.metrics.get("uav", {})
        body = (TB.usv_metrics_lines(u) if u else []) + (TB.uav_metrics_lines(a) if a else [])
        lines += (body or ["No metrics: the bag holds no ship pose."]) + [""]
        lines += [f"- note: {n}" for n in r.notes] + ([""] if r.notes else [])
        if not len(r.t) or not (per_run_figures or len(runs) == 1):
            continue
        suffix = f"_{r.label}" if len(runs) > 1 else ""
        made = (
            fig5_trajectories(r, out_dir, suffix)
            + fig6_errors(r, out_dir, suffix)
            + fig7_usv_inputs(r, out_dir, suffix)
        )
        if r.uav is not None and len(r.uav["t"]):
            made += fig8_uav_inputs(r, out_dir, suffix)
        for p in made:
            cap = next(c for k, c in RUN_CAPTIONS.items() if p.stem.startswith(k))
            lines += [f"![{cap}]({p.name})", "", f"*{cap}* ([{p.name}]({p.name}))", ""]
    return lines


def write_report(run_dirs, out_dir=None, per_run_figures: bool = True, campaign=None) -> Path:
    """Write ``out_dir``/report.md and its PNG figures for the runs; returns the report's path.

    Parameters
    ----------
    run_dirs : list of path-like
        Run folders (bag/, metrics.json, params.yaml) or bag folders.
    out_dir : path-like, optional
        Default: RUN_DIR/report for one run, <parent of the first>/comparison_report for several.
    per_run_figures : bool
        Figures 5-8 for every run (for a comparison set, False skips them: Figures 9-12 only).
    campaign : path-like, optional
        A campaign folder of schemes x seeds (results.csv): the tables give its mean ± 95 % t
        half-width per scheme and index, the claims are judged on them. FileNotFoundError without
        results.csv, ValueError when it has no completed row for a scheme of the runs (or the runs
        carry no scheme).
    """
    run_dirs = [Path(p) for p in run_dirs]
    if not run_dirs:
        raise ValueError("no run folder given")
    if out_dir is None:
        out_dir = run_dirs[0] / "report" if len(run_dirs) == 1 else run_dirs[0].parent / "comparison_report"
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = [load_run(p) for p in run_dirs]
    _label_runs(runs)
    sel, sel_notes = by_scheme(runs)
    intervals = None
    if campaign is not None:
        if not sel:
            raise ValueError(f"--campaign {campaign}: the runs carry no scheme, so the report has no Table 1")
        intervals = load_campaign_intervals(campaign, in_order(sel))
    lines = _header_lines(runs)
    if sel and (intervals is not None or _is_comparison(sel)):
        values = table1(runs)
        lines += _table1_section(sel, values, intervals, sel_notes) + claims_section(values, intervals)
    lines += _comparison_figures(sel, out_dir) + _run_sections(runs, out_dir, per_run_figures)
    report = out_dir / "report.md"
    report.write_text("\n".join(lines).rstrip() + "\n")
    return report


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        prog="usvuav-report", description="Markdown report with the paper's figures and Table 1 for runs."
    )
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="run folder(s) or bag folder(s)")
    ap.add_argument(
        "--out",
        type=Path,
        help="output folder (default RUN_DIR/report, or <parent>/comparison_report for several runs)",
    )
    ap.add_argument("--no-run-figures", action="store_true", help="with several runs: Figures 9-12 only")
    ap.add_argument(
        "--campaign",
        type=Path,
        metavar="CAMPAIGN_DIR",
        help="a campaign folder of schemes x seeds (its results.csv, e.g. runs/campaigns/table1_seeds): "
        "the tables give its mean ± 95 %% t half-width per scheme and index",
    )
    return ap.parse_args(argv)


def main(argv=None) -> None:
    args = parse_args(argv)
    try:
        path = write_report(args.runs, args.out, per_run_figures=not args.no_run_figures, campaign=args.campaign)
    except (FileNotFoundError, ValueError) as e:
        print(f"usvuav-report: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"usvuav-report: report at {path}")


if __name__ == "__main__":
    main()
