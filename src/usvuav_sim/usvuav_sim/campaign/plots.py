"""A campaign's figures: the trade-off of transmissions against the errors with its Pareto front
(tradeoff.png) and the campaign's own figure (its ``figure`` block), each point a mean ± 95 % interval."""

from __future__ import annotations

import math
from pathlib import Path

from usvuav_msgs_py.schemes import display
from usvuav_sim.analysis.metric_table import key_label
from usvuav_sim.analysis.paper import PAPER_TABLE1
from usvuav_sim.analysis.table1 import pareto_front
from usvuav_sim.campaign.report import _NAN_STAT, _axis_heads, _short, _swept
from usvuav_sim.campaign.spec import _fmt


def _style_axes(ax) -> None:
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.6)


def _save_figure(fig, camp: dict, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.suptitle(f"campaign {camp['name']}: mean ± 95 % interval across {len(camp['seeds'])} seeds")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_tradeoff(camp: dict, agg: list, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, err, ylab in zip(
        axes,
        ("settled.mae_z_se_m", "settled.mae_psi_e_deg"),
        ("MAE $z_{se}$, settled (m)", r"MAE $\psi_e$ vs $\psi_{sd}$, settled (deg)"),
    ):
        for scheme in camp["schemes"]:
            g = [a for a in agg if scheme is None or a["scheme"] == scheme]
            if not g:
                continue
            sw = _swept(camp, scheme)
            x = [a["stats"]["transmissions_total"][0] for a in g]
            xe = [a["stats"]["transmissions_total"][1] for a in g]
            y = [a["stats"][err][0] for a in g]
            ye = [a["stats"][err][1] for a in g]
            nan0 = lambda v: [0.0 if not math.isfinite(e) else e for e in v]  # noqa: E731
            ax.errorbar(
                x,
                y,
                xerr=nan0(xe),
                yerr=nan0(ye),
                marker="o",
                ms=4,
                capsize=3,
                label=f"{scheme or 'base'}" + (f" ({' = '.join(_short(k) for k in sw)})" if sw else ""),
            )
            if sw:
                for a, xi, yi in zip(g, x, y):
                    ax.annotate(_fmt(a.get(sw[0])), (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
        pts = [(a["stats"]["transmissions_total"][0], a["stats"][err][0]) for a in agg]
        front = sorted(pareto_front(pts), key=lambda i: pts[i][0])
        if front:
            ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "k--", lw=1, drawstyle="steps-post")
            ax.scatter(
                [pts[i][0] for i in front],
                [pts[i][1] for i in front],
                s=90,
                facecolors="none",
                edgecolors="k",
                label="Pareto front",
                zorder=5,
            )
        ax.set_xlabel(r"transmissions $\tau_u + \tau_r$ (mean per run)")
        ax.set_ylabel(ylab)
        _style_axes(ax)
    return _save_figure(fig, camp, path)


def plot_figure(camp: dict, agg: list, path: Path) -> Path:
    """The campaign's own ``figure``: per grid point the mean ± 95 % interval of index y against
    index x (one panel per y), the points of each scheme joined in grid order, and with
    ``paper: true`` the paper's Table 1 point of each scheme where it has those indexes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = camp["figure"]
    fig, axes = plt.subplots(1, len(spec["y"]), figsize=(5.5 * len(spec["y"]), 4.5), squeeze=False)
    nan0 = lambda v: 0.0 if not math.isfinite(v) else v  # noqa: E731
    for ax, yk in zip(axes[0], spec["y"]):
        for scheme in camp["schemes"]:
            g = [a for a in agg if scheme is None or a["scheme"] == scheme]
            if not g:
                continue
            sw = _axis_heads(camp, scheme)
            x = [a["stats"].get(spec["x"], _NAN_STAT) for a in g]  # a uav index of a run without the drone: nan
            y = [a["stats"].get(yk, _NAN_STAT) for a in g]
            ax.errorbar(
                [v[0] for v in x],
                [v[0] for v in y],
                xerr=[nan0(v[1]) for v in x],
                ls="none",
                yerr=[nan0(v[1]) for v in y],
                marker="o",
                ms=4,
                capsize=3,
                color=display(scheme).color if scheme else None,
                label=f"{display(scheme).title if scheme else 'base'}"
                + (f" ({', '.join(_short(k) for k in sw)})" if sw else ""),
            )
            for a, xi, yi in zip(g, x, y):
                if sw:
                    ax.annotate(
                        ", ".join(_fmt(a.get(k)) for k in sw),
                        (xi[0], yi[0]),
                        textcoords="offset points",
                        xytext=(4, 4),
                        fontsize=7,
                    )
        if spec["paper"]:
            base = lambda k: k.split(".", 1)[1] if k.startswith("settled.") else k  # noqa: E731
            for scheme in camp["schemes"]:
                pv = PAPER_TABLE1.get(display(scheme).paper, {}) if scheme else {}
                if base(spec["x"]) in pv and base(yk) in pv:
                    ax.plot(
                        pv[base(spec["x"])],
                        pv[base(yk)],
                        marker="*",
                        ms=14,
                        ls="none",
                        color=display(scheme).color,
                        markeredgecolor="k",
                        label=f"paper, Table 1: {display(scheme).short}",
                    )
        ax.set_xlabel(key_label(spec["x"]))
        ax.set_ylabel(key_label(yk))
        _style_axes(ax)
    return _save_figure(fig, camp, path)
