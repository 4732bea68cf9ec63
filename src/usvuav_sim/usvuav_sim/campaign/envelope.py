"""The fault envelope: where the mission succeeds through a faulty link, and how its errors grow.

``python -m usvuav_sim.campaign.envelope OUT.png CAMPAIGN_DIR...`` reads the results.csv of the
envelope campaigns (config/campaigns/envelope_{loss,delay,jitter,outage}.yaml: one fault axis each,
both drone laws, 5 seeds) and draws, per axis (a column) and drone law (a line): the share of runs
that succeed, the ship's MAE z_se and the drone's largest tilt (mean and 95 % interval across the
seeds); beside the figure, OUT.md with the same numbers. A run succeeds when the ship completes
the path, the drone's tilt stays within 35 deg and it meets the ship within 5 m (the targets of
docs/equations.md, "Delay margins"). Whether a controller's command reached its limit is counted
beside it, not in it: during an outage the controllers, which do not know the link is down, wind
their raw commands to the limits, commands no actuator receives. The share of runs with a
saturated raw command is a column of the table; the stricter reading, success with no raw command
at its limit, is its last column and the figure's dotted lines.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from usvuav_sim.analysis.table1 import as_number, mean_ci, read_results_csv

MAX_TILT_DEG, RENDEZVOUS_M = 35.0, 5.0  # success: the drone's tilt and its distance to the ship at the end
LAW = "uav_controller.law"
# the axis's grid column (the ship link's key: both links take the same value) -> (label, value -> x)
AXES = {
    "quantizer_channel.usv.faults.loss_probability": ("packet loss [%]", lambda v: 100.0 * float(v)),
    "quantizer_channel.usv.faults.delay_steps": ("delay [steps] (known: predicted)", float),
    "quantizer_channel.usv.faults.delay_jitter_steps": ("jitter on a delay of 2 [steps]", float),
    "quantizer_channel.usv.faults.outage_end_s": ("outage from 450 s [s]", lambda v: json.loads(v)[0] - 450.0),
}
SATURATION = (
    "saturated_steps.tau_u",
    "saturated_steps.tau_r",
    "uav.saturated_steps.f_f",
    "uav.saturated_steps.tau_phi",
    "uav.saturated_steps.tau_theta",
    "uav.saturated_steps.tau_psi",
)


def succeeded(row: dict) -> bool:
    """The mission's success in one run (module docstring)."""
    if as_number(row.get("aborted")) == 1 or as_number(row.get("path_completed")) != 1:
        return False
    tilt, meet = as_number(row.get("uav.max_tilt_deg")), as_number(row.get("uav.rendezvous_distance_m"))
    return tilt <= MAX_TILT_DEG and meet <= RENDEZVOUS_M


def saturated(row: dict) -> bool:
    """Whether any raw command of the run (ship or drone) sat at its limit on a step."""
    return any(as_number(row.get(k)) != 0 for k in SATURATION)


def axis_of(rows: list) -> str:
    """The fault axis a campaign's results.csv sweeps (one of :data:`AXES`)."""
    found = [k for k in AXES if rows and k in rows[0] and len({r[k] for r in rows}) > 1]
    if len(found) != 1:
        raise ValueError(f"not an envelope campaign: it sweeps {found or 'none'} of {list(AXES)}")
    return found[0]


def envelope(rows: list) -> tuple[str, dict]:
    """(axis, {law: [(x, n, share succeeded, MAE z_se (mean, half-width), tilt (mean, half-width),
    share with a saturated raw command, share succeeded with no raw command at its limit)]})."""
    axis = axis_of(rows)
    to_x = AXES[axis][1]
    out: dict = {}
    for law in sorted({r.get(LAW, "") for r in rows}):
        points = []
        for v in sorted({r[axis] for r in rows if r.get(LAW, "") == law}, key=to_x):
            g = [r for r in rows if r.get(LAW, "") == law and r[axis] == v]
            ok = sum(succeeded(r) for r in g)
            z = mean_ci([as_number(r["mae_z_se_m"]) for r in g])
            tilt = mean_ci([as_number(r["uav.max_tilt_deg"]) for r in g])
            strict = sum(succeeded(r) and not saturated(r) for r in g)  # the stricter reading
            sat = sum(saturated(r) for r in g) / len(g)
            points.append((to_x(v), len(g), ok / len(g), z[:2], tilt[:2], sat, strict / len(g)))
        out[law] = points
    return axis, out


LAW_STYLE = {
    "adaptive_fuzzy_dsc": ("the paper's law (adaptive fuzzy DSC)", "tab:red", "-"),
    "cascaded_pid": ("cascaded PID", "tab:blue", "--"),
}


def plot(envelopes: list, path: Path) -> Path:
    """One column per axis: success share, the ship's MAE z_se, the drone's largest tilt."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, len(envelopes), figsize=(4.2 * len(envelopes), 9.0), squeeze=False, sharey="row")
    for j, (axis, laws) in enumerate(envelopes):
        for law, pts in laws.items():
            label, color, ls = LAW_STYLE.get(law, (law, None, "-"))
            x = [p[0] for p in pts]
            axes[0][j].plot(x, [100.0 * p[2] for p in pts], color=color, ls=ls, marker="o", label=label)
            axes[0][j].plot(
                x,
                [100.0 * p[6] for p in pts],
                color=color,
                ls=":",
                marker="x",
                label=f"{label}, and no raw command at its limit",
            )
            for row, k in ((1, 3), (2, 4)):
                axes[row][j].errorbar(
                    x,
                    [p[k][0] for p in pts],
                    yerr=[_finite(p[k][1]) for p in pts],
                    color=color,
                    ls=ls,
                    marker="o",
                    ms=4,
                    capsize=3,
                    label=label,
                )
        axes[2][j].axhline(MAX_TILT_DEG, color="k", lw=0.8, ls=":")
        axes[2][j].set_xlabel(AXES[axis][0])
    for row, name in enumerate(("missions succeeded [%]", "ship MAE z_se [m]", "drone largest tilt [deg]")):
        axes[row][0].set_ylabel(name)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()  # below the panels: it hides no line
    fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=2, frameon=False)
    axes[0][0].set_ylim(-5.0, 105.0)
    fig.suptitle(
        f"fault envelope of the Section 5.1 mission: success = completed, tilt <= "
        f"{MAX_TILT_DEG:g} deg, rendezvous <= {RENDEZVOUS_M:g} m (mean ± 95 % interval)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _finite(v: float) -> float:
    return v if math.isfinite(v) else 0.0


def table(envelopes: list) -> str:
    lines = [
        "| axis | value | drone law | runs | succeeded | ship MAE z_se [m] | drone largest tilt [deg] | "
        "a raw command saturated | succeeded, no raw command at its limit |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for axis, laws in envelopes:
        for law, pts in laws.items():
            for x, n, share, z, tilt, sat, strict in pts:
                lines.append(
                    f"| {AXES[axis][0]} | {x:g} | {law} | {n} | {100 * share:.0f} % | {z[0]:.2f} ± "
                    f"{_finite(z[1]):.2f} | {tilt[0]:.1f} ± {_finite(tilt[1]):.1f} | {100 * sat:.0f} % | {100 * strict:.0f} % |"
                )
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m usvuav_sim.campaign.envelope",
        description="The fault envelope's figure and table from envelope campaigns.",
    )
    ap.add_argument("out", type=Path, help="the figure (PNG); the table beside it as .md")
    ap.add_argument("campaigns", type=Path, nargs="+", help="campaign folders (results.csv in each)")
    args = ap.parse_args(argv)
    envelopes = []
    for d in args.campaigns:
        f = d / "results.csv"
        if not f.is_file():
            print(f"envelope: {f}: no such file (run the campaign first)", file=sys.stderr)
            sys.exit(2)
        try:
            envelopes.append(envelope(read_results_csv(f)))
        except ValueError as e:
            print(f"envelope: {f}: {e}", file=sys.stderr)
            sys.exit(2)
    plot(envelopes, args.out)
    args.out.with_suffix(".md").write_text(table(envelopes))
    print(f"envelope: {args.out}, {args.out.with_suffix('.md')}", file=sys.stderr)


if __name__ == "__main__":
    main()
